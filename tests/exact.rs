//! `fast` with the box kernel, axis-aligned and unshaded, equals the exact
//! emission–absorption integral of the piecewise-constant volume (§4.1.3).

mod common;

use common::*;
use hisplat_core::{alpha_to_tau, Camera, Kernel, Method, Rect, Samples, Scene, Splat, Volume};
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

/// A homogeneous medium seen along the slicing axis: its colour and
/// opacity do not depend on how the depth is cut into slabs, so a plane
/// every `s` slices gives the image of a plane at every slice (to
/// rounding) — when the slabs still cover the box: 12 slices leave the
/// last plane short of the back face for strides 3 to 8, and its slab must
/// reach it.
#[test]
fn a_plane_stride_cuts_a_homogeneous_medium_into_longer_slabs_only() {
    let dims = [9usize, 7, 12];
    let data = vec![0.5f32; dims.iter().product()];
    let vol = Volume::new(Samples::F32(&data), dims).unwrap();
    let tf = parse_tf("0,0,0,0,0;0.5,0.9,0.5,0.2,0.3;1,1,1,1,1").unwrap();
    for method in [Method::Fast, Method::Complete] {
        let mut s = Scene::new(method, tf.clone());
        (s.width, s.height) = (24, 20);
        s.camera = Camera {
            zoom: 1.1,
            ..Camera::default()
        };
        let full = [Rect::new(0, 0, s.width, s.height)];
        let every = render_tiles::<f64>(&s, vol, &full);
        assert!(every.alpha.iter().any(|&a| a > 0.5), "the medium shows");
        for stride in 2..=8 {
            s.stride = stride;
            let r = render_tiles::<f64>(&s, vol, &full);
            let d = max_linear_diff(&every, &r);
            assert!(d < 1e-5, "{method:?} stride {stride}: {d}");
        }
    }
}

/// A plane every other slice sees what a volume of only those slices, twice
/// as far apart, shows at every slice: the same planes, slabs and slices
/// (`fast`, any view along z) — bit for bit.
#[test]
fn a_plane_stride_of_two_is_the_volume_of_every_other_slice() {
    let dims = [11usize, 9, 13];
    let data = noise(dims.iter().product(), 11);
    let plane = dims[0] * dims[1];
    let half: Vec<u8> = data
        .chunks_exact(plane)
        .step_by(2)
        .flatten()
        .copied()
        .collect();
    let tf = parse_tf("0,0,0,0,0;0.4,0.9,0.5,0.2,0.2;1,1,1,1,0.6").unwrap();
    let vol = Volume::new(Samples::U8(&data), dims).unwrap();
    let thin = Volume::new(Samples::U8(&half), [dims[0], dims[1], 7])
        .unwrap()
        .with_spacing([1.0, 1.0, 2.0])
        .unwrap();
    for (azimuth, elevation) in [(0.0, 0.0), (20.0, 15.0), (-30.0, -10.0)] {
        let mut s = Scene::new(Method::Fast, tf.clone());
        (s.width, s.height) = (30, 26);
        s.camera = Camera {
            azimuth,
            elevation,
            zoom: 1.2,
            ..Camera::default()
        };
        let full = [Rect::new(0, 0, s.width, s.height)];
        let each = render_tiles::<f64>(&s, thin, &full);
        s.stride = 2;
        let every_other = render_tiles::<f64>(&s, vol, &full);
        assert!(each.alpha.iter().any(|&a| a > 0.2), "the volume shows");
        let d = max_linear_diff(&each, &every_other);
        assert_eq!(
            (&each.linear, &each.alpha),
            (&every_other.linear, &every_other.alpha),
            "view ({azimuth}, {elevation}): {d}"
        );
    }
}
