//! `fast` with the box kernel, axis-aligned and unshaded, equals the exact
//! emission–absorption integral of the piecewise-constant volume (§4.1.3).

mod common;

use common::*;
use hisplat_core::{alpha_to_tau, Camera, Kernel, Method, Samples, Scene, Splat, Volume};
use hisplat_host::scene::parse_tf;

/// A deterministic pseudo-random u8 volume.
fn noise(n: usize, seed: u32) -> Vec<u8> {
    let mut x = seed;
    (0..n)
        .map(|_| {
            x = x.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (x >> 24) as u8
        })
        .collect()
}

#[test]
fn fast_box_equals_the_exact_piecewise_constant_integral() {
    let dims = [9usize, 7, 6];
    let data = noise(dims.iter().product(), 7);
    let vol = Volume::new(Samples::U8(&data), dims).unwrap();
    let tf = parse_tf("0,0,0,0,0;0.3,0.9,0.2,0.1,0.4;0.7,0.1,0.8,0.3,0.9;1,1,1,1,0.6").unwrap();
    for (k, splat) in [
        (1, Splat::Separable),
        (3, Splat::PerVoxel),
        (4, Splat::Separable),
    ] {
        let mut s = Scene::new(Method::Fast, tf.clone());
        s.kernel = Kernel::Box;
        s.width = dims[0] as u32;
        s.height = dims[1] as u32;
        // One pixel per voxel, pixel centres on voxel centres.
        let diag = (64.0f64 + 36.0 + 25.0).sqrt();
        s.camera = Camera {
            azimuth: 0.0,
            elevation: 0.0,
            zoom: diag / dims[0] as f64,
            pan: [0.0; 2],
            roll: 0.0,
        };
        s.sheet_res = k;
        s.splat = splat;
        // 8-bit densities land exactly on the rows of a 256-row table.
        s.lut_len = 256;
        let r = render_tiles::<f32>(&s, vol, &[hisplat_core::Rect::new(0, 0, s.width, s.height)]);
        let mut worst = 0.0f64;
        for py in 0..dims[1] {
            for px in 0..dims[0] {
                let j = dims[1] - 1 - py;
                // Front to back: the viewer is at +z; end cells are half thick.
                let (mut c, mut t) = ([0.0f64; 3], 1.0f64);
                for kz in (0..dims[2]).rev() {
                    let d = data[px + dims[0] * (j + dims[1] * kz)] as f64 / 255.0;
                    let v = tf.eval(d);
                    let len = if kz == 0 || kz == dims[2] - 1 {
                        0.5
                    } else {
                        1.0
                    };
                    let a = 1.0 - (-alpha_to_tau(v[3]) * len).exp();
                    for ch in 0..3 {
                        c[ch] += t * v[ch] * a;
                    }
                    t *= 1.0 - a;
                }
                let got = r.linear[py * dims[0] + px];
                for ch in 0..3 {
                    worst = worst.max((got[ch] as f64 - c[ch]).abs());
                }
            }
        }
        eprintln!("k = {k} {splat:?}: largest difference {worst:e}");
        assert!(worst < 2e-6, "k = {k}: {worst}");
    }
}

/// Axis-aligned with the tent kernel, density is exactly linear between two
/// slices along every ray: pre-integrated segments are then exact up to the
/// table's interpolation, where one sample per slab is not.
#[test]
fn preintegrated_segments_are_exact_for_linear_density_along_the_ray() {
    use hisplat_host::scene::{reference_of, ripples_scene, SMOOTH_SURFACE_TF};
    let ph = ripples(41);
    let mut s = ripples_scene(Method::Fast, 96, 96);
    s.transfer = parse_tf(SMOOTH_SURFACE_TF).unwrap();
    s.camera = Camera {
        azimuth: 0.0,
        elevation: 0.0,
        zoom: 1.3,
        pan: [0.0; 2],
        roll: 0.0,
    };
    s.shading = None;
    s.absorption_only = true;
    let reference = render_phantom::<f64>(&reference_of(&s), &ph);
    let point = error(&render_phantom::<f32>(&s, &ph), &reference).mean_abs;
    s.preintegration = Some(256);
    let segments = error(&render_phantom::<f32>(&s, &ph), &reference).mean_abs;
    eprintln!("X-ray, axis-aligned: one sample per slab {point:.4}, pre-integrated {segments:.4}");
    assert!(
        segments < 0.02 && segments < 0.2 * point,
        "{segments} vs {point}"
    );
}
