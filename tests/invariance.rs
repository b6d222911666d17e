//! Geometric invariants: mirroring the volume and the view mirrors the
//! image; halving the spacing while doubling every extinction leaves the
//! image unchanged (the camera frames the volume by its diagonal).

mod common;

use common::*;
use hisplat_core::{alpha_to_tau, Camera, ControlPoint, Method, Samples, TransferFunction, Volume};
use hisplat_host::scene::{parse_tf, ripples_scene, SMOOTH_SURFACE_TF};
use hisplat_host::Rendered;

const METHODS: [Method; 5] = [
    Method::Raycast,
    Method::Standard,
    Method::Fast,
    Method::Complete,
    Method::Intermediate,
];

fn pixel_diff(a: &Rendered, b: &Rendered, map: impl Fn(usize) -> usize) -> f32 {
    (0..a.linear.len())
        .flat_map(|i| (0..3).map(move |c| (i, c)))
        .map(|(i, c)| (a.linear[i][c] - b.linear[map(i)][c]).abs())
        .fold(0.0, f32::max)
}

#[test]
fn mirroring_volume_and_view_mirrors_the_image() {
    let ph = ripples(21);
    let n = 21;
    // Mirror x: sample (i, j, k) takes (n-1-i, j, k).
    let mirrored: Vec<f32> = (0..ph.data.len())
        .map(|idx| {
            let (i, rest) = (idx % n, idx / n);
            ph.data[(n - 1 - i) + n * rest]
        })
        .collect();
    let (w, h) = (48u32, 40u32);
    for method in METHODS {
        let mut s = ripples_scene(method, w, h);
        s.transfer = parse_tf(SMOOTH_SURFACE_TF).unwrap();
        s.camera = Camera {
            azimuth: 27.0,
            elevation: 19.0,
            zoom: 1.2,
        };
        s.step = 0.25;
        let a = render_tiles::<f64>(
            &s,
            Volume::new(Samples::F32(&ph.data), ph.dims).unwrap(),
            &[s_full(&s)],
        );
        // The mirror image of the view: azimuth negated (x -> -x).
        s.camera.azimuth = -27.0;
        let b = render_tiles::<f64>(
            &s,
            Volume::new(Samples::F32(&mirrored), ph.dims).unwrap(),
            &[s_full(&s)],
        );
        let d = pixel_diff(&a, &b, |i| {
            let (x, y) = (i % w as usize, i / w as usize);
            (w as usize - 1 - x) + w as usize * y
        });
        // Ray casting places samples in f64; the splatting methods use f32
        // coordinates (sheet warp, footprint lookup), whose rounding differs
        // between the view and its mirror.
        let bound = if method == Method::Raycast {
            1e-9
        } else {
            1e-5
        };
        assert!(d < bound, "{method:?}: mirrored images differ by {d}");
    }
}

fn s_full(s: &hisplat_core::Scene) -> hisplat_core::Rect {
    hisplat_core::Rect::new(0, 0, s.width, s.height)
}

/// The transfer function with every extinction multiplied by `f`.
fn scaled_tf(tf: &TransferFunction, f: f64) -> TransferFunction {
    let pts: Vec<ControlPoint> = tf
        .points()
        .iter()
        .map(|p| {
            let tau = alpha_to_tau(p.alpha as f64) * f;
            ControlPoint {
                alpha: (1.0 - (-tau).exp()) as f32,
                ..*p
            }
        })
        .collect();
    TransferFunction::new(&pts).unwrap()
}

#[test]
fn halving_spacing_and_doubling_extinction_changes_nothing() {
    let ph = ripples(21);
    for method in METHODS {
        let mut s = ripples_scene(method, 40, 40);
        // Opacity must be piecewise constant for "twice the extinction" to
        // be a transfer function again (alpha is interpolated linearly).
        s.transfer = parse_tf(
            "0,0.2,0.3,0.8,0;0.45,0.2,0.3,0.8,0;0.45,1,0.7,0.3,0.3;0.6,1,0.7,0.3,0.3;0.6,0,0,0,0",
        )
        .unwrap();
        s.camera = Camera {
            azimuth: 33.0,
            elevation: 24.0,
            zoom: 1.2,
        };
        s.step = 0.25;
        s.shading = None;
        let vol = Volume::new(Samples::F32(&ph.data), ph.dims).unwrap();
        let a = render_tiles::<f64>(&s, vol, &[s_full(&s)]);
        let mut t = s.clone();
        t.transfer = scaled_tf(&s.transfer, 2.0);
        t.step = 0.125; // the same number of samples per ray
        let half = vol.with_spacing([0.5; 3]).unwrap();
        let b = render_tiles::<f64>(&t, half, &[s_full(&t)]);
        // alpha is stored as f32 in the control points: ~1e-7 relative.
        let d = pixel_diff(&a, &b, |i| i);
        assert!(d < 1e-4, "{method:?}: {d}");
    }
}

#[test]
fn swapping_axes_with_the_view_mirrors_the_image() {
    // V'(i, j, k) = V(k, j, i) is a reflection of the world (x <-> z): the
    // view direction e maps to (e_z, e_y, e_x), i.e. azimuth 90° - az, and
    // the image's right vector flips, so the image comes out mirrored.
    // The slicing axis follows the material: z in one render, the swapped
    // volume's x (the same samples) in the other.
    let n = 17;
    let ph = ripples(n);
    let swapped: Vec<f32> = (0..ph.data.len())
        .map(|idx| {
            let (i, j, k) = (idx % n, idx / n % n, idx / (n * n));
            ph.data[k + n * (j + n * i)]
        })
        .collect();
    let (w, h) = (36u32, 30u32);
    for method in METHODS {
        let mut s = ripples_scene(method, w, h);
        s.transfer = parse_tf(SMOOTH_SURFACE_TF).unwrap();
        s.camera = Camera {
            azimuth: 21.0,
            elevation: 14.0,
            zoom: 1.1,
        };
        s.step = 0.25;
        let a = render_tiles::<f64>(
            &s,
            Volume::new(Samples::F32(&ph.data), ph.dims).unwrap(),
            &[s_full(&s)],
        );
        s.camera.azimuth = 90.0 - 21.0;
        let b = render_tiles::<f64>(
            &s,
            Volume::new(Samples::F32(&swapped), ph.dims).unwrap(),
            &[s_full(&s)],
        );
        let d = pixel_diff(&a, &b, |i| {
            let (x, y) = (i % w as usize, i / w as usize);
            (w as usize - 1 - x) + w as usize * y
        });
        // Both renders slice along the same material axis (z here, x after
        // the swap), so every method must agree: exactly up to f64 rounding
        // for ray casting, up to the f32 sheet/footprint coordinates for the
        // splatting methods.
        eprintln!("{method:?}: {d:e}");
        let bound = if method == Method::Raycast {
            1e-9
        } else {
            1e-5
        };
        assert!(d < bound, "{method:?}: {d}");
    }
}
