//! The plan asks for exactly what a scene uses, refuses bad input with typed
//! errors, and no input makes the core panic.

mod common;

use hisplat_core::*;
use hisplat_host::scene::ripples_scene;

fn plan(s: &Scene) -> Plan {
    Plan::new(s, [16, 16, 16], [1.0; 3]).unwrap()
}

#[test]
fn a_scene_pays_only_for_what_it_uses() {
    let mut s = ripples_scene(Method::Complete, 64, 48);
    let shaded = plan(&s).memory(64, 8).unwrap();
    s.shading = None;
    let flat = plan(&s).memory(64, 8).unwrap();
    assert_eq!(flat.gradients, 0, "no gradient sheet without shading");
    assert_eq!(
        flat.classified, 0,
        "pixel classification needs no classified sheet"
    );
    assert!(
        shaded.sheets >= 3 * flat.sheets,
        "shading keeps a ring of three sheets"
    );
    assert!(shaded.gradients > 0);
    assert_eq!(flat.accum, 64 * 8 * 4);

    s.absorption_only = true;
    let xray = plan(&s).memory(64, 8).unwrap();
    assert_eq!(xray.accum, 64 * 8, "X-ray keeps only transmittance");
    assert_eq!(
        xray.lut,
        2 * s.lut_len as usize,
        "X-ray tables hold no colour"
    );
    // Nothing is lit in an X-ray, so shading asks for nothing there.
    s.shading = Some(Default::default());
    let lit_xray = plan(&s).memory(64, 8).unwrap();
    assert_eq!(
        (lit_xray.sheets, lit_xray.gradients),
        (xray.sheets, 0),
        "an X-ray keeps no gradient ring"
    );
    s.shading = None;

    s.absorption_only = false;
    s.splat = Splat::PerVoxel;
    assert_eq!(
        plan(&s).memory(64, 8).unwrap().scratch,
        0,
        "per-voxel splatting needs no scratch"
    );
    s.classify = Classify::Sheet;
    let m = plan(&s).memory(64, 8).unwrap();
    assert!(m.classified > 0 && m.gradients == 0);

    s.method = Method::RAYCAST;
    let rc = plan(&s).memory(64, 8).unwrap();
    assert_eq!(rc.work(), 0, "ray casting needs no tile memory");
    assert_eq!(rc.footprint, 0);

    s.method = Method::STANDARD;
    assert!(Plan::new(&s, [16; 3], [1.0; 3]).is_ok());
    let st = plan(&s).memory(64, 8).unwrap();
    assert!(st.footprint > 0 && st.sheets == 0 && st.view_sheet == 64 * 8 * 4);

    // Smaller tiles need less memory.
    s.method = Method::Complete;
    let p = plan(&s);
    assert!(p.memory(64, 4).unwrap().work() < p.memory(64, 48).unwrap().work());
}

#[test]
fn buffers_that_are_too_small_say_how_much_is_needed() {
    let s = ripples_scene(Method::Complete, 32, 32);
    let samples = vec![0.5f32; 16 * 16 * 16];
    let vol = Volume::new(Samples::F32(&samples), [16; 3]).unwrap();
    let p = plan(&s);
    let m = p.memory(32, 32).unwrap();
    let mut small = vec![0f32; m.tables() - 1];
    assert_eq!(
        Frame::new(&p, vol, &mut small).unwrap_err(),
        Error::BufferTooSmall {
            buffer: Buffer::Tables,
            needed: m.tables(),
            got: m.tables() - 1
        }
    );
    let mut tables = vec![0f32; m.tables()];
    let f = Frame::new(&p, vol, &mut tables).unwrap();
    let mut work = vec![0f32; m.work() - 1];
    assert_eq!(
        f.render_tile(p.full_frame(), &mut work, |_, _, _| {})
            .unwrap_err(),
        Error::BufferTooSmall {
            buffer: Buffer::Work,
            needed: m.work(),
            got: m.work() - 1
        }
    );
    let mut work = vec![0f32; m.work()];
    assert_eq!(
        f.render_tile(Rect::new(30, 0, 3, 1), &mut work, |_, _, _| {})
            .unwrap_err(),
        Error::BadTile
    );
    assert_eq!(
        f.render_tile(Rect::new(0, 0, 0, 1), &mut work, |_, _, _| {})
            .unwrap_err(),
        Error::BadTile
    );
    let other = Volume::new(Samples::F32(&samples), [8, 16, 32]).unwrap();
    assert!(Frame::new(&p, other, &mut tables).is_err());
}

#[test]
fn bad_scenes_are_refused_with_a_reason() {
    let base = ripples_scene(Method::RAYCAST, 16, 16);
    let dims = [8usize; 3];
    let bad = |f: &dyn Fn(&mut Scene), dims: [usize; 3], spacing: [f64; 3]| {
        let mut s = base.clone();
        f(&mut s);
        Plan::new(&s, dims, spacing).unwrap_err()
    };
    assert_eq!(bad(&|s| s.width = 0, dims, [1.0; 3]), Error::ZeroSize);
    assert_eq!(bad(&|_| {}, [8, 0, 8], [1.0; 3]), Error::ZeroSize);
    assert_eq!(bad(&|_| {}, [1 << 25, 1, 1], [1.0; 3]), Error::TooLarge);
    assert_eq!(bad(&|s| s.width = 1 << 20, dims, [1.0; 3]), Error::TooLarge);
    assert!(matches!(
        bad(&|_| {}, dims, [1.0, f64::NAN, 1.0]),
        Error::OutOfRange(Parameter::Spacing)
    ));
    assert!(matches!(
        bad(
            &|s| s.method = Method::Raycast { step: 0.0 },
            dims,
            [1.0; 3]
        ),
        Error::OutOfRange(Parameter::Step)
    ));
    assert!(matches!(
        bad(
            &|s| s.method = Method::Raycast { step: 1e-12 },
            dims,
            [1.0; 3]
        ),
        Error::OutOfRange(Parameter::Step)
    ));
    assert!(matches!(
        bad(&|s| s.camera.zoom = f64::INFINITY, dims, [1.0; 3]),
        Error::OutOfRange(Parameter::Zoom)
    ));
    assert!(matches!(
        bad(&|s| s.camera.elevation = 120.0, dims, [1.0; 3]),
        Error::OutOfRange(Parameter::Elevation)
    ));
    assert!(matches!(
        bad(&|s| s.camera.azimuth = f64::NAN, dims, [1.0; 3]),
        Error::OutOfRange(Parameter::Azimuth)
    ));
    assert!(matches!(
        bad(&|s| s.lut_len = 1, dims, [1.0; 3]),
        Error::OutOfRange(Parameter::LutLen)
    ));
    assert!(matches!(
        bad(
            &|s| s.method = Method::Intermediate { slices: 0 },
            dims,
            [1.0; 3]
        ),
        Error::OutOfRange(Parameter::Slices)
    ));
    assert!(matches!(
        bad(&|s| s.sheet_res = 1000, dims, [1.0; 3]),
        Error::OutOfRange(Parameter::SheetRes)
    ));
    for stride in [0, 9, u32::MAX] {
        assert!(matches!(
            bad(&|s| s.stride = stride, dims, [1.0; 3]),
            Error::OutOfRange(Parameter::Stride)
        ));
    }
    // A stride cuts slabs of the slices: not intermediate planes, rays or
    // footprints.
    for method in [Method::INTERMEDIATE, Method::RAYCAST, Method::STANDARD] {
        let e = bad(
            &|s| {
                s.method = method;
                s.splat = Splat::PerVoxel;
                s.stride = 2;
            },
            dims,
            [1.0; 3],
        );
        assert!(matches!(e, Error::Unsupported(_)), "{method:?}: {e:?}");
    }
    assert!(matches!(
        bad(&|s| s.early_termination = 1.5, dims, [1.0; 3]),
        Error::OutOfRange(Parameter::EarlyTermination)
    ));
    assert!(matches!(
        bad(
            &|s| s.kernel = Kernel::Gaussian {
                radius: 20.0,
                sigma: 1.0
            },
            dims,
            [1.0; 3]
        ),
        Error::OutOfRange(Parameter::KernelRadius)
    ));
    assert!(matches!(
        bad(
            &|s| {
                s.method = Method::STANDARD;
                s.splat = Splat::Separable
            },
            dims,
            [1.0; 3]
        ),
        Error::Unsupported(_)
    ));
    // Every error explains itself.
    assert!(Error::BufferTooSmall {
        buffer: Buffer::Work,
        needed: 10,
        got: 2
    }
    .to_string()
    .contains("10 elements needed, 2 given"));
}

/// A small deterministic generator for the sweep below.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        self.0 >> 33
    }
    fn pick<T: Copy>(&mut self, v: &[T]) -> T {
        v[self.next() as usize % v.len()]
    }
}

#[test]
fn odd_volumes_views_and_sizes_never_panic_and_stay_in_range() {
    let mut g = Lcg(42);
    let angles = [
        0.0,
        1e-6,
        -1e-6,
        45.0,
        35.264_389_682_754_654,
        89.999_999,
        90.0,
        -90.0,
        180.0,
        271.3,
    ];
    let dims_set = [
        [1, 1, 1],
        [1, 7, 1],
        [7, 1, 1],
        [1, 1, 5],
        [2, 3, 9],
        [12, 3, 2],
        [5, 5, 5],
    ];
    let kernels = Kernel::ALL;
    let methods = Method::ON_SAMPLES;
    let mut rendered = 0;
    for case in 0..400 {
        let dims = g.pick(&dims_set);
        let n: usize = dims.iter().product();
        // Checkerboard of min/max, constant, or ramps; u8, u16 or f32 with NaN/Inf.
        let kind = g.next() % 3;
        let u8s: Vec<u8> = (0..n)
            .map(|i| {
                if (i + i / dims[0]).is_multiple_of(2) {
                    255
                } else {
                    0
                }
            })
            .collect();
        let u16s: Vec<u16> = (0..n).map(|i| (i * 9973 % 65536) as u16).collect();
        let f32s: Vec<f32> = (0..n)
            .map(|i| match i % 5 {
                0 => f32::NAN,
                1 => f32::INFINITY,
                2 => -1.0,
                _ => i as f32 / n as f32,
            })
            .collect();
        let samples = match kind {
            0 => Samples::U8(&u8s),
            1 => Samples::U16(&u16s),
            _ => Samples::F32(&f32s),
        };
        let boundary = if g.next().is_multiple_of(2) {
            Boundary::Zero
        } else {
            Boundary::Periodic
        };
        let vol = Volume::new(samples, dims).unwrap().with_boundary(boundary);
        let method = g.pick(&methods);
        let mut s = ripples_scene(method, g.pick(&[1, 2, 5, 17, 40]), g.pick(&[1, 3, 16, 33]));
        s.kernel = g.pick(&kernels);
        s.camera = Camera {
            azimuth: g.pick(&angles),
            elevation: g.pick(&angles).clamp(-90.0, 90.0),
            zoom: g.pick(&[1e-3, 0.5, 1.0, 7.0, 1e3]),
            pan: [0.0; 2],
            roll: 0.0,
        };
        s.sheet_res = g.pick(&[0, 1, 3, 9]);
        let slices = g.pick(&[1, 3]);
        let step = g.pick(&[0.3, 1.0, 5.0]);
        s.method = common::tuned(s.method, step, slices);
        s.shading = if g.next().is_multiple_of(2) {
            None
        } else {
            s.shading
        };
        s.absorption_only = g.next().is_multiple_of(4);
        s.classify = g.pick(&[Classify::Pixel, Classify::Sheet]);
        if !matches!(method, Method::Standard { .. }) {
            s.splat = g.pick(&[Splat::PerVoxel, Splat::Separable]);
        }
        s.early_termination = g.pick(&[0.0, 0.01]);
        s.transfer = TransferFunction::new(&[
            ControlPoint {
                density: 0.0,
                rgb: [0.0; 3],
                alpha: 0.0,
            },
            ControlPoint {
                density: 0.5,
                rgb: [1.0, 0.5, 0.2],
                alpha: g.pick(&[0.0, 1e-6, 0.5, 1.0]),
            },
            ControlPoint {
                density: 1.0,
                rgb: [1.0; 3],
                alpha: g.pick(&[0.0, 1.0]),
            },
        ])
        .unwrap();
        let plan = match Plan::new(&s, vol.dims(), vol.spacing()) {
            Ok(p) => p,
            Err(e) => panic!("case {case}: plan refused {s:?}: {e}"),
        };
        let (tw, th) = (
            g.pick(&[1, 4, s.width]).min(s.width),
            g.pick(&[1, 2, s.height]).min(s.height),
        );
        let m = plan.memory(tw, th).unwrap();
        let mut tables = vec![0f32; m.tables()];
        let f = Frame::new(&plan, vol, &mut tables).unwrap();
        let mut work = vec![0f32; m.work()];
        let mut fixed_tables = vec![Q16::ZERO; m.tables()];
        let ff = Frame::new(&plan, vol, &mut fixed_tables).unwrap();
        let mut fixed_work = vec![Q16::ZERO; m.work()];
        for y in (0..s.height).step_by(th as usize) {
            for x in (0..s.width).step_by(tw as usize) {
                let t = Rect::new(x, y, tw.min(s.width - x), th.min(s.height - y));
                // Linear colour is bounded by the brightest emission: colour 1
                // times (ambient + diffuse) plus the specular highlight.
                let sh = s.shading.unwrap_or(Shading {
                    ambient: 1.0,
                    diffuse: 0.0,
                    specular: 0.0,
                    ..Shading::default()
                });
                let top = if s.absorption_only {
                    1.0
                } else {
                    sh.ambient + sh.diffuse + sh.specular
                };
                let check = |_: u32, _: u32, c: [f32; 3]| {
                    assert!(
                        c.iter()
                            .all(|v| v.is_finite() && (-1e-5..=top + 1e-3).contains(v)),
                        "case {case}: {c:?}"
                    );
                };
                f.render_tile(t, &mut work, check).unwrap();
                ff.render_tile(t, &mut fixed_work, check).unwrap();
                rendered += 1;
            }
        }
    }
    assert!(rendered > 400);
}

/// Extreme zooms, spacings and sizes: every size the plan computes is
/// checked, so each scene either renders a tile within bounds or is
/// refused with a typed error — and nothing wraps (CI runs this with
/// overflow checks on, the `checked` profile, where a wrap panics).
#[test]
fn extreme_zooms_spacings_and_sizes_are_refused_or_render() {
    let data = [100u8; 4 * 5 * 6];
    let mut outcomes = [0usize; 2];
    for (method, warp) in Method::ON_SAMPLES
        .into_iter()
        .flat_map(|m| [(m, Warp::PerPlane), (m, Warp::Once)])
    {
        for zoom in [1e-300, 1e-30, 1e-12, 1e12, 1e30, 1e300] {
            for spacing in [
                [1.0, 1.0, 1.152_921_504_606_847e18],
                [1e-200, 1.0, 1.0],
                [1e300, 1e300, 1e300],
                [1e-300; 3],
                [1.0; 3],
            ] {
                for (w, h) in [(1, 1), (7, 3), (MAX_IMAGE_SIDE, 1)] {
                    let mut s = ripples_scene(method, w, h);
                    s.camera.zoom = zoom;
                    s.warp = warp;
                    let Ok(vol) = Volume::new(Samples::U8(&data), [4, 5, 6])
                        .and_then(|v| v.with_spacing(spacing))
                    else {
                        continue;
                    };
                    let rendered = Plan::new(&s, vol.dims(), vol.spacing()).and_then(|plan| {
                        let tile = Rect::new(0, 0, w.min(3), 1);
                        let m = plan.memory(tile.w, tile.h)?;
                        if m.tables() + m.work() > 1 << 24 {
                            return Err(Error::TooLarge); // not allocated here
                        }
                        let mut tables = vec![0f32; m.tables()];
                        let mut work = vec![0f32; m.work()];
                        let frame = Frame::new(&plan, vol, &mut tables)?;
                        frame.render_tile(tile, &mut work, |_, _, c| {
                            assert!(c.iter().all(|v| v.is_finite() && *v >= 0.0), "{c:?}");
                        })
                    });
                    outcomes[rendered.is_ok() as usize] += 1;
                }
            }
        }
    }
    // Both outcomes occur: the cases reach the renderer, not only the checks.
    assert!(outcomes[0] > 0 && outcomes[1] > 0, "{outcomes:?}");
}

/// The fuzzer's case (fuzz/seeds/render/repro-warp-once-drift): warping
/// once at denormal spacings, whose planes drift past every i64 — the
/// intermediate image's reach saturates instead of wrapping.
#[test]
fn warp_once_at_denormal_spacings_does_not_wrap() {
    let data = [7u8; 13 * 18];
    let vol = Volume::new(Samples::U8(&data), [1, 13, 18])
        .and_then(|v| {
            v.with_spacing([
                1.58590211317e-313,
                8.313805000061522e-275,
                1.3483157431776567e-300,
            ])
        })
        .unwrap();
    let mut s = ripples_scene(Method::Intermediate { slices: 6 }, 6, 6);
    s.camera.azimuth = 1.2132797677859895e-279;
    s.camera.elevation = 1.2132797677859895e-279;
    s.camera.zoom = 2.1811016869016692e29;
    s.sheet_res = 6;
    s.warp = Warp::Once;
    if let Ok(plan) = Plan::new(&s, vol.dims(), vol.spacing()) {
        let m = plan.memory(6, 6).unwrap();
        let mut tables = vec![0f32; m.tables()];
        let mut work = vec![0f32; m.work()];
        let frame = Frame::new(&plan, vol, &mut tables).unwrap();
        frame
            .render_tile(plan.full_frame(), &mut work, |_, _, c| {
                assert!(c.iter().all(|v| v.is_finite()), "{c:?}");
            })
            .unwrap();
    }
}
