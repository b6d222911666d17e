//! The warp: every pixel of a tile whose ray meets a plane's sheet, with
//! its bilinear footprint there (the pixel walker of the high-resolution
//! methods).

use crate::num::{bilerp, Num};
use crate::plan::{Rect, Region, Tile};
use crate::reconstruct::occupancy::Mask;

/// One pixel's bilinear footprint on the sheet: the lower corner, the
/// upper corner (clamped to the sheet) and the weights.
pub(crate) struct Bilinear<N> {
    pub lo: (i64, i64),
    pub hi: (i64, i64),
    pub fx: N,
    pub fy: N,
    /// The sheet coordinates themselves.
    pub uv: (f32, f32),
}

impl<N: Num> Bilinear<N> {
    /// The four samples' offsets (in samples) in a row-major `region`.
    #[inline(always)]
    pub fn idx(&self, r: &Region) -> [usize; 4] {
        let w = r.width();
        let at = |m: i64, n: i64| (m - r.m0) as usize + (n - r.n0) as usize * w;
        let ((i, j), (i1, j1)) = (self.lo, self.hi);
        [at(i, j), at(i1, j), at(i, j1), at(i1, j1)]
    }

    /// Interpolates channel `c` of the `CH`-channel samples at `idx`.
    #[inline(always)]
    pub fn lerp<const CH: usize>(
        &self,
        data: &[N],
        idx: &[usize; 4],
        c: usize,
        sat: &mut u32,
    ) -> N {
        let v = |k: usize| data.get(idx[k] * CH + c).copied().unwrap_or(N::ZERO);
        self.mix([v(0), v(1), v(2), v(3)], sat)
    }

    /// Interpolates the four corner values (in [`Bilinear::idx`] order).
    #[inline(always)]
    pub fn mix(&self, c: [N; 4], sat: &mut u32) -> N {
        bilerp(c, self.fx, self.fy, sat)
    }
}

/// Calls `body(accumulator, footprint, corners)` for every pixel of the tile
/// whose ray meets the sheet at plane `z`, is not terminated, whose
/// footprint lies in `region`, whose cell `(i, j)–(i1, j1)` the `mask`
/// (when given) says may show, and for which `corners` answers (what it
/// read there, or `None` to skip the pixel).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn for_each_pixel<N: Num, C>(
    t: &mut Tile,
    z: f64,
    region: Region,
    mask: Option<&Mask<N>>,
    (accum, stride): (&mut [N], usize),
    corners: impl Fn([i64; 4]) -> Option<C>,
    mut body: impl FnMut(&mut [N], &Bilinear<N>, C, &mut u32),
) {
    let (plan, tile) = (t.plan, t.rect);
    let early = plan.early::<N>(&mut t.sat);
    let (sat, visits) = (&mut t.sat, &mut t.stats.pixel_visits);
    let [wu, wv] = plan.warp;
    let ub = (wu.base + z * wu.dz) as f32;
    let vb = (wv.base + z * wv.dz) as f32;
    let (ux, uy, vx, vy) = (wu.dx as f32, wu.dy as f32, wv.dx as f32, wv.dy as f32);
    let (sw, sh) = ((plan.sheet[0] - 1) as f32, (plan.sheet[1] - 1) as f32);
    // The cell test in 32 bits (two instructions fewer per comparison on
    // 32-bit cores): pixel cells lie in [0, 2^20], so clamping the bounds
    // to i32 keeps every answer.
    let narrow = |v: i64| v.clamp(i32::MIN as i64, i32::MAX as i64) as i32;
    let (last_m, last_n) = (
        narrow(plan.sheet[0] as i64 - 1),
        narrow(plan.sheet[1] as i64 - 1),
    );
    let t_index = if plan.colour() { 3 } else { 0 };
    let (m0, m1, n0, n1) = (
        narrow(region.m0),
        narrow(region.m1),
        narrow(region.n0),
        narrow(region.n1),
    );
    // Rows are clipped to the region (inside the sheet), not the sheet: a
    // pixel outside it is skipped below anyway.
    let (ru, rv) = (
        (region.m0.max(0) as f32, (region.m1 as f32).min(sw)),
        (region.n0.max(0) as f32, (region.n1 as f32).min(sh)),
    );
    for py in tile.y..tile.y + tile.h {
        let au = ub + py as f32 * uy;
        let av = vb + py as f32 * vy;
        let (x0, x1) = row_span((au, ux, ru), (av, vx, rv), tile);
        let row0 = (py - tile.y) as usize * tile.w as usize;
        for px in x0..x1 {
            let u = au + px as f32 * ux;
            let v = av + px as f32 * vx;
            if !(u >= 0.0 && u <= sw && v >= 0.0 && v <= sh) {
                continue;
            }
            // u, v are in [0, 2^20]: an i32 conversion is exact and, unlike
            // f32 -> i64, a single instruction on 32-bit cores.
            let (i, j) = (u as i32, v as i32);
            let i1 = (i + 1).min(last_m);
            let j1 = (j + 1).min(last_n);
            if i < m0 || i1 > m1 || j < n0 || j1 > n1 {
                continue; // outside what the plane reads (or can show)
            }
            let acc_i = (row0 + (px - tile.x) as usize) * stride;
            let Some(acc) = accum.get_mut(acc_i..acc_i + stride) else {
                continue;
            };
            if let Some(e) = early {
                if acc[t_index] < e {
                    continue;
                }
            }
            let (i, j, i1, j1) = (i as i64, j as i64, i1 as i64, j1 as i64);
            if mask.is_some_and(|m| !m.may_show(i, j, i1, j1)) {
                continue;
            }
            *visits += 1;
            let Some(c) = corners([i, j, i1, j1]) else {
                continue;
            };
            let b = Bilinear {
                lo: (i, j),
                hi: (i1, j1),
                fx: N::from_fraction(u - i as f32, sat),
                fy: N::from_fraction(v - j as f32, sat),
                uv: (u, v),
            };
            body(acc, &b, c, sat);
        }
    }
}

/// The fraction of the segment from sheet point `uv` (inside `[0, size]`)
/// to `uv + step` that stays inside the sheet.
pub(crate) fn inside_fraction(uv: (f32, f32), step: [f32; 2], size: [f32; 2]) -> f32 {
    let mut t = 1.0f32;
    for (x, (dx, s)) in [uv.0, uv.1].into_iter().zip(step.into_iter().zip(size)) {
        let end = x + dx;
        if end < 0.0 {
            t = t.min(x / (x - end));
        } else if end > s {
            t = t.min((s - x) / (end - x));
        }
    }
    t.clamp(0.0, 1.0)
}

/// An axis of a tile row: the sheet coordinate `a + px d` of pixel `px`
/// and the interval `[lo, hi]` it must lie in.
type Axis = (f32, f32, (f32, f32));

/// Columns `[x0, x1)` of the tile row whose sheet coordinates may lie in
/// both axes' intervals: a conservative interval, in single precision (a
/// row's bounds cost a few FPU operations, not soft-float divisions); the
/// exact test is per pixel. Its slack: two pixels, and the f32 rounding of
/// the pixel's coordinate `a + px d` and of the bounds themselves, each a
/// few units of 2^-24 of the magnitudes involved (1e-6 is eight of them).
fn row_span(u: Axis, v: Axis, tile: Rect) -> (u32, u32) {
    let (mut lo, mut hi) = (tile.x as f32, (tile.x + tile.w) as f32);
    let far = hi;
    for (a, d, (s0, s1)) in [u, v] {
        let ad = libm::fabsf(d);
        if !(ad >= 1e-2) {
            // Nearly constant along the row: the row is out when its whole
            // range `a ± far |d|` (and the rounding) misses the interval;
            // NaN bounds nothing.
            let reach = far * ad + (libm::fabsf(a) + libm::fabsf(s0) + libm::fabsf(s1)) * 1e-6;
            if a + reach < s0 || a - reach > s1 {
                return (tile.x, tile.x);
            }
            continue;
        }
        let (t0, t1) = ((s0 - a) / d, (s1 - a) / d);
        let (t0, t1) = if t0 < t1 { (t0, t1) } else { (t1, t0) };
        let size = libm::fabsf(s0) + libm::fabsf(s1);
        let slack = 2.0 + (libm::fabsf(a) + size + far * ad) * 1e-6 / ad;
        lo = lo.max(libm::floorf(t0 - slack));
        hi = hi.min(libm::ceilf(t1 + slack) + 1.0);
    }
    if !(hi > lo) {
        return (tile.x, tile.x);
    }
    (lo as u32, hi as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pixel the exact test accepts lies in the row's span, whatever
    /// the magnitudes (up to the largest sheet) and directions.
    #[test]
    fn row_spans_hold_every_pixel_inside() {
        let mut bits = crate::testing::xorshift(0x9E37_79B9);
        let mut next = move || bits.next().unwrap_or(0) as f32 / u32::MAX as f32;
        for case in 0..20_000 {
            let scale = [1.0f32, 64.0, 4096.0, (1 << 20) as f32][case % 4];
            let side = (next() * scale).max(1.0);
            let tile = Rect::new((next() * 300.0) as u32, 0, 1 + (next() * 400.0) as u32, 1);
            let mut axis = || {
                let d = (next() - 0.5) * [0.05f32, 1.0, 8.0][case % 3];
                // Half the cases put the sheet's edge on a pixel of the row,
                // where rounding decides.
                let a = if case % 2 == 0 {
                    (next() - 0.5) * 3.0 * scale
                } else {
                    -libm::floorf(tile.x as f32 + next() * tile.w as f32) * d
                };
                (a, d)
            };
            let ((au, ux), (av, vx)) = (axis(), axis());
            // The whole sheet, or a part of it (a region).
            let (s0, s1) = if case % 5 < 2 {
                (0.0, side)
            } else {
                let a = libm::floorf(next() * side);
                (a, a + libm::floorf(next() * (side - a)))
            };
            let (x0, x1) = row_span((au, ux, (s0, s1)), (av, vx, (s0, s1)), tile);
            for px in tile.x..tile.x + tile.w {
                let (u, v) = (au + px as f32 * ux, av + px as f32 * vx);
                if u >= s0 && u <= s1 && v >= s0 && v <= s1 {
                    assert!(
                        x0 <= px && px < x1,
                        "case {case}: {px} outside [{x0}, {x1})"
                    );
                }
            }
        }
    }
}
