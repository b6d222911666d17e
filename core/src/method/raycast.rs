//! Ray casting (Alg 1): point samples every `step` along each ray through
//! the box, reconstructed with the scene's kernel, classified, shaded and
//! composited front to back. The reference method.

use crate::classify::Opacity;
use crate::composite::{final_colour, over, projected_colour, UNSEEN};
use crate::frame::{Frame, Source};
use crate::num::Num;
use crate::plan::Tile;
use crate::reconstruct::footprint::MAX_TAPS;
use crate::shade::gradient;
use crate::stats::Stats;

pub(crate) fn render<N: Num>(
    f: &Frame<N>,
    t: &mut Tile,
    step: f64,
    emit: &mut impl FnMut(u32, u32, [f32; 4]),
    progress: &mut impl FnMut(u32),
) {
    let colour = f.plan.colour();
    let bg = f.plan.scene.background;
    let (tile, stats, sat) = (t.rect, &mut t.stats, &mut t.sat);
    for py in tile.y..tile.y + tile.h {
        progress(1);
        for px in tile.x..tile.x + tile.w {
            if let Some(max) = f.plan.projection() {
                let d = extreme(f, (px, py), step, max, stats, sat);
                emit(px, py, projected_colour(&f.classify.lut, d, bg, sat));
                continue;
            }
            let mut acc = [N::ZERO, N::ZERO, N::ZERO, N::ONE];
            if colour {
                ray::<N, 4>(f, (px, py), step, &mut acc, stats, sat);
                emit(px, py, final_colour(colour, &acc, bg));
            } else {
                let acc = &mut acc[3..];
                ray::<N, 1>(f, (px, py), step, acc, stats, sat);
                emit(px, py, final_colour(colour, acc, bg));
            }
        }
    }
}

/// The part `[s0, s1]` of the ray `q - s e` inside the box, if any. A box
/// with no volume (a dimension of one sample) holds no medium.
fn clip(q: [f64; 3], e: [f64; 3], half: [f64; 3]) -> Option<(f64, f64)> {
    let (mut s0, mut s1) = (f64::NEG_INFINITY, f64::INFINITY);
    for i in 0..3 {
        if half[i] <= 0.0 {
            return None;
        }
        if libm::fabs(e[i]) < 1e-300 {
            if libm::fabs(q[i]) > half[i] {
                return None;
            }
            continue;
        }
        let (a, b) = ((q[i] - half[i]) / e[i], (q[i] + half[i]) / e[i]);
        s0 = s0.max(a.min(b));
        s1 = s1.min(a.max(b));
    }
    (s1 > s0).then_some((s0, s1))
}

/// The part of pixel `(px, py)`'s ray inside the box, as `n` samples
/// `dt` apart from `q - s0 e`: `(q, s0, dt, n)`.
#[inline(always)]
fn samples(
    plan: &crate::plan::Plan,
    (px, py): (u32, u32),
    step: f64,
) -> Option<([f64; 3], f64, f64, u64)> {
    let e = plan.basis.eye;
    let half: [f64; 3] =
        core::array::from_fn(|i| (plan.dims[i] - 1) as f64 * plan.spacing[i] / 2.0);
    let q = plan.pixel_origin(px, py);
    let (s0, s1) = clip(q, e, half)?;
    let len = s1 - s0;
    let n = libm::ceil(len / step).max(1.0) as u64;
    Some((q, s0, len / n as f64, n))
}

/// The largest (`max`) or smallest density of the ray's samples (the
/// sentinel `∓UNSEEN` when it misses the box).
fn extreme<N: Num>(
    f: &Frame<N>,
    px: (u32, u32),
    step: f64,
    max: bool,
    stats: &mut Stats,
    sat: &mut u32,
) -> N {
    let plan = f.plan;
    let mut best = N::from_f64(if max { -UNSEEN } else { UNSEEN }, sat);
    let Some((q, s0, dt, n)) = samples(plan, px, step) else {
        return best;
    };
    let e = plan.basis.eye;
    stats.ray_samples += n;
    for i in 0..n {
        let s = s0 + (i as f64 + 0.5) * dt;
        let p = plan.to_index([0, 1, 2].map(|a| q[a] - s * e[a]));
        if clipped(plan, p) {
            continue;
        }
        let d = density(f, p, sat);
        best = if max { best.max(d) } else { best.min(d) };
    }
    best
}

fn ray<N: Num, const CH: usize>(
    f: &Frame<N>,
    (px, py): (u32, u32),
    step: f64,
    acc: &mut [N],
    stats: &mut Stats,
    sat: &mut u32,
) {
    let plan = f.plan;
    let e = plan.basis.eye;
    let Some((q, s0, dt, n)) = samples(plan, (px, py), step) else {
        return;
    };
    let dt_opacity = Opacity::Length(N::from_f64(dt, sat));
    let early = plan.early::<N>(sat);
    let grad_off = plan.scene.shading.map_or(0.0, |s| s.offset as f64);
    let inv_span: [N; 3] = if grad_off > 0.0 {
        gradient::inverse_spans(grad_off, plan.spacing, sat)
    } else {
        [N::ZERO; 3]
    };
    stats.ray_samples += n;
    for i in 0..n {
        let s = s0 + (i as f64 + 0.5) * dt;
        let x = [0, 1, 2].map(|a| q[a] - s * e[a]);
        let p = plan.to_index(x);
        if clipped(plan, p) {
            continue;
        }
        if f.occupancy().is_some_and(|o| !o.sample_may_show(p)) {
            continue; // in a brick the transfer function makes transparent
        }
        let d = density(f, p, sat);
        let g = |sat: &mut u32| {
            let d = |x, sat: &mut u32| density(f, x, sat);
            Some(gradient::around(&inv_span, p, grad_off, d, sat))
        };
        let sample = f.classify.sample::<CH>(d, dt_opacity, g, sat);
        if sample[CH - 1] <= N::ZERO {
            continue;
        }
        over(acc, &sample, sat);
        if let Some(e) = early {
            if acc[acc.len() - 1] < e {
                break;
            }
        }
    }
}

/// Whether the clip leaves out the sample at index position `p`.
#[inline(always)]
fn clipped(plan: &crate::plan::Plan, p: [f64; 3]) -> bool {
    plan.clip().is_some_and(|c| !c.holds(p[c.axis]))
}

/// A field's density as the renderer takes it: clamped to `[0, 1]`, NaN as
/// 0 (the rule for volume samples).
fn clamp_density(d: f64) -> f64 {
    if d.is_nan() {
        0.0
    } else {
        d.clamp(0.0, 1.0)
    }
}

/// The reconstructed density at index position `p`: `Σ d h(x-i) h(y-j) h(z-k)`.
fn density<N: Num>(f: &Frame<N>, p: [f64; 3], sat: &mut u32) -> N {
    let vol = match &f.source {
        Source::Samples(vol) => vol,
        Source::Field(field) => return N::from_f64(clamp_density(field.density(p)), sat),
        Source::Wavelet { .. } => return N::ZERO, // the plan routes these elsewhere
    };
    let kernel = f.plan.scene.kernel;
    let r = kernel.radius();
    let mut first = [0i64; 3];
    let mut w = [[N::ZERO; MAX_TAPS]; 3];
    let mut len = [0usize; 3];
    for a in 0..3 {
        first[a] = libm::ceil(p[a] - r) as i64;
        let last = libm::floor(p[a] + r) as i64;
        let n = ((last - first[a] + 1).max(0) as usize).min(MAX_TAPS);
        for t in 0..n {
            w[a][t] = N::from_f64(kernel.eval(p[a] - (first[a] + t as i64) as f64), sat);
        }
        len[a] = n;
    }
    let mut sum = N::ZERO;
    for tz in 0..len[2] {
        if w[2][tz] == N::ZERO {
            continue;
        }
        let mut sy = N::ZERO;
        for ty in 0..len[1] {
            if w[1][ty] == N::ZERO {
                continue;
            }
            let mut sx = N::ZERO;
            for tx in 0..len[0] {
                if w[0][tx] == N::ZERO {
                    continue;
                }
                let pos = [
                    first[0] + tx as i64,
                    first[1] + ty as i64,
                    first[2] + tz as i64,
                ];
                let d: N = vol.density(pos, sat);
                sx = sx.mul_add(d, w[0][tx], sat);
            }
            sy = sy.mul_add(sx, w[1][ty], sat);
        }
        sum = sum.mul_add(sy, w[2][tz], sat);
    }
    sum
}
