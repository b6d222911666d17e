//! Ray casting a closed-form field (`Frame::field`): the analytic reference
//! of the ripples phantom that `hisplat tradeoff` measures against.

mod common;

use common::{error, max_linear_diff, smooth_scene, THREADS};
use hisplat_core::{Field, Frame, Method, Plan, Samples, Volume};
use hisplat_host::frame::Input;
use hisplat_host::phantom::{self, RipplesField};
use hisplat_host::{bands, render, Rendered};

/// The tent (trilinear) interpolant of samples, zero outside the grid: the
/// field that a tent-kernel ray caster reconstructs from them.
#[derive(Debug)]
struct Trilinear<'a> {
    dims: [usize; 3],
    data: &'a [f32],
}

impl Field for Trilinear<'_> {
    fn density(&self, p: [f64; 3]) -> f64 {
        let at = |i: [i64; 3]| -> f64 {
            let inside = (0..3).all(|a| i[a] >= 0 && (i[a] as usize) < self.dims[a]);
            if !inside {
                return 0.0;
            }
            let [x, y, z] = i.map(|v| v as usize);
            self.data[x + self.dims[0] * (y + self.dims[1] * z)] as f64
        };
        let f = p.map(f64::floor);
        let t = [0, 1, 2].map(|a| p[a] - f[a]);
        let mut sum = 0.0;
        for corner in 0..8 {
            let mut w = 1.0;
            let mut i = [0i64; 3];
            for a in 0..3 {
                let up = (corner >> a) & 1 == 1;
                i[a] = f[a] as i64 + up as i64;
                w *= if up { t[a] } else { 1.0 - t[a] };
            }
            sum += w * at(i);
        }
        sum
    }
}

fn cast(
    scene: &hisplat_core::Scene,
    dims: [usize; 3],
    spacing: [f64; 3],
    f: &dyn Field,
) -> Rendered {
    let plan = Plan::new(scene, dims, spacing).unwrap();
    let tiles = bands(scene.width, scene.height, 16);
    render::<f64>(&plan, Input::Field(f), &tiles, THREADS).unwrap()
}

#[test]
fn a_field_that_interpolates_the_samples_renders_like_them() {
    let ph = phantom::ripples(17);
    let vol = Volume::new(Samples::F32(&ph.data), ph.dims).unwrap();
    for view in [(10.0, 5.0, 1.3), (30.0, 30.0, 1.3)] {
        let scene = smooth_scene(Method::Raycast { step: 0.25 }, 48, 48, view);
        let plan = Plan::new(&scene, ph.dims, [1.0; 3]).unwrap();
        let sampled = render::<f64>(&plan, vol, &bands(48, 48, 16), THREADS).unwrap();
        let field = Trilinear {
            dims: ph.dims,
            data: &ph.data,
        };
        let cast = cast(&scene, ph.dims, [1.0; 3], &field);
        let d = max_linear_diff(&sampled, &cast);
        assert!(d < 1e-9, "view {view:?}: linear difference {d}");
    }
}

#[test]
fn sampled_references_converge_to_the_analytic_one() {
    // The same box ([-1, 1]³ scaled to 40 units) sampled ever more finely
    // (measured: 11.0, 10.8, 5.9, 1.6 grey levels for n = 11, 21, 41, 81;
    // the phantom is aliased until about 41³, then the tent kernel's
    // second order shows).
    let mut last = f64::INFINITY;
    let mut errors = Vec::new();
    for n in [11, 21, 41, 81] {
        let ph = phantom::ripples(n);
        let h = 40.0 / (n - 1) as f64;
        let vol = Volume::new(Samples::F32(&ph.data), ph.dims)
            .unwrap()
            .with_spacing([h; 3])
            .unwrap();
        let scene = smooth_scene(
            Method::Raycast { step: 0.25 * h },
            64,
            64,
            (30.0, 30.0, 1.3),
        );
        let plan = Plan::new(&scene, ph.dims, [h; 3]).unwrap();
        let sampled = render::<f64>(&plan, vol, &bands(64, 64, 16), THREADS).unwrap();
        let analytic = cast(&scene, ph.dims, [h; 3], &RipplesField { n });
        let e = error(&sampled, &analytic).mean_abs;
        assert!(e < last, "n = {n}: error {e} did not fall below {last}");
        last = e;
        errors.push(e);
    }
    assert!(
        errors[3] < errors[2] / 3.0,
        "halving h from 41³ to 81³ cuts the error by more than 3: {errors:?}"
    );
}

#[test]
fn only_ray_casting_renders_a_field() {
    let scene = smooth_scene(Method::Complete, 8, 8, (0.0, 0.0, 1.0));
    let plan = Plan::new(&scene, [9; 3], [1.0; 3]).unwrap();
    let mut tables = vec![0f32; plan.memory(8, 8).unwrap().tables()];
    assert!(Frame::field(&plan, &RipplesField { n: 9 }, &mut tables).is_err());
}

/// A field that answers NaN, infinities and out-of-range values renders
/// exactly as the same field with the rule applied by hand (clamped to
/// [0, 1], NaN as 0), and finite.
#[derive(Debug)]
struct Wild {
    tame: bool,
}

impl Field for Wild {
    fn density(&self, p: [f64; 3]) -> f64 {
        let d = match (p[0] * 7.0 + p[1] * 3.0) as i64 % 4 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => -1e300,
            _ => 0.5 + 0.4 * (p[2] * 0.7).sin(),
        };
        match (self.tame, d.is_nan()) {
            (false, _) => d,
            (true, true) => 0.0,
            (true, false) => d.clamp(0.0, 1.0),
        }
    }
}

#[test]
fn wild_fields_follow_the_volume_rule() {
    let scene = smooth_scene(Method::Raycast { step: 0.5 }, 16, 16, (30.0, 30.0, 1.3));
    let wild = cast(&scene, [9; 3], [1.0; 3], &Wild { tame: false });
    let tame = cast(&scene, [9; 3], [1.0; 3], &Wild { tame: true });
    assert!(wild
        .linear
        .iter()
        .flatten()
        .all(|c| c.is_finite() && *c >= 0.0));
    assert_eq!(wild.linear, tame.linear);
}
