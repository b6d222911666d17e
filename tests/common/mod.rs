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

/// A `.npy` file written by hand (format 1.0, independent of the reader):
/// `descr` (`<i2`, `|u1`, …), C or Fortran order, `shape`, the stored bytes.
pub fn npy_file(descr: &str, fortran: bool, shape: [usize; 3], body: &[u8]) -> Vec<u8> {
    let mut h = format!(
        "{{'descr': '{descr}', 'fortran_order': {}, 'shape': ({}, {}, {}), }}",
        if fortran { "True" } else { "False" },
        shape[0],
        shape[1],
        shape[2]
    );
    while (10 + h.len() + 1) % 64 != 0 {
        h.push(' ');
    }
    h.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend((h.len() as u16).to_le_bytes());
    out.extend(h.as_bytes());
    out.extend(body);
    out
}

/// The pixel bytes of a PNG (RGB or RGBA, 8 bits).
pub fn png_pixels(path: &std::path::Path) -> Vec<u8> {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let n = r.next_frame(&mut buf).unwrap().buffer_size();
    buf.truncate(n);
    buf
}

/// A single-file NIfTI-1 header (352 bytes: unit pixdim, data at 352,
/// slope 1, no qform or sform) for `dims` of NIfTI `datatype`.
pub fn nifti1_header(dims: [usize; 3], datatype: i16, bitpix: i16) -> Vec<u8> {
    let mut h = vec![0u8; 352];
    h[0..4].copy_from_slice(&348i32.to_le_bytes());
    let dim = [
        3i16,
        dims[0] as i16,
        dims[1] as i16,
        dims[2] as i16,
        1,
        1,
        1,
        1,
    ];
    for (i, d) in dim.iter().enumerate() {
        h[40 + 2 * i..42 + 2 * i].copy_from_slice(&d.to_le_bytes());
    }
    h[70..72].copy_from_slice(&datatype.to_le_bytes());
    h[72..74].copy_from_slice(&bitpix.to_le_bytes());
    for i in 0..4 {
        put_f32(&mut h, 76 + 4 * i, 1.0);
    }
    put_f32(&mut h, 108, 352.0);
    put_f32(&mut h, 112, 1.0);
    h[344..348].copy_from_slice(b"n+1\0");
    h
}

/// Writes `v` little-endian at byte `at`.
pub fn put_f32(h: &mut [u8], at: usize, v: f32) {
    h[at..at + 4].copy_from_slice(&v.to_le_bytes());
}

/// Sets a NIfTI-1 header's sform (code 2): voxel axis `j` steps `cols[j]`
/// in RAS, the first voxel at `origin`.
pub fn set_sform(h: &mut [u8], cols: [[f32; 3]; 3], origin: [f32; 3]) {
    h[254..256].copy_from_slice(&2i16.to_le_bytes());
    for r in 0..3 {
        for (j, col) in cols.iter().enumerate() {
            put_f32(h, 280 + 16 * r + 4 * j, col[r]);
        }
        put_f32(h, 292 + 16 * r, origin[r]);
    }
}

/// The mean absolute difference of two equally long byte images.
pub fn mean_abs_u8(a: &[u8], b: &[u8]) -> f64 {
    assert_eq!(a.len(), b.len(), "images of different sizes");
    a.iter()
        .zip(b)
        .map(|(&x, &y)| (x as f64 - y as f64).abs())
        .sum::<f64>()
        / a.len().max(1) as f64
}

/// `f` at every voxel of `dims`, x fastest, given the voxel's fraction of
/// each side (`i / n` along each axis).
pub fn grid<T>(dims: [usize; 3], f: impl Fn([f64; 3]) -> T) -> Vec<T> {
    let [nx, ny, nz] = dims;
    let mut v = Vec::with_capacity(nx * ny * nz);
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                v.push(f([
                    x as f64 / nx as f64,
                    y as f64 / ny as f64,
                    z as f64 / nz as f64,
                ]));
            }
        }
    }
    v
}
