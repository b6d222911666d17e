//! Accuracy on the ripples phantom against the f64 reference (docs/DESIGN.md):
//! the thesis's headline (complete ≤ 0.5 × standard, fast < standard), fixed
//! point against f32, and per-voxel against separable splatting.

mod common;

use common::*;
use hisplat_core::{Kernel, Method, Scene, Splat, Q16};
use hisplat_host::scene::reference_of;

const SIZE: u32 = 128;

fn scene(m: Method, az: f64, el: f64) -> Scene {
    smooth_scene(m, SIZE, SIZE, (az, el, 1.3))
}

/// Mean errors of (standard, fast, complete) against the reference.
fn errors(az: f64, el: f64) -> (f64, f64, f64) {
    let ph = ripples(41);
    let reference = render_phantom::<f64>(&reference_of(&scene(Method::Complete, az, el)), &ph);
    let err = |m| error(&render_phantom::<f32>(&scene(m, az, el), &ph), &reference).mean_abs;
    let e = (
        err(Method::STANDARD),
        err(Method::Fast),
        err(Method::Complete),
    );
    eprintln!(
        "view az {az} el {el:.2}: standard {:.3} fast {:.3} complete {:.3}",
        e.0, e.1, e.2
    );
    e
}

#[test]
fn complete_halves_the_error_of_standard_splatting() {
    // Near an axis, oblique, and the face diagonal.
    for (az, el) in [(10.0, 5.0), (30.0, 30.0), (45.0, 0.0)] {
        let (standard, fast, complete) = errors(az, el);
        assert!(
            complete <= 0.5 * standard,
            "complete {complete} vs standard {standard}"
        );
        assert!(fast < standard, "fast {fast} vs standard {standard}");
    }
}

#[test]
fn at_the_body_diagonal_high_resolution_splatting_still_beats_standard() {
    // Slabs are furthest apart along the ray here (√3 voxels): one sample
    // per slab limits fast and complete (see the README's table).
    let (standard, fast, complete) = errors(45.0, 35.264_389_682_754_654);
    assert!(fast < standard && complete < standard);
}

#[test]
fn fixed_point_tracks_f32() {
    let ph = ripples(41);
    for method in METHODS {
        for shading in [false, true] {
            let mut s = scene(method, 20.0, 35.0);
            if !shading {
                s.shading = None;
            }
            let a = render_phantom::<f32>(&s, &ph);
            let b = render_phantom::<Q16>(&s, &ph);
            let e = error(&a, &b);
            eprintln!(
                "{method:?} shading {shading}: fixed vs f32 mean {:.4} max {}",
                e.mean_abs, e.max_abs
            );
            assert!(e.mean_abs <= 1.0 && e.max_abs <= 4.0, "{method:?}: {e:?}");
            assert_eq!(b.stats.saturations, 0, "{method:?}");
        }
    }
}

#[test]
fn per_voxel_and_separable_splatting_agree_to_rounding() {
    let ph = ripples(41);
    for method in [
        Method::Fast,
        Method::Complete,
        Method::Intermediate { slices: 2 },
    ] {
        for kernel in [
            Kernel::Tent,
            Kernel::Cubic,
            Kernel::CatmullRom,
            Kernel::GAUSSIAN,
        ] {
            let mut s = scene(method, 20.0, 35.0);
            s.kernel = kernel;
            let sep = render_phantom::<f32>(&s, &ph);
            s.splat = Splat::PerVoxel;
            let pv = render_phantom::<f32>(&s, &ph);
            let d = max_linear_diff(&sep, &pv);
            assert!(d < 2e-5, "{method:?} {kernel:?}: {d}");
            assert!(pv.stats.splats > 0 && sep.stats.splats > 0);
        }
    }
}

/// At one sheet sample per voxel the tent's in-plane footprint is the
/// identity, and the separable path combines the slices straight into the
/// sheet; per-voxel splatting, a second implementation that still runs the
/// footprint's zero and unit taps, must give the same bits — in f32 and in
/// fixed point, shaded, from several views.
#[test]
fn tent_at_one_sample_per_voxel_splats_the_same_bits_both_ways() {
    fn same<N: hisplat_core::Num>(s: &Scene, ph: &hisplat_host::phantom::Phantom) {
        let sep = render_phantom::<N>(s, ph);
        let mut pv = s.clone();
        pv.splat = Splat::PerVoxel;
        let pv = render_phantom::<N>(&pv, ph);
        assert!(sep.linear == pv.linear, "{:?} {:?}", s.method, s.camera);
        assert!(sep.stats.splats > 0);
    }
    let ph = ripples(24);
    for method in [Method::Fast, Method::Complete, Method::INTERMEDIATE] {
        for (az, el) in [(20.0, 35.0), (0.0, 0.0), (100.0, -60.0)] {
            let mut s = scene(method, az, el);
            s.sheet_res = 1;
            same::<f32>(&s, &ph);
            same::<Q16>(&s, &ph);
        }
    }
}
