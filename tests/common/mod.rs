//! Helpers shared by the integration tests.
#![allow(dead_code)]

use hisplat_core::{Num, Plan, Rect, Samples, Scene, Volume};
use hisplat_host::{bands, phantom, render, ImageError, Rendered};

/// Threads for the tests: both cores (results do not depend on it).
pub const THREADS: usize = 2;

/// The ripples phantom of docs/DESIGN.md (41³ unless told).
pub fn ripples(n: usize) -> phantom::Phantom {
    phantom::ripples(n)
}

/// Renders a full frame of `scene` over `ph` in `N`, in 32-row bands.
pub fn render_phantom<N: Num>(scene: &Scene, ph: &phantom::Phantom) -> Rendered {
    let vol = Volume::new(Samples::F32(&ph.data), ph.dims).unwrap();
    render_tiles::<N>(scene, vol, &bands(scene.width, scene.height, 32))
}

/// Renders `tiles` of `scene` over `vol` in `N`.
pub fn render_tiles<N: Num>(scene: &Scene, vol: Volume, tiles: &[Rect]) -> Rendered {
    let plan = Plan::new(scene, vol.dims(), vol.spacing()).unwrap();
    render::<N>(&plan, vol, tiles, THREADS).unwrap()
}

/// The error metric between two renders (8-bit images).
pub fn error(a: &Rendered, b: &Rendered) -> ImageError {
    hisplat_host::compare(&a.image, &b.image).unwrap()
}

/// The largest difference of the linear colours.
pub fn max_linear_diff(a: &Rendered, b: &Rendered) -> f32 {
    a.linear
        .iter()
        .zip(&b.linear)
        .flat_map(|(x, y)| (0..3).map(move |c| (x[c] - y[c]).abs()))
        .fold(0.0, f32::max)
}

/// Every rendering method over samples.
pub const METHODS: [hisplat_core::Method; 5] = hisplat_core::Method::ON_SAMPLES;

/// The ripples scene with the smooth surface-like transfer function used
/// for accuracy claims, at `w × h` from `(azimuth, elevation, zoom)`.
pub fn smooth_scene(method: hisplat_core::Method, w: u32, h: u32, view: (f64, f64, f64)) -> Scene {
    let mut s = hisplat_host::scene::ripples_scene(method, w, h);
    s.transfer = hisplat_host::scene::parse_tf(hisplat_host::scene::SMOOTH_SURFACE_TF).unwrap();
    s.camera = hisplat_core::Camera {
        azimuth: view.0,
        elevation: view.1,
        zoom: view.2,
        pan: [0.0; 2],
        roll: 0.0,
    };
    s
}

/// The whole image of `scene` as one tile.
pub fn full_frame(scene: &Scene) -> Rect {
    Rect::new(0, 0, scene.width, scene.height)
}

/// `m` with ray casting's step and intermediate splatting's planes per
/// slice set to `step` and `slices` (every other method as it is).
pub fn tuned(m: hisplat_core::Method, step: f64, slices: u32) -> hisplat_core::Method {
    use hisplat_core::Method;
    match m {
        Method::Raycast { .. } => Method::Raycast { step },
        Method::Intermediate { .. } => Method::Intermediate { slices },
        m => m,
    }
}

/// A fresh folder for one test.
pub fn dir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("hisplat-rel-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// For tests that share the process's memory budget (one of them changes
/// it): they run one at a time.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

pub fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

/// Runs `hisplat ARGS` in-process; true when it succeeded.
pub fn hisplat(args: &[&str]) -> bool {
    let mut all = vec!["hisplat".to_string()];
    all.extend(args.iter().map(|s| s.to_string()));
    hisplat_host::cli::run(all) == std::process::ExitCode::SUCCESS
}

/// A path as the command line takes it.
pub fn s(p: &std::path::Path) -> &str {
    p.to_str().unwrap()
}
