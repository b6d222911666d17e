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
        let mut rc = scene(Method::Raycast);
        rc.step = l;
        let mut im = scene(Method::Intermediate);
        im.slices = m;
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
