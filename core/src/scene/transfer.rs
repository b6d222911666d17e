//! Transfer function: density → (colour, extinction); its lookup table is
//! the classification stage's (`classify::Lut`).

use crate::error::{Error, TfRule};

/// Maximum number of control points.
pub const MAX_POINTS: usize = 16;

/// Largest extinction per unit length: `alpha = 1` maps here (`20 ln 2`, an
/// optical depth at which one unit of material lets through `2^-20`).
pub const TAU_MAX: f64 = 20.0 * core::f64::consts::LN_2;

/// One control point.
#[derive(Clone, Copy, PartialEq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ControlPoint {
    /// Density in `[0, 1]`.
    pub density: f32,
    /// Emitted colour (linear RGB in `[0, 1]`), per unit opacity.
    pub rgb: [f32; 3],
    /// Opacity of a slab one world unit thick, in `[0, 1]`.
    pub alpha: f32,
}

/// A piecewise-linear transfer function (VTK's unit-distance convention).
#[derive(Clone, Debug, PartialEq)]
pub struct TransferFunction {
    points: heapless::Vec<ControlPoint, MAX_POINTS>,
}

impl TransferFunction {
    /// From control points, densities ascending (equal densities make a
    /// step).
    pub fn new(points: &[ControlPoint]) -> Result<Self, Error> {
        let bad = |point, rule| Err(Error::BadTransferFunction { point, rule });
        if points.is_empty() || points.len() > MAX_POINTS {
            return bad(0, TfRule::Count);
        }
        let in01 = |v: f32| (0.0..=1.0).contains(&v);
        let mut prev = 0.0f32;
        for (i, p) in points.iter().enumerate() {
            let rule = if !in01(p.density) {
                TfRule::Density
            } else if !p.rgb.iter().all(|&c| in01(c)) {
                TfRule::Colour
            } else if !in01(p.alpha) {
                TfRule::Alpha
            } else if p.density < prev {
                TfRule::Ascending
            } else {
                prev = p.density;
                continue;
            };
            return bad(i + 1, rule);
        }
        let mut v = heapless::Vec::new();
        for p in points {
            // Capacity checked above.
            let _ = v.push(*p);
        }
        Ok(TransferFunction { points: v })
    }

    /// The control points.
    pub fn points(&self) -> &[ControlPoint] {
        &self.points
    }

    /// `(r, g, b, alpha)` at density `d` (clamped to the end points).
    pub fn eval(&self, d: f64) -> [f64; 4] {
        let p = &self.points;
        let get = |c: &ControlPoint| {
            [
                c.rgb[0] as f64,
                c.rgb[1] as f64,
                c.rgb[2] as f64,
                c.alpha as f64,
            ]
        };
        if d <= p[0].density as f64 {
            return get(&p[0]);
        }
        for w in p.windows(2) {
            let (a, b) = (w[0].density as f64, w[1].density as f64);
            if d <= b {
                if b <= a {
                    return get(&w[1]);
                }
                let t = (d - a) / (b - a);
                let (ca, cb) = (get(&w[0]), get(&w[1]));
                return core::array::from_fn(|i| ca[i] + t * (cb[i] - ca[i]));
            }
        }
        get(&p[p.len() - 1])
    }

    /// Extinction per world unit at density `d`: `-ln(1 - alpha)`.
    pub fn extinction(&self, d: f64) -> f64 {
        alpha_to_tau(self.eval(d)[3])
    }
}

/// `-ln(1 - alpha)`, with alpha = 1 mapped to [`TAU_MAX`].
pub fn alpha_to_tau(alpha: f64) -> f64 {
    if !(alpha > 0.0) {
        return 0.0;
    }
    let tau = -libm::log1p(-alpha);
    if tau < TAU_MAX {
        tau
    } else {
        TAU_MAX
    }
}

/// A test control point at density `d` with opacity `a` (its colour
/// varies with `d`).
#[cfg(test)]
pub(crate) fn pt(d: f32, a: f32) -> ControlPoint {
    ControlPoint {
        density: d,
        rgb: [d, 1.0 - d, 0.5],
        alpha: a,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation() {
        assert!(TransferFunction::new(&[]).is_err());
        assert!(TransferFunction::new(&[pt(0.5, 0.1), pt(0.2, 0.1)]).is_err());
        assert!(TransferFunction::new(&[pt(0.5, 1.5)]).is_err());
        assert!(TransferFunction::new(&[pt(f32::NAN, 0.5)]).is_err());
        assert!(TransferFunction::new(&[pt(0.0, 0.0); 17]).is_err());
        assert!(TransferFunction::new(&[pt(0.0, 0.0); 16]).is_ok());
        let rule = |p: &[ControlPoint]| match TransferFunction::new(p) {
            Err(Error::BadTransferFunction { point, rule }) => (point, rule),
            r => panic!("{r:?}"),
        };
        assert_eq!(rule(&[pt(0.5, 0.1), pt(0.2, 0.1)]), (2, TfRule::Ascending));
        assert_eq!(rule(&[pt(0.1, 0.1), pt(0.5, 1.5)]), (2, TfRule::Alpha));
        assert_eq!(rule(&[pt(f32::NAN, 0.5)]), (1, TfRule::Density));
        assert_eq!(rule(&[]), (0, TfRule::Count));
    }

    #[test]
    fn eval_interpolates_and_clamps() {
        let tf = TransferFunction::new(&[pt(0.2, 0.0), pt(0.6, 0.8)]).unwrap();
        assert_eq!(tf.eval(0.0)[3], 0.0);
        assert!((tf.eval(0.4)[3] - 0.4).abs() < 1e-7);
        assert!((tf.eval(1.0)[3] - 0.8).abs() < 1e-7);
        assert_eq!(alpha_to_tau(1.0), TAU_MAX);
        assert!((tf.extinction(1.0) - -libm::log(1.0 - 0.8f32 as f64)).abs() < 1e-12);
    }
}
