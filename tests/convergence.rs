//! Ray casting as the step L shrinks and intermediate-slice splatting as M
//! grows approach each other, monotonically, at a non-axis view (§4.5).

mod common;

use common::*;
use hisplat_core::Method;

#[test]
fn raycast_and_intermediate_converge_together() {
    let ph = ripples(41);
    let scene = |m| {
        let mut s = smooth_scene(m, 96, 96, (25.0, 30.0, 1.3));
        s.sheet_res = 8;
        s
    };
    let mut last = f64::INFINITY;
    for (l, m) in [(1.0, 1), (0.5, 2), (0.25, 4), (0.125, 8)] {
        let rc = scene(Method::Raycast { step: l });
        let im = scene(Method::Intermediate { slices: m });
        let d = error(
            &render_phantom::<f32>(&rc, &ph),
            &render_phantom::<f32>(&im, &ph),
        )
        .mean_abs;
        eprintln!("L = {l}, M = {m}: mean difference {d:.4}");
        assert!(d < last, "not monotone: {d} after {last}");
        last = d;
    }
    assert!(
        last < 0.5,
        "they should nearly agree at L = 1/8, M = 8: {last}"
    );
}

/// On a volume with sharp structure along every axis (thin shells), shaded
/// intermediate-slice splatting approaches the f64 reference as M grows,
/// because its z gradient spans the shading offset like the ray caster's
/// (M planes), not the neighbouring plane 1/M away. Measured, 64², az 30
/// el 30: M = 2, 4, 8 → 5.93, 3.20, 1.27 (with the neighbouring-plane
/// difference: 6.54, 3.91, 2.38 — an MRI head at an axis view even got
/// worse with M: 0.80, 0.91, 1.35 against 0.50 for `complete`).
#[test]
fn shaded_intermediate_converges_on_sharp_structure() {
    let ph = hisplat_host::phantom::shells(48);
    let mut scene = hisplat_host::scene::ripples_scene(Method::RAYCAST, 64, 64);
    scene.camera.azimuth = 30.0;
    scene.camera.elevation = 30.0;
    let reference = render_phantom::<f64>(&hisplat_host::scene::reference_of(&scene), &ph);
    let errors: Vec<f64> = [2, 4, 8]
        .iter()
        .map(|&m| {
            let mut s = scene.clone();
            s.method = Method::Intermediate { slices: m };
            error(&render_phantom::<f32>(&s, &ph), &reference).mean_abs
        })
        .collect();
    assert!(
        errors[1] < 0.6 * errors[0] && errors[2] < 0.5 * errors[1],
        "errors for M = 2, 4, 8: {errors:?}"
    );
}
