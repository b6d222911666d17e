//! Geometric invariants: mirroring the volume and the view mirrors the
//! image; swapping two volume axes with the view mirrors it too; halving the
//! spacing while doubling every extinction leaves the image unchanged (the
//! camera frames the volume by its diagonal).

mod common;

use common::*;
use hisplat_core::{alpha_to_tau, ControlPoint, Method, Samples, Scene, TransferFunction, Volume};
use hisplat_host::scene::parse_tf;
use hisplat_host::Rendered;

/// Renders `scene` over `data` (`n³`, unit spacing unless `spacing`) in f64.
fn render(scene: &Scene, data: &[f32], n: usize, spacing: f64) -> Rendered {
    let vol = Volume::new(Samples::F32(data), [n; 3])
        .unwrap()
        .with_spacing([spacing; 3])
        .unwrap();
    render_tiles::<f64>(scene, vol, &[full_frame(scene)])
}

/// Largest linear-colour difference between pixel `i` of `a` and pixel
/// `map(i)` of `b`.
fn pixel_diff(a: &Rendered, b: &Rendered, map: impl Fn(usize) -> usize) -> f32 {
    (0..a.linear.len())
        .flat_map(|i| (0..3).map(move |c| (i, c)))
        .map(|(i, c)| (a.linear[i][c] - b.linear[map(i)][c]).abs())
        .fold(0.0, f32::max)
}

/// For every method: renders `data` at azimuth `az` and `other` at
/// `other_az` (same elevation and zoom, `(el, zoom)`) and checks that the second image is
/// the first mirrored left to right. Ray casting places samples in f64 and
/// must agree to rounding; the splatting methods use f32 coordinates (sheet
/// warp, footprint lookup), whose rounding differs between the two views.
fn assert_mirrored(
    n: usize,
    data: &[f32],
    az: f64,
    other: &[f32],
    other_az: f64,
    (w, h): (u32, u32),
    (el, zoom): (f64, f64),
) {
    for method in METHODS {
        let mut s = smooth_scene(tuned(method, 0.25, 4), w, h, (az, el, zoom));
        let a = render(&s, data, n, 1.0);
        s.camera.azimuth = other_az;
        let b = render(&s, other, n, 1.0);
        let d = pixel_diff(&a, &b, |i| {
            let (x, y) = (i % w as usize, i / w as usize);
            (w as usize - 1 - x) + w as usize * y
        });
        eprintln!("{method:?}: {d:e}");
        let bound = if matches!(method, Method::Raycast { .. }) {
            1e-9
        } else {
            1e-5
        };
        assert!(d < bound, "{method:?}: mirrored images differ by {d}");
    }
}

#[test]
fn mirroring_volume_and_view_mirrors_the_image() {
    let n = 21;
    let ph = ripples(n);
    // Mirror x: sample (i, j, k) takes (n-1-i, j, k); the mirror image of the
    // view negates the azimuth (x -> -x).
    let mirrored: Vec<f32> = (0..ph.data.len())
        .map(|idx| {
            let (i, rest) = (idx % n, idx / n);
            ph.data[(n - 1 - i) + n * rest]
        })
        .collect();
    assert_mirrored(n, &ph.data, 27.0, &mirrored, -27.0, (48, 40), (19.0, 1.2));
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
    assert_mirrored(
        n,
        &ph.data,
        21.0,
        &swapped,
        90.0 - 21.0,
        (36, 30),
        (14.0, 1.1),
    );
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
    let n = 21;
    let ph = ripples(n);
    for method in METHODS {
        let mut s = smooth_scene(method, 40, 40, (33.0, 24.0, 1.2));
        // Opacity must be piecewise constant for "twice the extinction" to
        // be a transfer function again (alpha is interpolated linearly).
        s.transfer = parse_tf(
            "0,0.2,0.3,0.8,0;0.45,0.2,0.3,0.8,0;0.45,1,0.7,0.3,0.3;0.6,1,0.7,0.3,0.3;0.6,0,0,0,0",
        )
        .unwrap();
        s.method = tuned(method, 0.25, 4);
        s.shading = None;
        let a = render(&s, &ph.data, n, 1.0);
        let mut t = s.clone();
        t.transfer = scaled_tf(&s.transfer, 2.0);
        t.method = tuned(method, 0.125, 4); // the same number of samples per ray
        let b = render(&t, &ph.data, n, 0.5);
        // alpha is stored as f32 in the control points: ~1e-7 relative.
        let d = pixel_diff(&a, &b, |i| i);
        assert!(d < 1e-4, "{method:?}: {d}");
    }
}
