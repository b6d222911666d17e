//! Pre-integrated segments: the colour and opacity of the ray between two
//! consecutive planes, for a density that varies linearly from the front
//! plane's value to the back plane's (Engel, Kraus and Ertl 2001).
//!
//! One sample per slab (the thesis's rule) misses thin opacity bands when
//! the planes are far apart along the ray — up to √3 voxels at a diagonal
//! view. A segment table integrates the transfer function between the two
//! densities instead: the opacity `1 - exp(-L ∫τ / Δd)` is exact for the
//! linear ramp; the colour is the τ-weighted mean colour times that
//! opacity (self-attenuation inside one segment is neglected).

use crate::num::{bilerp, Num};
use crate::scene::transfer::{alpha_to_tau, TransferFunction};

/// A `side × side` table indexed by (front, back) density, rows of
/// `[r a, g a, b a, a]` (premultiplied) or `[a]`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Segments<'a, N> {
    table: &'a [N],
    side: usize,
    channels: usize,
}

/// The most cells (`side - 1`) whose integrals [`Segments::build`] keeps
/// on its stack (4 KiB; none on bare metal, where the stack is the budget:
/// the frame's setup would carry them whether it pre-integrates or not).
const CACHED: usize = if cfg!(target_os = "none") { 0 } else { 128 };

/// Gauss–Legendre nodes and weights on `[0, 1]` (4 points).
const GL4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_9),
    (0.330_009_478_207_571_9, 0.326_072_577_431_273_1),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_1),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_9),
];

impl<'a, N: Num> Segments<'a, N> {
    /// Values per entry.
    pub const fn channels(colour: bool) -> usize {
        if colour {
            4
        } else {
            1
        }
    }

    /// Builds the table for segments `len` world units long into `out`
    /// (`side² × channels` long).
    pub fn build(
        tf: &TransferFunction,
        side: usize,
        colour: bool,
        len: f64,
        out: &'a mut [N],
        sat: &mut u32,
    ) -> Segments<'a, N> {
        let ch = Self::channels(colour);
        let h = 1.0 / (side - 1) as f64;
        // ∫ τ and ∫ c τ over one grid cell [i h, (i+1) h].
        let cell = |i: usize| {
            let mut acc = [0.0f64; 4];
            for (x, w) in GL4 {
                let v = tf.eval((i as f64 + x) * h);
                let tau = alpha_to_tau(v[3]);
                acc[0] += w * h * tau;
                for c in 0..3 {
                    acc[c + 1] += w * h * tau * v[c];
                }
            }
            acc
        };
        // The cells' integrals, each evaluated once rather than once per
        // row that crosses it (4·side² transfer-function evaluations and
        // logarithms: the table took 6.7 % of a pre-integrated lateral
        // frame of the head, 1.9 % after);
        // the same values summed in the same order, so the same table.
        // Tables beyond the cache's reach evaluate them as they go.
        let mut cache = [[0.0f64; 4]; CACHED];
        let cached = CACHED > 0 && side - 1 <= CACHED;
        if cached {
            for (i, c) in cache.iter_mut().enumerate().take(side - 1) {
                *c = cell(i);
            }
        }
        let cell = |i: usize| if cached { cache[i] } else { cell(i) };
        let entry = |integral: [f64; 4], span: f64, point: f64| -> [f64; 4] {
            if span <= 0.0 {
                // Equal densities: a constant medium.
                let v = tf.eval(point);
                let a = -libm::expm1(-alpha_to_tau(v[3]) * len);
                return [v[0] * a, v[1] * a, v[2] * a, a];
            }
            let a = -libm::expm1(-integral[0] / span * len);
            let k = if integral[0] > 0.0 {
                a / integral[0]
            } else {
                0.0
            };
            [integral[1] * k, integral[2] * k, integral[3] * k, a]
        };
        for i in 0..side {
            // Integrals from density i·h to j·h, accumulated outwards from j = i.
            for dir in [1i64, -1] {
                let mut integral = [0.0f64; 4];
                let mut j = i as i64;
                loop {
                    let e = entry(
                        integral,
                        (j - i as i64).unsigned_abs() as f64 * h,
                        i as f64 * h,
                    );
                    let dst = &mut out[(i * side + j as usize) * ch..][..ch];
                    let src = if colour { &e[..] } else { &e[3..] };
                    for (o, v) in dst.iter_mut().zip(src) {
                        *o = N::from_f64(*v, sat);
                    }
                    let next = j + dir;
                    if next < 0 || next >= side as i64 {
                        break;
                    }
                    let c = cell(j.min(next) as usize);
                    for k in 0..4 {
                        integral[k] += c[k];
                    }
                    j = next;
                }
            }
        }
        Segments {
            table: out,
            side,
            channels: ch,
        }
    }

    /// The segment from density `front` to `back`, bilinearly interpolated:
    /// the first `C` values of an entry.
    #[inline(always)]
    pub fn lookup<const C: usize>(&self, front: N, back: N, sat: &mut u32) -> [N; C] {
        let ch = self.channels;
        let (i, fi) = front.table_pos(self.side - 1);
        let (j, fj) = back.table_pos(self.side - 1);
        let at = |a: usize, b: usize| &self.table[(a * self.side + b) * ch..][..C];
        let (e00, e01, e10, e11) = (at(i, j), at(i, j + 1), at(i + 1, j), at(i + 1, j + 1));
        let mix = |c: usize, sat: &mut u32| bilerp([e00[c], e01[c], e10[c], e11[c]], fj, fi, sat);
        if cfg!(target_os = "none") {
            // Bare metal: the smaller code (as `Lut::lookup`).
            return core::array::from_fn(|c| mix(c, sat));
        }
        // A loop: `array::from_fn`'s closure was left out of line (7 % of
        // a pre-integrated frame of a head).
        let mut out = [N::ZERO; C];
        for (c, o) in out.iter_mut().enumerate() {
            *o = mix(c, sat);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::transfer::ControlPoint;

    fn tf() -> TransferFunction {
        TransferFunction::new(&[
            ControlPoint {
                density: 0.0,
                rgb: [0.0, 0.0, 1.0],
                alpha: 0.0,
            },
            ControlPoint {
                density: 1.0,
                rgb: [1.0, 0.0, 0.0],
                alpha: 0.8,
            },
        ])
        .unwrap()
    }

    #[test]
    fn opacity_is_exact_for_a_linear_ramp() {
        // Sides within the cells' cache and beyond it.
        ramp(33, &mut [0f64; 33 * 33 * 4]);
        const BEYOND: usize = 131;
        const { assert!(BEYOND - 1 > CACHED) };
        ramp(BEYOND, &mut [0f64; BEYOND * BEYOND * 4]);
    }

    fn ramp(side: usize, buf: &mut [f64]) {
        let t = tf();
        let s = Segments::build(&t, side, true, 1.5, buf, &mut 0);
        let last = side - 1;
        for (i, j) in [
            (0usize, last),
            (last, 0),
            (last / 4, 3 * last / 4),
            (last / 2, last / 2),
        ] {
            let (df, db) = (i as f64 / last as f64, j as f64 / last as f64);
            // Reference: fine midpoint rule along the segment.
            let n = 20_000;
            let mut tau = 0.0;
            for k in 0..n {
                let d = df + (db - df) * (k as f64 + 0.5) / n as f64;
                tau += t.extinction(d) / n as f64;
            }
            let a = 1.0 - libm::exp(-tau * 1.5);
            let e: [f64; 4] = s.lookup(df, db, &mut 0);
            assert!((e[3] - a).abs() < 1e-6, "({i},{j}): {} vs {a}", e[3]);
        }
        // Symmetric in opacity, not in colour order (colour is a weighted mean).
        let (a, b): ([f64; 4], [f64; 4]) =
            (s.lookup(0.25, 0.75, &mut 0), s.lookup(0.75, 0.25, &mut 0));
        assert!((a[3] - b[3]).abs() < 1e-12);
    }
}
