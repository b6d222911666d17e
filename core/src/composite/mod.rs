//! Compositing: samples over a pixel's accumulator front to back, the warp
//! that carries a sheet into the tile, and a finished pixel's colour.
//!
//! Enters: premultiplied samples per pixel. Leaves: linear colour with the
//! background composited behind.

mod columns;
pub(crate) mod finished;
pub(crate) mod walker;

use crate::classify::Lut;
use crate::num::{bilerp, Num};
use crate::plan::{Plan, Rect, Region};

/// The linear colour of a finished pixel from its accumulator
/// (`[r, g, b, T, …]`, or `[T, …]` in absorption-only mode), background
/// composited, and its opacity `1 - T`.
#[inline]
pub(crate) fn final_colour<N: Num>(colour: bool, acc: &[N], bg: [f32; 3]) -> [f32; 4] {
    if colour {
        let t = acc[3].to_f32();
        // (Spelled out: a map over the channels' array was left out of
        // line once the plane loop grew — 3 % of a 128² ripples frame.)
        let c = |k: usize| acc[k].to_f32() + t * bg[k];
        [c(0), c(1), c(2), 1.0 - t]
    } else {
        let g = 1.0 - acc[0].to_f32();
        [g, g, g, g]
    }
}

/// The projections' sentinel magnitude: a pixel whose extreme density is
/// still at `-UNSEEN` (maximum) or `UNSEEN` (minimum) saw no sample.
pub(crate) const UNSEEN: f64 = 256.0;

/// A projected pixel's colour: the table's colour at its extreme density
/// `d`, opaque, or the background (transparent) when no sample reached it.
#[inline]
pub(crate) fn projected_colour<N: Num>(
    lut: &Lut<N>,
    d: N,
    bg: [f32; 3],
    sat: &mut u32,
) -> [f32; 4] {
    let seen = N::from_f64(UNSEEN / 2.0, sat);
    if d > seen || d < N::ZERO.sub(seen, sat) {
        return [bg[0], bg[1], bg[2], 0.0];
    }
    let (rgb, _) = lut.colour_tau(d.clamp01(), sat);
    [rgb[0].to_f32(), rgb[1].to_f32(), rgb[2].to_f32(), 1.0]
}

/// Composites one sample `(premultiplied rgb, alpha)` (or `[alpha]`) into
/// the first `CH` values of accumulator `acc` front to back: `C += T c;
/// T -= T a`. (The channel count is a constant: the loop unrolls and checks
/// no bounds.)
#[inline(always)]
pub(crate) fn over<N: Num, const CH: usize>(acc: &mut [N], sample: &[N; CH], sat: &mut u32) {
    let Some(acc) = acc.get_mut(..CH) else {
        return;
    };
    let t = acc[CH - 1];
    for c in 0..CH - 1 {
        acc[c] = acc[c].mul_add(t, sample[c], sat);
    }
    acc[CH - 1] = t.sub(t.mul(sample[CH - 1], sat), sat).max(N::ZERO);
}

/// The warp-once output: every pixel of `tile` interpolates the
/// accumulators (`[C…, T]` and what follows) of its four intermediate
/// neighbours in `inter` (row-major, `stride` values each; outside it, the
/// empty accumulator) and calls `emit(x, y, colour)` with the finished
/// colour, row by row.
pub(crate) fn resample<N: Num>(
    plan: &Plan,
    (tile, inter): (Rect, Region),
    (accum, stride): (&[N], usize),
    sat: &mut u32,
    emit: &mut impl FnMut(u32, u32, [f32; 4]),
) {
    let colour = plan.colour();
    let ch = if colour { 4 } else { 1 };
    let bg = plan.scene.background;
    let [wu, wv] = plan.warp;
    let (ub, vb) = (wu.base as f32, wv.base as f32);
    let (ux, uy, vx, vy) = (wu.dx as f32, wu.dy as f32, wv.dx as f32, wv.dy as f32);
    let width = inter.width() as i64;
    let mut empty = [N::ZERO; 4];
    empty[ch - 1] = N::ONE;
    // An intermediate sample's accumulator (`None` outside `inter`: the
    // empty one).
    let at = |a: i64, b: i64| {
        let (da, db) = (a.wrapping_sub(inter.m0), b.wrapping_sub(inter.n0));
        if da < 0 || db < 0 || da >= width || b > inter.n1 {
            return None;
        }
        // (Saturating: a far-off sample reads past the end, as nothing.)
        let k = (db as u64)
            .saturating_mul(width as u64)
            .saturating_add(da as u64)
            .saturating_mul(stride as u64);
        let k = usize::try_from(k).unwrap_or(usize::MAX);
        accum.get(k..k.saturating_add(ch))
    };
    for py in tile.y..tile.y + tile.h {
        for px in tile.x..tile.x + tile.w {
            let u = ub + py as f32 * uy + px as f32 * ux;
            let v = vb + py as f32 * vy + px as f32 * vx;
            // Far outside every sheet (or NaN): the background.
            let (a, b) = (libm::floorf(u), libm::floorf(v));
            let px_acc: [N; 4] = if libm::fabsf(a) < 1e9 && libm::fabsf(b) < 1e9 {
                let (fa, fb) = (N::from_fraction(u - a, sat), N::from_fraction(v - b, sat));
                let (a, b) = (a as i64, b as i64);
                let corners = [at(a, b), at(a + 1, b), at(a, b + 1), at(a + 1, b + 1)];
                core::array::from_fn(|c| {
                    if c >= ch {
                        return N::ZERO;
                    }
                    let value = |q: Option<&[N]>| q.map_or(empty[c], |v| v[c]);
                    bilerp(corners.map(value), fa, fb, sat)
                })
            } else {
                empty
            };
            emit(px, py, final_colour(colour, &px_acc[..ch], bg));
        }
    }
}
