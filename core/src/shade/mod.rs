//! Shading: headlight ambient + Lambert + Blinn-Phong, light and half
//! vector along the view direction, two-sided (|N·L|), from density
//! gradients by central differences ([`gradient`]).
//!
//! Enters: a colour and the density gradient at its sample. Leaves: the lit
//! colour.

pub(crate) mod gradient;

use crate::num::Num;
use crate::plan::Plan;
use crate::scene::Shading;

/// Precomputed shading constants in the numeric type.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Light<N> {
    eye: [N; 3],
    ambient: N,
    diffuse: N,
    specular: N,
    shininess: u32,
}

impl<N: Num> Light<N> {
    pub fn new(plan: &Plan, s: Shading, sat: &mut u32) -> Self {
        let e = plan.basis.eye;
        Light {
            eye: e.map(|v| N::from_f64(v, sat)),
            ambient: N::from_f64(s.ambient as f64, sat),
            diffuse: N::from_f64(s.diffuse as f64, sat),
            specular: N::from_f64(s.specular as f64, sat),
            shininess: s.shininess,
        }
    }

    /// Shades colour `rgb` at a point whose density gradient (world axes)
    /// is `g`: `c lit + spec`.
    #[inline]
    pub fn apply(&self, rgb: &mut [N], g: [N; 3], sat: &mut u32) {
        let (lit, spec) = self.factors(g, sat);
        for c in rgb.iter_mut() {
            *c = c.mul(lit, sat).add(spec, sat);
        }
    }

    /// Shades premultiplied colour `rgb` of opacity `a`: `c lit + spec a`.
    #[inline]
    pub fn apply_premultiplied(&self, rgb: &mut [N], a: N, g: [N; 3], sat: &mut u32) {
        let (lit, spec) = self.factors(g, sat);
        let spec = spec.mul(a, sat);
        for c in rgb.iter_mut() {
            *c = c.mul(lit, sat).add(spec, sat);
        }
    }

    /// `(ambient + diffuse |N·L|, specular |N·H|^n)` for gradient `g`. A
    /// zero gradient counts as facing the viewer, without highlight.
    #[inline]
    fn factors(&self, g: [N; 3], sat: &mut u32) -> (N, N) {
        // |v| (negating Q15.16's most negative value saturates, counted).
        let abs = |v: N, sat: &mut u32| v.max(N::ZERO.sub(v, sat));
        let mut gmax = abs(g[0], sat).max(abs(g[1], sat)).max(abs(g[2], sat));
        let mut g = g;
        if N::FLOAT && !(gmax.to_f32() < f32::INFINITY) {
            // A gradient past the float range (a spacing near its limits)
            // keeps the direction of its infinite components; NaN ones
            // count as zero.
            g = g.map(|v| match v.to_f32() {
                f32::INFINITY => N::ONE,
                f32::NEG_INFINITY => N::ZERO.sub(N::ONE, sat),
                _ => N::ZERO,
            });
            gmax = abs(g[0], sat).max(abs(g[1], sat)).max(abs(g[2], sat));
        }
        if gmax == N::ZERO {
            (self.ambient.add(self.diffuse, sat), N::ZERO)
        } else {
            // Scale by the largest component first so the squares cannot
            // leave the fixed-point range whatever the spacing.
            let q = g.map(|v| v.div(gmax, sat));
            let len2 = q[0]
                .mul(q[0], sat)
                .mul_add(q[1], q[1], sat)
                .mul_add(q[2], q[2], sat);
            let dot = q[0]
                .mul(self.eye[0], sat)
                .mul_add(q[1], self.eye[1], sat)
                .mul_add(q[2], self.eye[2], sat);
            let ndl = abs(dot, sat).div(len2.sqrt(), sat).min(N::ONE);
            let lit = self.ambient.mul_add(self.diffuse, ndl, sat);
            (lit, self.specular.mul(powi(ndl, self.shininess, sat), sat))
        }
    }
}

/// `x^n` by repeated squaring (no square past the highest bit).
fn powi<N: Num>(mut x: N, mut n: u32, sat: &mut u32) -> N {
    let mut r = N::ONE;
    while n > 0 {
        if n & 1 == 1 {
            r = r.mul(x, sat);
        }
        n >>= 1;
        if n > 0 {
            x = x.mul(x, sat);
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::num::Q16;

    #[test]
    fn powi_matches_float() {
        assert_eq!(powi(0.5f64, 10, &mut 0), 1.0 / 1024.0);
        assert_eq!(powi(0.9f32, 0, &mut 0), 1.0);
        let q = powi(Q16::from_f64(0.9, &mut 0), 24, &mut 0).to_f32();
        assert!((q as f64 - libm::pow(0.9, 24.0)).abs() < 1e-3);
    }
}
