//! Accuracy on the ripples phantom against the f64 reference (DESIGN.md §7):
//! the thesis's headline (complete ≤ 0.5 × standard, fast < standard) and
//! fixed point against f32.

mod common;

use common::*;
use hisplat_core::{Camera, Method, Q16};
use hisplat_host::scene::{reference_of, ripples_scene};

/// Three views: near the slicing axis, oblique, and the diagonal.
const VIEWS: [(f64, f64); 3] = [(10.0, 5.0), (20.0, 35.0), (45.0, 35.264_389_682_754_654)];
const SIZE: u32 = 128;

#[test]
fn complete_halves_the_error_of_standard_splatting() {
    let ph = ripples(41);
    for (az, el) in VIEWS {
        let scene_for = |m| {
            let mut s = ripples_scene(m, SIZE, SIZE);
            s.camera = Camera {
                azimuth: az,
                elevation: el,
                zoom: 1.3,
            };
            s
        };
        let reference = render_phantom::<f64>(&reference_of(&scene_for(Method::Complete)), &ph);
        let err = |m| error(&render_phantom::<f32>(&scene_for(m), &ph), &reference).mean_abs;
        let (standard, fast, complete) = (
            err(Method::Standard),
            err(Method::Fast),
            err(Method::Complete),
        );
        eprintln!(
            "view az {az} el {el:.2}: standard {standard:.3} fast {fast:.3} complete {complete:.3}"
        );
        assert!(
            complete <= 0.5 * standard,
            "complete {complete} vs standard {standard}"
        );
        assert!(fast < standard, "fast {fast} vs standard {standard}");
    }
}

#[test]
fn fixed_point_tracks_f32() {
    let ph = ripples(41);
    for method in [
        Method::Raycast,
        Method::Standard,
        Method::Fast,
        Method::Complete,
        Method::Intermediate,
    ] {
        for shading in [false, true] {
            let mut s = ripples_scene(method, SIZE, SIZE);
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
