// The scenes the firmware renders, shared word for word by the firmware
// (`src/main.rs`), its build script (which sizes the static buffers from the
// plan) and the host's bit-exactness test (`tests/firmware.rs`), so all three
// describe the same frames. Only `hisplat_core` and `libm` are used.

use hisplat_core::wavelet::Wavelet;
use hisplat_core::{
    Camera, ControlPoint, Levels, Method, Rect, Scene, Shading, TransferFunction, Warp,
};

/// Image side (Rgb565 framebuffer).
pub const SIZE: u32 = 128;
/// Tile width and height in pixels: square tiles read the smallest sheet
/// regions for their accumulator (each tile reconstructs what it reads).
pub const TILE: [u32; 2] = [32, 32];
/// The tiles of a `scene`'s frame in drawing order (rows of tiles, top to
/// bottom), from the framebuffer's top-left corner.
pub fn tiles(scene: &Scene) -> impl Iterator<Item = Rect> {
    Rect::new(0, 0, scene.width, scene.height).tiles(TILE[0], TILE[1])
}

/// Ripples phantom side.
pub const N: usize = 32;

/// The Marschner–Lobb phantom (docs/DESIGN.md) on an `N³` grid as 8-bit
/// samples, rounded to nearest; computed in f64 with `libm`, so every
/// platform gets the same bytes.
pub fn ripples_u8(out: &mut [u8]) {
    use core::f64::consts::PI;
    let c = |i: usize| -1.0 + 2.0 * i as f64 / (N - 1) as f64;
    for (idx, o) in out.iter_mut().enumerate().take(N * N * N) {
        let (x, y, z) = (c(idx % N), c(idx / N % N), c(idx / (N * N)));
        let r = libm::sqrt(x * x + y * y);
        let rho = libm::cos(2.0 * PI * 6.0 * libm::cos(PI * r / 2.0));
        let f = (1.0 - libm::sin(PI * z / 2.0) + 0.25 * (1.0 + rho)) / 2.5;
        *o = libm::floor(f * 255.0 + 0.5) as u8;
    }
}

/// Scene (a) and (b): complete high-resolution splatting, tent kernel,
/// shaded, the ripples surface band, 128×128.
pub fn ripples_scene() -> Scene {
    let p = |d: f32, rgb: [f32; 3], alpha: f32| ControlPoint {
        density: d,
        rgb,
        alpha,
    };
    let tf = TransferFunction::new(&[
        p(0.0, [0.0; 3], 0.0),
        p(0.42, [0.2, 0.3, 0.8], 0.0),
        p(0.5, [1.0, 0.7, 0.3], 0.9),
        p(0.58, [0.9, 0.9, 0.9], 0.0),
        p(1.0, [0.0; 3], 0.0),
    ])
    .expect("valid transfer function");
    let mut s = Scene::new(Method::Complete, tf);
    s.width = SIZE;
    s.height = SIZE;
    s.camera = Camera {
        azimuth: 20.0,
        elevation: 35.0,
        zoom: 1.3,
        pan: [0.0; 2],
        roll: 0.0,
    };
    s.shading = Some(Shading::default());
    s.lut_len = 256;
    s
}

/// Scene (a) with one speed-for-accuracy knob turned at a time, then
/// combined — what each buys on the device (`knobs` feature; README,
/// "Knobs"). All fixed point, rendered into the framebuffer's corner.
pub fn knobs() -> [(&'static str, Scene); 9] {
    type Knob = fn(&mut Scene);
    let early: Knob = |s| s.early_termination = 0.05;
    let fast: Knob = |s| s.method = Method::Fast;
    let unshaded: Knob = |s| s.shading = None;
    let side96: Knob = |s| (s.width, s.height) = (96, 96);
    let side64: Knob = |s| (s.width, s.height) = (64, 64);
    // Composite in sheet space at two sheet samples per voxel, warp once.
    let once: Knob = |s| {
        s.warp = Warp::Once;
        s.sheet_res = 2;
    };
    let with = |knobs: &[Knob]| {
        let mut s = ripples_scene();
        knobs.iter().for_each(|k| k(&mut s));
        s
    };
    [
        ("(a) as is", with(&[])),
        ("early termination 0.05", with(&[early])),
        ("fast", with(&[fast])),
        ("unshaded", with(&[unshaded])),
        ("96x96", with(&[side96])),
        ("64x64", with(&[side64])),
        ("64x64 unshaded", with(&[side64, unshaded])),
        (
            "64x64 unshaded fast, early termination 0.05",
            with(&[side64, unshaded, fast, early]),
        ),
        ("warp once, sheet 2x", with(&[once])),
    ]
}

/// The side of [`magnified`]'s frame, and its tile: two tiles of 28 × 56,
/// the fastest split whose buffers and stack fit the renderer's 64 KiB
/// (every tile repeats its sheet margins and its per-plane geometry: 28 ×
/// 28 / 28 × 56 / 56 × 56 tiles take 13.8 / 12.6 / 11.7 M instructions
/// built alone at opt-level 3, for tables and work buffers of 9 330 / 12
/// 466 / 19 728 elements — README, "Knobs").
pub const COARSE: u32 = 56;
pub const COARSE_TILE: [u32; 2] = [28, 56];

/// Scene (a) rendered at `COARSE`² with `fast`, early termination at 0.1
/// and a transfer-function table of 128 rows (half the RAM of (a)'s 256,
/// 2.5 KB), then magnified to the display's `SIZE`²
/// (`hisplat_core::magnify`): the device's fast frame, measured against
/// (a)'s own f64 reference.
pub fn magnified() -> (&'static str, Scene) {
    let mut s = ripples_scene();
    (s.width, s.height) = (COARSE, COARSE);
    s.method = Method::Fast;
    s.early_termination = 0.1;
    s.lut_len = 128;
    (
        "56x56 fast, early termination 0.1, table 128, magnified to 128x128",
        s,
    )
}

/// The tiles of [`magnified`]'s frame, in drawing order.
pub fn coarse_tiles(scene: &Scene) -> impl Iterator<Item = Rect> {
    Rect::new(0, 0, scene.width, scene.height).tiles(COARSE_TILE[0], COARSE_TILE[1])
}

/// Scene (c)'s volume in flash: the host's ripples 32³ phantom compressed
/// to 5 % of its B-spline (m = 2) coefficients over three levels, written by
/// `hisplat compress --phantom ripples:32 --wavelet bspline2 --levels 3
/// --keep 0.05 -o firmware-example/src/ripples32.hwv`.
pub const HWV: &[u8] = include_bytes!("ripples32.hwv");

/// Scene (c): wavelet splatting of [`HWV`] in place, otherwise scene (a).
pub fn wavelet_scene() -> Scene {
    let mut s = ripples_scene();
    s.method = Method::Wavelet(Levels::all(Wavelet::BSpline2, 3));
    s
}

/// FNV-1a (32-bit) over bytes.
pub fn fnv1a(bytes: impl IntoIterator<Item = u8>) -> u32 {
    let mut h: u32 = 0x811c_9dc5;
    for b in bytes {
        h ^= b as u32;
        h = h.wrapping_mul(0x0100_0193);
    }
    h
}
