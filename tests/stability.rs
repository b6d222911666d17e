//! Numerical stability at the extremes, as properties (proptest): for
//! random scenes in f32 and Q15.16 the core answers with an image or a
//! typed error, never a panic, and every image is finite and in range; and
//! the identities that must hold at the extremes of opacity do.
//! (`tests/plan.rs` walks a fixed grid of odd volumes, views and sizes;
//! `tests/invariance.rs` holds the symmetry identities.)

use hisplat_core::{
    Camera, ControlPoint, Frame, Kernel, Method, Num, Plan, Rect, Samples, Scene, TransferFunction,
    Volume, Q16,
};
use proptest::prelude::*;

const METHODS: [Method; 5] = Method::ON_SAMPLES;

fn tf(alpha: f32, rgb: [f32; 3]) -> TransferFunction {
    TransferFunction::new(&[
        ControlPoint {
            density: 0.0,
            rgb,
            alpha,
        },
        ControlPoint {
            density: 1.0,
            rgb,
            alpha,
        },
    ])
    .unwrap()
}

/// Renders every tile of `tw × th` pixels; `None` if the plan refuses the
/// scene (a typed error is a defined answer).
fn render<N: Num>(scene: &Scene, vol: Volume, tw: u32, th: u32) -> Option<Vec<[f32; 3]>> {
    let plan = Plan::new(scene, vol.dims(), vol.spacing()).ok()?;
    let (tw, th) = (tw.min(scene.width), th.min(scene.height));
    let m = plan.memory(tw, th).ok()?;
    let mut tables = vec![N::ZERO; m.tables()];
    let mut work = vec![N::ZERO; m.work()];
    let frame = Frame::new(&plan, vol, &mut tables).ok()?;
    let mut out = vec![[f32::NAN; 3]; (scene.width * scene.height) as usize];
    for y in (0..scene.height).step_by(th as usize) {
        for x in (0..scene.width).step_by(tw as usize) {
            let tile = Rect::new(x, y, tw.min(scene.width - x), th.min(scene.height - y));
            frame
                .render_tile(tile, &mut work, |px, py, c| {
                    out[(py * scene.width + px) as usize] = c
                })
                .expect("a planned tile renders");
        }
    }
    Some(out)
}

fn scene(method: Method, w: u32, h: u32, camera: Camera, transfer: TransferFunction) -> Scene {
    let mut s = Scene::new(method, transfer);
    s.width = w;
    s.height = h;
    s.camera = camera;
    s
}

fn camera() -> impl Strategy<Value = Camera> {
    let angle = prop_oneof![
        Just(0.0),
        Just(1e-6),
        Just(45.0),
        Just(35.264_389_682_754_654),
        Just(89.999_999),
        Just(90.0),
        -360.0..360.0f64,
    ];
    let elevation = prop_oneof![
        Just(0.0),
        Just(1e-6),
        Just(35.264_389_682_754_654),
        Just(89.999_999),
        Just(90.0),
        Just(-90.0),
        -90.0..=90.0f64,
    ];
    let zoom = prop_oneof![
        Just(1e-3),
        Just(1e3),
        (-3.0..3.0f64).prop_map(|e| 10f64.powf(e))
    ];
    (angle, elevation, zoom).prop_map(|(azimuth, elevation, zoom)| Camera {
        azimuth,
        elevation,
        zoom,
        pan: [0.0; 2],
        roll: 0.0,
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// Any method, numeric type, volume shape, view, zoom, opacity, sheet
    /// resolution and tile size: no panic; finite, non-negative colour.
    #[test]
    fn any_scene_renders_finite_in_range(
        m in 0..5usize,
        fixed in any::<bool>(),
        dims in [1..7usize, 1..7usize, 1..7usize],
        camera in camera(),
        alpha in prop_oneof![Just(0.0f32), Just(1e-6), Just(1.0), 0.0..=1.0f32],
        k in prop_oneof![Just(0u32), Just(1), Just(9), Just(hisplat_core::MAX_RES)],
        size in (1..24u32, 1..24u32),
        tile in (1..24u32, 1..24u32),
        shaded in any::<bool>(),
        kernel in prop_oneof![Just(Kernel::Tent), Just(Kernel::Cubic), Just(Kernel::CatmullRom)],
        seed in any::<u32>(),
        stride in prop_oneof![Just(1u32), 1..=hisplat_core::MAX_STRIDE],
    ) {
        let n: usize = dims.iter().product();
        let data: Vec<u16> = (0..n)
            .map(|i| if (i as u32 ^ seed).is_multiple_of(2) { u16::MAX } else { 0 })
            .collect();
        let vol = Volume::new(Samples::U16(&data), dims).unwrap();
        let mut s = scene(METHODS[m], size.0, size.1, camera, tf(alpha, [1.0, 0.6, 0.2]));
        s.sheet_res = k;
        s.kernel = kernel;
        if matches!(s.method, Method::Fast | Method::Complete) {
            s.stride = stride;
        }
        if !shaded {
            s.shading = None;
        }
        let img = if fixed {
            render::<Q16>(&s, vol, tile.0, tile.1)
        } else {
            render::<f32>(&s, vol, tile.0, tile.1)
        };
        if let Some(img) = img {
            for c in img.iter().flatten() {
                prop_assert!(c.is_finite() && *c >= -1e-6, "colour {c}");
            }
        }
    }

    /// Nothing absorbs or emits when alpha is 0 everywhere: the image is
    /// the background, exactly, for every method and both numeric types.
    #[test]
    fn zero_opacity_shows_the_background(
        m in 0..5usize,
        fixed in any::<bool>(),
        camera in camera(),
        bg in [0.0..=1.0f32, 0.0..=1.0f32, 0.0..=1.0f32],
    ) {
        let data: Vec<u8> = (0..125).map(|i| (i * 37 % 256) as u8).collect();
        let vol = Volume::new(Samples::U8(&data), [5, 5, 5]).unwrap();
        let mut s = scene(METHODS[m], 9, 7, camera, tf(0.0, [1.0; 3]));
        s.background = bg;
        let img = if fixed { render::<Q16>(&s, vol, 4, 3) } else { render::<f32>(&s, vol, 4, 3) };
        let img = img.expect("a plain scene plans");
        // Q15.16 stores the background's transmittance weight exactly (1).
        for c in &img {
            prop_assert_eq!(*c, bg);
        }
    }

    /// A very transparent constant medium over many slices: the absorption
    /// `1 - (1 - a)^L` of the closed form, without underflow drift, in f32
    /// and fixed point (axis-aligned view, `L = n - 1` world units).
    #[test]
    fn faint_media_match_the_closed_form(
        m in 0..5usize,
        fixed in any::<bool>(),
        n in 2..40usize,
        alpha in prop_oneof![Just(1e-4f32), 1e-4..1e-2f32],
    ) {
        let data = vec![128u8; 3 * 3 * n];
        let vol = Volume::new(Samples::U8(&data), [3, 3, n]).unwrap();
        let mut s = scene(METHODS[m], 3, 3, Camera::default(), tf(alpha, [1.0; 3]));
        s.absorption_only = true;
        s.shading = None;
        let img = if fixed { render::<Q16>(&s, vol, 3, 3) } else { render::<f32>(&s, vol, 3, 3) };
        let img = img.expect("a plain scene plans");
        let want = 1.0 - (1.0 - alpha as f64).powi(n as i32 - 1);
        let got = img[4][0] as f64; // the centre ray crosses the whole box
        // Q15.16 rounds each sample's opacity to 2^-16: at most one unit per
        // sample composited (planes; M = 4 per slice for intermediate; one
        // per step for ray casting), no drift beyond that.
        let planes = match METHODS[m] {
            Method::Intermediate { slices } => slices as usize * n,
            Method::Raycast { step } => ((n - 1) as f64 / step).ceil() as usize + 1,
            _ => n,
        };
        let tol = if fixed { planes as f64 * 2f64.powi(-16) + 1e-4 } else { 1e-3 * want + 1e-6 };
        prop_assert!((got - want).abs() <= tol, "got {got}, closed form {want}");
    }

    /// Opaque media: only the first surface shows, and transmittance never
    /// goes negative — an opaque constant volume of colour c shows c.
    #[test]
    fn opaque_media_show_their_first_surface(
        m in 0..5usize,
        fixed in any::<bool>(),
        rgb in [0.0..=1.0f32, 0.0..=1.0f32, 0.0..=1.0f32],
    ) {
        let data = vec![200u8; 6 * 6 * 6];
        let vol = Volume::new(Samples::U8(&data), [6, 6, 6]).unwrap();
        let mut s = scene(METHODS[m], 5, 5, Camera::default(), tf(1.0, rgb));
        s.shading = None;
        s.camera.zoom = 2.0; // every pixel inside the box
        let img = if fixed { render::<Q16>(&s, vol, 5, 5) } else { render::<f32>(&s, vol, 5, 5) };
        for c in img.expect("a plain scene plans") {
            for ch in 0..3 {
                prop_assert!((c[ch] - rgb[ch]).abs() < 2e-3, "{c:?} vs {rgb:?}");
            }
        }
    }
}

/// Fixed point at its headroom: a volume 10⁵ world units a side cast with
/// a step of 5·10⁴ takes per-sample lengths beyond Q15.16's ±32768. The
/// conversions saturate, are counted, and the image stays the f32 image
/// (each sample is opaque either way).
#[test]
fn fixed_point_saturates_counted_and_sensible() {
    let data: Vec<u8> = (0..9 * 9 * 9).map(|i| (i * 29 % 256) as u8).collect();
    let vol = Volume::new(Samples::U8(&data), [9, 9, 9])
        .unwrap()
        .with_spacing([1e5; 3])
        .unwrap();
    let mut s = scene(
        Method::Raycast { step: 5e4 },
        16,
        16,
        Camera::default(),
        tf(0.5, [0.9, 0.5, 0.2]),
    );
    s.camera.azimuth = 20.0;
    s.shading = None;
    let plan = Plan::new(&s, vol.dims(), vol.spacing()).unwrap();
    let stats_and_image = |fixed: bool| {
        let m = plan.memory(16, 16).unwrap();
        let mut out = Vec::new();
        let stats = if fixed {
            let mut t = vec![Q16::ZERO; m.tables()];
            let mut w = vec![Q16::ZERO; m.work()];
            let f = Frame::new(&plan, vol, &mut t).unwrap();
            f.render_tile(plan.full_frame(), &mut w, |_, _, c| out.push(c))
                .unwrap()
        } else {
            let mut t = vec![0f32; m.tables()];
            let mut w = vec![0f32; m.work()];
            let f = Frame::new(&plan, vol, &mut t).unwrap();
            f.render_tile(plan.full_frame(), &mut w, |_, _, c| out.push(c))
                .unwrap()
        };
        (stats.saturations, out)
    };
    let (sat_fixed, fixed) = stats_and_image(true);
    let (sat_f32, float) = stats_and_image(false);
    assert_eq!(sat_f32, 0);
    assert!(sat_fixed > 0, "the lengths must saturate and be counted");
    let worst = fixed
        .iter()
        .zip(&float)
        .flat_map(|(a, b)| (0..3).map(move |c| (a[c] - b[c]).abs()))
        .fold(0f32, f32::max);
    assert!(worst < 2.0 / 255.0, "fixed point strays {worst} from f32");
}

/// A spacing near f64's floor seen at a zoom near f32's ceiling, shaded
/// with pre-integrated segments and warped once (a case the fuzzer
/// found): the gradients overflow f32, and the shading keeps their
/// direction instead of dividing infinity by infinity — every colour is
/// finite, in f32 and Q15.16.
#[test]
fn overflowing_gradients_shade_finite() {
    let dims = [1, 13, 18];
    let list = [
        10023u16, 10023, 16413, 7, 27136, 1799, 1799, 1799, 1799, 428,
    ];
    let samples: Vec<u16> = (0..dims.iter().product::<usize>())
        .map(|i| list[i % list.len()])
        .collect();
    let vol = Volume::new(Samples::U16(&samples), dims)
        .unwrap()
        .with_spacing([4.483e-120; 3])
        .unwrap();
    let camera = Camera {
        azimuth: 1.2e-279,
        elevation: 1.2e-279,
        zoom: 2.18e29,
        pan: [0.0; 2],
        roll: 0.0,
    };
    let mut s = scene(
        Method::Intermediate { slices: 6 },
        6,
        6,
        camera,
        tf(0.5, [1.0; 3]),
    );
    s.kernel = Kernel::Box;
    s.sheet_res = 6;
    s.shading = Some(hisplat_core::Shading {
        offset: 7.3e-18,
        ..Default::default()
    });
    s.preintegration = Some(6);
    s.warp = hisplat_core::Warp::Once;
    let f = render::<f32>(&s, vol, 6, 6).expect("the plan takes it");
    assert!(f.iter().flatten().all(|v| v.is_finite()), "{f:?}");
    let q = render::<Q16>(&s, vol, 6, 6).expect("the plan takes it");
    assert!(q.iter().flatten().all(|v| v.is_finite()), "{q:?}");
}
