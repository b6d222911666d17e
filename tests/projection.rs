//! Maximum and minimum intensity projections: on the MNI head (and its
//! inverse) they match
//! an independent f64 projection of the trilinear field (written here from
//! docs/DESIGN.md's camera, not the core's code) within 2 grey levels; they
//! are the same bits for any tiling, in f32 and fixed point; rays that miss
//! the volume show the background; and what cannot project is refused.

mod common;

use common::render_tiles;
use hisplat_core::{
    Camera, Error, Method, Mode, Parameter, Plan, Samples, Scene, Volume, Warp, Q16,
};
use hisplat_host::{bands, files, metrics::compare_values, scene::parse_tf};

/// A grey ramp: the colour is the density (opacity irrelevant to a projection).
const GREY: &str = "0,0,0,0,0;1,1,1,1,1";

fn head() -> (Vec<u8>, [usize; 3]) {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/mni.nii.gz");
    let l = files::load(&p, None).unwrap();
    let files::Data::U8(v) = l.data else {
        panic!("u8 head")
    };
    (v.to_vec(), l.dims)
}

fn scene(method: Method, mode: Mode, w: u32) -> Scene {
    let mut s = Scene::new(method, parse_tf(GREY).unwrap());
    (s.width, s.height) = (w, w);
    s.camera = Camera {
        azimuth: 60.0,
        elevation: 25.0,
        ..Camera::default()
    };
    s.mode = mode;
    s
}

/// The projection of the trilinear field, in f64: every pixel's ray from
/// DESIGN.md's camera, sampled every `step` voxels through the box, the
/// largest (or smallest) trilinear density, its grey level; `None` where
/// the ray misses the box.
fn reference(v: &[u8], dims: [usize; 3], s: &Scene, max: bool, step: f64) -> Vec<Option<f64>> {
    let b = s.camera.basis().unwrap();
    let half: [f64; 3] = std::array::from_fn(|a| (dims[a] - 1) as f64 / 2.0);
    let diag = 2.0 * (half[0].powi(2) + half[1].powi(2) + half[2].powi(2)).sqrt();
    let size = diag / s.width.max(s.height) as f64 / s.camera.zoom;
    let at = |x: i64, y: i64, z: i64| -> f64 {
        if x < 0
            || y < 0
            || z < 0
            || x >= dims[0] as i64
            || y >= dims[1] as i64
            || z >= dims[2] as i64
        {
            return 0.0;
        }
        v[x as usize + dims[0] * (y as usize + dims[1] * z as usize)] as f64 / 255.0
    };
    let trilinear = |p: [f64; 3]| {
        let f = p.map(f64::floor);
        let t = [p[0] - f[0], p[1] - f[1], p[2] - f[2]];
        let (x, y, z) = (f[0] as i64, f[1] as i64, f[2] as i64);
        let mut sum = 0.0;
        for (dz, wz) in [(0, 1.0 - t[2]), (1, t[2])] {
            for (dy, wy) in [(0, 1.0 - t[1]), (1, t[1])] {
                for (dx, wx) in [(0, 1.0 - t[0]), (1, t[0])] {
                    sum += wx * wy * wz * at(x + dx, y + dy, z + dz);
                }
            }
        }
        sum
    };
    let mut out = Vec::new();
    for py in 0..s.height {
        for px in 0..s.width {
            let (cx, cy) = (
                (px as f64 + 0.5 - s.width as f64 / 2.0) * size,
                (s.height as f64 / 2.0 - py as f64 - 0.5) * size,
            );
            let q: [f64; 3] = std::array::from_fn(|a| cx * b.right[a] + cy * b.up[a]);
            // The ray q - t e inside the box [-half, half].
            let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
            for a in 0..3 {
                if b.eye[a].abs() < 1e-12 {
                    if q[a].abs() > half[a] {
                        t1 = f64::NEG_INFINITY;
                    }
                    continue;
                }
                let (u, w) = ((q[a] - half[a]) / b.eye[a], (q[a] + half[a]) / b.eye[a]);
                t0 = t0.max(u.min(w));
                t1 = t1.min(u.max(w));
            }
            if t1 <= t0 {
                out.push(None);
                continue;
            }
            let n = ((t1 - t0) / step).ceil() as usize;
            let mut best = if max {
                f64::NEG_INFINITY
            } else {
                f64::INFINITY
            };
            for i in 0..=n {
                let t = t0 + (t1 - t0) * i as f64 / n as f64;
                let p: [f64; 3] = std::array::from_fn(|a| q[a] - t * b.eye[a] + half[a]);
                let d = trilinear(p);
                best = if max { best.max(d) } else { best.min(d) };
            }
            out.push(Some(best * 255.0));
        }
    }
    out
}

#[test]
fn projections_of_the_head_match_an_independent_f64_projection() {
    let (head, dims) = head();
    // The minimum of the head is its air: project the inverted head.
    let inverted: Vec<u8> = head.iter().map(|&d| 255 - d).collect();
    for (mode, max, v) in [
        (Mode::Maximum, true, &head),
        (Mode::Minimum, false, &inverted),
    ] {
        let vol = Volume::new(Samples::U8(v), dims).unwrap();
        let s = scene(Method::Complete, mode, 96);
        let want = reference(v, dims, &s, max, 0.1);
        for method in [Method::Complete, Method::Fast, Method::RAYCAST] {
            let mut s = s.clone();
            s.method = method;
            let got = render_tiles::<f32>(&s, vol, &bands(96, 96, 32));
            // Where the ray misses the box: the background, exactly.
            for (c, w) in got.linear.iter().zip(&want) {
                if w.is_none() {
                    assert_eq!(&c[..3], &[0.0; 3]);
                }
            }
            let grey = got.linear.iter().map(|c| c[0] as f64 * 255.0);
            let e = compare_values(grey, want.iter().map(|w| w.unwrap_or(0.0)));
            eprintln!(
                "{mode:?} {}: mean {:.3}, max {:.1} grey levels",
                method.name(),
                e.mean_abs,
                e.max_abs
            );
            assert!(e.mean_abs <= 2.0, "{mode:?} {}: {e:?}", method.name());
        }
    }
}

#[test]
fn projections_are_the_same_bits_for_any_tiling_and_in_fixed_point() {
    let ph = common::ripples(24);
    let vol = Volume::new(Samples::F32(&ph.data), ph.dims).unwrap();
    for mode in [Mode::Maximum, Mode::Minimum] {
        for method in [
            Method::Complete,
            Method::Fast,
            Method::INTERMEDIATE,
            Method::RAYCAST,
        ] {
            let mut s = scene(method, mode, 40);
            s.transfer = parse_tf(hisplat_host::scene::RIPPLES_TF).unwrap();
            let whole = render_tiles::<f32>(&s, vol, &bands(40, 40, 40));
            let tiled = render_tiles::<f32>(
                &s,
                vol,
                &Plan::new(&s, ph.dims, [1.0; 3])
                    .unwrap()
                    .full_frame()
                    .tiles(7, 5)
                    .collect::<Vec<_>>(),
            );
            assert_eq!(whole.linear, tiled.linear, "{mode:?} {}", method.name());
            let q = render_tiles::<Q16>(&s, vol, &bands(40, 40, 40));
            let qt = render_tiles::<Q16>(&s, vol, &bands(40, 40, 3));
            assert_eq!(q.linear, qt.linear, "{mode:?} {} fixed", method.name());
            let e = common::error(&whole, &q);
            assert!(
                e.mean_abs < 0.5,
                "{mode:?} {}: fixed point {e:?}",
                method.name()
            );
        }
    }
}

#[test]
fn what_cannot_project_is_refused() {
    let base = scene(Method::Complete, Mode::Maximum, 16);
    let refused = |s: Scene| {
        assert_eq!(
            Plan::new(&s, [8, 8, 8], [1.0; 3]).unwrap_err(),
            Error::OutOfRange(Parameter::Mode)
        )
    };
    let with = |f: &dyn Fn(&mut Scene)| {
        let mut s = base.clone();
        f(&mut s);
        s
    };
    refused(with(&|s| s.method = Method::STANDARD));
    refused(with(&|s| s.warp = Warp::Once));
    refused(with(&|s| s.preintegration = Some(64)));
    refused(with(&|s| s.absorption_only = true));
    assert!(Plan::new(&base, [8, 8, 8], [1.0; 3]).is_ok());
}
