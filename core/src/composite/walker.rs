//! The warp: every pixel of a tile whose ray meets a plane's sheet, with
//! its bilinear footprint there (the pixel walker of the high-resolution
//! methods).

use crate::num::{bilerp, Num};
use crate::plan::{Region, Tile};
use crate::reconstruct::spans::Spans;

use super::columns::Cols;
use super::finished::Finished;

/// One pixel's bilinear footprint on the sheet: the lower corner, the
/// upper corner (clamped to the sheet) and the weights.
pub(crate) struct Bilinear<N> {
    pub lo: (i32, i32),
    pub hi: (i32, i32),
    pub fx: N,
    pub fy: N,
    /// The sheet coordinates themselves.
    pub uv: (f32, f32),
    /// The point: its pixel, or its intermediate sample.
    pub pt: (i32, i32),
}

impl<N: Num> Bilinear<N> {
    /// The footprint at sheet point `(u, v)` (in `[0, last]`) whose cell
    /// `lo`–`hi` the walker found.
    #[inline(always)]
    fn new((u, v): (f32, f32), [i, j, i1, j1]: [i32; 4], pt: (i32, i32)) -> Self {
        Bilinear {
            lo: (i, j),
            hi: (i1, j1),
            // `u - floor(u)` of a point inside the sheet: exact, in [0, 1).
            fx: N::from_unit(u - i as f32),
            fy: N::from_unit(v - j as f32),
            uv: (u, v),
            pt,
        }
    }

    /// The four samples' offsets (in samples) in a row-major `region`.
    #[inline(always)]
    pub fn idx(&self, r: &Region) -> [usize; 4] {
        let w = r.width();
        let at = |m: i32, n: i32| (m as i64 - r.m0) as usize + (n as i64 - r.n0) as usize * w;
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

/// Where a plane's walk goes: a rectangle of integer points (the tile's
/// pixels, or its intermediate samples when warping once), their
/// accumulators row-major, and the affine map of point `(x, y)` to the
/// sheet coordinate `base + x dx + y dy` at the plane.
#[derive(Clone, Copy)]
struct Grid {
    x0: i32,
    y0: i32,
    w: u32,
    h: u32,
    /// `(base, dx, dy)` for the sheet's columns and rows.
    u: (f32, f32, f32),
    v: (f32, f32, f32),
}

impl Grid {
    // One copy for every walk (each is inlined into its pixel stage).
    #[inline(never)]
    fn new(t: &Tile, z: f64) -> Grid {
        let plan = t.plan;
        let [wu, wv] = plan.warp;
        if !plan.once() {
            return Grid {
                x0: t.rect.x as i32,
                y0: t.rect.y as i32,
                w: t.rect.w,
                h: t.rect.h,
                u: ((wu.base + z * wu.dz) as f32, wu.dx as f32, wu.dy as f32),
                v: ((wv.base + z * wv.dz) as f32, wv.dx as f32, wv.dy as f32),
            };
        }
        // Intermediate sample (a, b) is the ray through sheet coordinate
        // (a, b) at plane position 0: at plane z it meets the sheet at
        // (a, b) + z dz — a translation. (`Plan::intermediate` keeps the
        // rectangle within ±2^30: i32.)
        let r = t.inter;
        Grid {
            x0: r.m0 as i32,
            y0: r.n0 as i32,
            w: r.width() as u32,
            h: r.height() as u32,
            u: ((z * wu.dz) as f32, 1.0, 0.0),
            v: ((z * wv.dz) as f32, 0.0, 1.0),
        }
    }
}

/// Which points of a plane's rows may show: those whose cell lies in the
/// plane's spans — and, for pre-integrated segments, those whose cell lay
/// in the spans of the plane before (its segment leaves what showed).
#[derive(Clone, Copy, Default)]
pub(crate) struct Cut<'s> {
    pub spans: Option<&'s Spans<'s>>,
    /// The spans of the plane before (`None`: it took none, and rows are
    /// not cut) and how its walk saw the points.
    pub before: Option<(Option<&'s Spans<'s>>, &'s Prev)>,
}

/// Calls `body(accumulator, footprint, corners)` for every point of the
/// tile — its pixels, or its intermediate samples when the frame warps
/// once — whose ray meets the sheet at plane `z`, is not terminated, whose
/// footprint lies in `region` (and in what the `cut` keeps of its row),
/// and for which `corners` answers what it read at the cell `(i, j)–(i1,
/// j1)` given the point's accumulators (`None` skips the point: it cannot
/// show).
#[inline(always)]
pub(crate) fn walk<N: Num, C>(
    t: &mut Tile,
    z: f64,
    (region, cut): (Region, Cut),
    (accum, stride, done): (&mut [N], usize, &mut [u64]),
    corners: impl Fn([i32; 4], &[N]) -> Option<C>,
    mut body: impl FnMut(&mut [N], &Bilinear<N>, C, &mut u32),
) {
    if stride == 0 {
        return; // no accumulators: nothing to composite into
    }
    let g = Grid::new(t, z);
    // The points found finished at earlier planes (with early termination;
    // none on bare metal). Its own question, before `early` below: filtered
    // by that `early`, the walk compiled to 1-2 % more instructions (lateral
    // and grey matter, two frames: 101.9 and 205.5 M against 100.9 and
    // 201.7 M — the visit's registers).
    let mut done = Finished::new(done, (g.w, g.h)).filter(|_| t.plan.early::<N>(&mut 0).is_some());
    let plan = t.plan;
    let early = plan.early::<N>(&mut t.sat);
    let (sat, total) = (&mut t.sat, &mut t.stats.pixel_visits);
    // Counted in a register, added once per plane.
    let mut visits = 0u32;
    let ((ub, ux, uy), (vb, vx, vy)) = (g.u, g.v);
    let Bounds {
        u: (u_lo, u_hi),
        v: (v_lo, v_hi),
        last: (last_m, last_n),
    } = Bounds::new(plan, region);
    let t_index = plan.transmittance_slot();
    // Finished points outside the tile's live rectangle are not looked at
    // (a core without `skip-empty` keeps no rectangle: every row and column).
    let skip = cfg!(feature = "skip-empty");
    let live = t.live;
    let cols = [Cols::new(ux, (g.x0, g.w)), Cols::new(vx, (g.x0, g.w))];
    let rows = if skip {
        live.r0..live.r1.min(g.h)
    } else {
        0..g.h
    };
    let at = |(a, d): (f32, f32), col: u32| a + g.x0.wrapping_add(col as i32) as f32 * d;
    // The cell lines of `s` the live points of the row starting at `(u, v)`
    // cross (a point's coordinates are monotonic along the row, in f32 too).
    let crossed = |s: &Spans, (u, v): (f32, f32)| {
        let line = if s.along == 0 { (v, vx) } else { (u, ux) };
        let (p, q) = (at(line, live.c0), at(line, live.c1 - 1));
        s.lines(p.min(q), p.max(q))
    };
    let start = |row: u32| {
        let py = g.y0.wrapping_add(row as i32);
        (ub + py as f32 * uy, vb + py as f32 * vy)
    };
    // Only the rows that cross a line with a span (now or at the plane
    // before) can hold a point: an interval, as the lines a row crosses
    // move monotonically with it.
    let rows = match (cut.spans, cut.before) {
        (Some(s), None) if skip && live.c1 > live.c0 => s.crossing(rows, |r| crossed(s, start(r))),
        (Some(s), Some((Some(b), prev))) if skip && live.c1 > live.c0 && b.along == s.along => {
            let now = s.crossing(rows.clone(), |r| crossed(s, start(r)));
            let before = b.crossing(rows, |r| crossed(b, prev.row(g.y0.wrapping_add(r as i32))));
            match (now.is_empty(), before.is_empty()) {
                (_, true) => now,
                (true, false) => before,
                (false, false) => now.start.min(before.start)..now.end.max(before.end),
            }
        }
        _ => rows,
    };
    for row in rows {
        let py = g.y0.wrapping_add(row as i32);
        let (au, av) = start(row);
        // The spans of the cell lines the row's live points cross bound the
        // other coordinate: `floor(x) >= first` is `x >= first`,
        // `floor(x) <= last` is `x < last + 1`, as in `fold`.
        let (ru, rv) = match cut.spans {
            Some(s) if skip && live.c1 > live.c0 => {
                // The hull of the spans of the lines the live points cross.
                let hull = |s: &Spans, uv: (f32, f32)| s.hull(crossed(s, uv));
                let (first, last) = hull(s, (au, av));
                let (mut lo, mut hi) = if first > last {
                    (f32::INFINITY, f32::NEG_INFINITY)
                } else {
                    (first as f32, last as f32 + 1.0)
                };
                match cut.before {
                    None => {}
                    Some((Some(b), prev)) if b.along == s.along => {
                        let (pu, pv) = prev.row(py);
                        let (f, l) = hull(b, (pu, pv));
                        if f <= l {
                            // Every point has moved by the rows' move since
                            // (within a cell, with the rounding).
                            let d = if s.along == 0 { au - pu } else { av - pv };
                            lo = lo.min(f as f32 + d - 1.0);
                            hi = hi.max(l as f32 + d + 2.0);
                        }
                    }
                    Some(_) => (lo, hi) = (f32::NEG_INFINITY, f32::INFINITY),
                }
                if !(lo < hi) {
                    continue;
                }
                let cut = |(a, b): (f32, f32)| (a.max(lo), b.min(hi.next_down()));
                if s.along == 0 {
                    (cut((u_lo, u_hi)), (v_lo, v_hi))
                } else {
                    ((u_lo, u_hi), cut((v_lo, v_hi)))
                }
            }
            _ => ((u_lo, u_hi), (v_lo, v_hi)),
        };
        // The row's columns that may pass the interval test below.
        let (c0, c1) = Cols::row(&cols, (au, ru), (av, rv));
        let (c0, c1) = if skip {
            (c0.max(live.c0), c1.min(live.c1))
        } else {
            (c0, c1)
        };
        // The row's accumulators from column c0 (a short buffer ends the
        // row early: its points have nowhere to go).
        let first = (row as usize * g.w as usize + c0 as usize) * stride;
        let points = accum.get_mut(first..).unwrap_or_default();
        let mut accs = points.chunks_exact_mut(stride);
        // A point that has finished: a load and a comparison.
        let finished = |acc: &[N]| early.is_some_and(|e| acc.get(t_index).is_some_and(|&t| t < e));
        let last = (last_m, last_n);
        // (Each loop spells a visit out: one closure shared by both cost
        // 2.5 % of the grey-matter frame's instructions and 4.3 % of the
        // ripples', 269.1 → 275.7 M and 101.3 → 105.7 M.)
        if cfg!(target_os = "none") {
            // Point by point: no vector unit, and flash is the budget.
            for (col, acc) in (c0..c1).zip(accs) {
                let px = g.x0.wrapping_add(col as i32);
                if finished(acc) {
                    continue;
                }
                let (u, v) = (au + px as f32 * ux, av + px as f32 * vx);
                // Inside the sheet, the clip and what the plane reads.
                if !(u >= ru.0 && u <= ru.1 && v >= rv.0 && v <= rv.1) {
                    continue;
                }
                let cell = cell((u as i32, v as i32), last);
                debug_assert!(region.contains_cell(cell.map(i64::from)));
                visits = visits.wrapping_add(1);
                let Some(c) = corners(cell, acc) else {
                    continue;
                };
                body(acc, &Bilinear::new((u, v), cell, (px, py)), c, sat);
            }
            continue;
        }
        // Eight points at a time: their coordinates, bounds tests and
        // cells in vector registers (MNI grey matter, two threads, 1.07x
        // faster; the lateral view 1.07x, though it computes them for its
        // finished points too), then each point that passed.
        for start in (c0..c1).step_by(LANES) {
            let n = LANES.min((c1 - start) as usize);
            if done.as_ref().is_some_and(|d| d.all(row, start, n)) {
                // Eight finished points (the opaque middle of a head in a
                // tile that goes on): one test, not eight.
                accs.nth(n - 1);
                continue;
            }
            let px0 = g.x0.wrapping_add(start as i32);
            let l = Lanes::new(px0, [(au, ux, ru), (av, vx, rv)]);
            for k in 0..n {
                let Some(acc) = accs.next() else {
                    break;
                };
                if !l.inside[k] {
                    continue;
                }
                if finished(acc) {
                    if let Some(d) = &mut done {
                        d.set(row, start + k as u32);
                    }
                    continue;
                }
                let cell = cell((l.i[k], l.j[k]), last);
                debug_assert!(region.contains_cell(cell.map(i64::from)));
                visits = visits.wrapping_add(1);
                let Some(c) = corners(cell, acc) else {
                    continue;
                };
                let (uv, px) = ((l.u[k], l.v[k]), px0.wrapping_add(k as i32));
                body(acc, &Bilinear::new(uv, cell, (px, py)), c, sat);
            }
        }
    }
    *total += visits as u64;
}

/// What a plane's walk accepts: the sheet coordinates of the points whose
/// cell lies in the sheet, the clip and the region (one interval per axis),
/// and the sheet's last sample on each axis.
#[derive(Clone, Copy)]
struct Bounds {
    u: (f32, f32),
    v: (f32, f32),
    last: (i32, i32),
}

impl Bounds {
    fn new(plan: &crate::plan::Plan, region: Region) -> Bounds {
        let (sw, sh) = ((plan.sheet[0] - 1) as f32, (plan.sheet[1] - 1) as f32);
        // The points whose sheet coordinates lie in the sheet — and in the
        // clip: `u < hi` is `u <= hi.next_down()`, so the per-point test
        // stays four comparisons.
        let mut inside = [(0.0f32, sw), (0.0, sh)];
        if let Some((s, lo, hi)) = plan.sheet_clip() {
            let (a, b) = inside[s];
            inside[s] = (a.max(lo), b.min(hi.next_down()));
        }
        // Cells in 32 bits (one register each on 32-bit cores): pixel cells
        // lie in [0, 2^20], so clamping the bounds to i32 keeps every answer.
        let narrow = |v: i64| v.clamp(i32::MIN as i64, i32::MAX as i64) as i32;
        let last = (
            narrow(plan.sheet[0] as i64 - 1),
            narrow(plan.sheet[1] as i64 - 1),
        );
        Bounds {
            u: fold(inside[0], (narrow(region.m0), narrow(region.m1)), last.0),
            v: fold(inside[1], (narrow(region.n0), narrow(region.n1)), last.1),
            last,
        }
    }
}

/// A plane a tile's points have passed, as its walk over `region` saw
/// them: for a point later walks find, the footprint it had there — what
/// a pre-integrated segment reads its front density from when that walk
/// passed over the point (skipping what could not show there).
#[derive(Clone, Copy)]
pub(crate) struct Prev {
    g: Grid,
    b: Bounds,
}

impl Prev {
    pub fn new(t: &Tile, z: f64, region: Region) -> Prev {
        Prev {
            g: Grid::new(t, z),
            b: Bounds::new(t.plan, region),
        }
    }

    /// Where the tile's row of points at `py` starts at the plane (the
    /// sheet coordinates before the points' own terms, as [`walk`] has them).
    #[inline(always)]
    pub fn row(&self, py: i32) -> (f32, f32) {
        let ((ub, _, uy), (vb, _, vy)) = (self.g.u, self.g.v);
        (ub + py as f32 * uy, vb + py as f32 * vy)
    }

    /// Point `pt`'s footprint at the plane, computed as [`walk`] computes
    /// it (the same operations in the same order: the same bits), when the
    /// walk over the whole region accepted it.
    #[inline(always)]
    pub fn footprint<N: Num>(&self, (px, py): (i32, i32)) -> Option<Bilinear<N>> {
        let (ux, vx) = (self.g.u.1, self.g.v.1);
        let (au, av) = self.row(py);
        let (u, v) = (au + px as f32 * ux, av + px as f32 * vx);
        let (ru, rv) = (self.b.u, self.b.v);
        if !(u >= ru.0 && u <= ru.1 && v >= rv.0 && v <= rv.1) {
            return None;
        }
        Some(Bilinear::new(
            (u, v),
            cell((u as i32, v as i32), self.b.last),
            (px, py),
        ))
    }
}

/// Points a row's walk takes at once ([`Lanes`]).
const LANES: usize = 8;

/// Eight consecutive points of a row: their sheet coordinates, whether
/// they pass the interval tests, and the lower corners of their cells —
/// each computed as [`walk`] computes one point's (the same bits), in a
/// form the compiler puts in vector registers.
struct Lanes {
    u: [f32; LANES],
    v: [f32; LANES],
    i: [i32; LANES],
    j: [i32; LANES],
    inside: [bool; LANES],
}

impl Lanes {
    /// Points `px0 ..` of the row whose coordinates start at `au` and `av`
    /// and step by `ux` and `vx`, tested against `ru` and `rv`.
    #[inline(always)]
    fn new(px0: i32, [(au, ux, ru), (av, vx, rv)]: [(f32, f32, (f32, f32)); 2]) -> Lanes {
        let mut l = Lanes {
            u: [0.0; LANES],
            v: [0.0; LANES],
            i: [0; LANES],
            j: [0; LANES],
            inside: [false; LANES],
        };
        for k in 0..LANES {
            let px = px0.wrapping_add(k as i32) as f32;
            let (u, v) = (au + px * ux, av + px * vx);
            (l.u[k], l.v[k]) = (u, v);
            l.inside[k] = u >= ru.0 && u <= ru.1 && v >= rv.0 && v <= rv.1;
            (l.i[k], l.j[k]) = (floor(u), floor(v));
        }
        l
    }
}

/// `floor(x)` of an `x` in `[0, 2^22]` (anything for other `x`, without
/// panicking) in float and integer operations that vectorise — where a
/// saturating conversion does not (x86-64 before AVX-512): `x + 2^23`
/// rounds to the integer nearest `x` (ties to even, as 2^23 is), which its
/// low bits then hold; one less where that lies above `x`.
#[inline(always)]
fn floor(x: f32) -> i32 {
    const MAGIC: f32 = 8_388_608.0;
    let t = x + MAGIC;
    let nearest = (t.to_bits() as i32).wrapping_sub(MAGIC.to_bits() as i32);
    nearest.wrapping_sub(i32::from(t - MAGIC > x))
}

/// The cell `[i, j, i1, j1]` whose lower corner is `(i, j)`, the floors of
/// a sheet point in `[0, last]`: the upper corner clamped to the sheet's
/// last sample. (Of a point in `[0, 2^20]`, `u as i32` is the floor, and
/// unlike f32 -> i64 a single instruction on 32-bit cores.)
#[inline(always)]
fn cell((i, j): (i32, i32), (last_m, last_n): (i32, i32)) -> [i32; 4] {
    // The same corners two ways (a point's `i` is at most `last`): a step
    // of one below the last sample, a comparison and no branch (x86-64:
    // 2 % of the grey-matter frame's instructions); on bare metal the
    // clamp, whose code is 144 bytes smaller (flash is its budget).
    let (i1, j1) = if cfg!(target_os = "none") {
        ((i + 1).min(last_m), (j + 1).min(last_n))
    } else {
        (i + i32::from(i < last_m), j + i32::from(j < last_n))
    };
    [i, j, i1, j1]
}

/// The sheet axis whose lines a plane's rows of points follow most
/// closely (0: its rows, 1: its columns): [`Spans`] along it are crossed
/// fewest times.
pub(crate) fn span_axis(t: &Tile) -> usize {
    let plan = t.plan;
    let [wu, wv] = plan.warp;
    // Rows of intermediate samples are sheet rows.
    usize::from(!plan.once() && libm::fabs(wv.dx) > libm::fabs(wu.dx))
}

/// The interval `[lo, hi]` (within `[0, last]`) narrowed to the points
/// whose cell `floor(u) ..= min(floor(u) + 1, last)` lies in `first ..=
/// end`: for `u >= 0`, `floor(u) >= first` is `u >= first`, and the upper
/// corner is at most `end` for every `u <= last` when `end >= last`,
/// otherwise when `u < end`. One interval test then does both (bounds
/// below 2^24 are exact in f32; a region starting below zero bounds
/// nothing there). Out of line: twice a plane, and one copy in flash.
#[inline(never)]
fn fold((lo, hi): (f32, f32), (first, end): (i32, i32), last: i32) -> (f32, f32) {
    let hi = if end >= last {
        hi
    } else {
        hi.min((end as f32).next_down())
    };
    (lo.max(first as f32), hi)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The folded interval accepts exactly the points inside whose cell
    /// lies in the region, at and around every integer.
    #[test]
    fn folded_bounds_are_the_cell_test() {
        let mut next = crate::testing::below(0x5EED_0001);
        for case in 0..4000 {
            let last = next(70) as i32;
            let (lo, hi) = (next(3) as f32 * 0.5, last as f32 - next(3) as f32 * 0.25);
            let first = next(last as u32 + 4) as i32 - 2;
            let end = first + next(last as u32 + 4) as i32 - 1;
            let (a, b) = fold((lo, hi), (first, end), last);
            for k in 0..=4 * last + 4 {
                let base = k as f32 * 0.25;
                for u in [base.next_down(), base, base.next_up()] {
                    if !(0.0..=last as f32).contains(&u) {
                        continue;
                    }
                    let (i, i1) = (u as i32, (u as i32 + 1).min(last));
                    let cell = u >= lo && u <= hi && i >= first && i1 <= end;
                    assert_eq!(
                        u >= a && u <= b,
                        cell,
                        "case {case}: u {u} in {first}..={end}"
                    );
                }
            }
        }
    }

    /// A cell's upper corners are its lower ones' neighbours clamped to the
    /// sheet's last sample, at and around every integer of the sheet.
    #[test]
    fn cells_clamp_to_the_last_sample() {
        for last in 0..70i32 {
            for k in 0..=last {
                for x in [(k as f32).next_down(), k as f32, (k as f32).next_up()] {
                    if !(0.0..=last as f32).contains(&x) {
                        continue;
                    }
                    let f = libm::floorf(x) as i32;
                    let want = [f, f, (f + 1).min(last), (f + 1).min(last)];
                    assert_eq!(cell((f, f), (last, last)), want, "{x} in 0..={last}");
                    assert_eq!((floor(x), x as i32), (f, f), "{x}");
                }
            }
        }
    }

    /// The vectorising floor is the floor on `[0, 2^22]`: at, below and
    /// above every integer and half of small values, at the ends, and at
    /// random values of every magnitude.
    #[test]
    fn floor_is_the_floor() {
        let check = |x: f32| {
            if (0.0..=4_194_304.0).contains(&x) {
                assert_eq!(floor(x), libm::floorf(x) as i32, "{x}");
            }
        };
        for k in 0..=4096 {
            let base = k as f32 * 0.5;
            for x in [base.next_down(), base, base.next_up()] {
                check(x);
            }
        }
        for x in [0.0, f32::MIN_POSITIVE, 4_194_303.5, 4_194_304.0] {
            check(x);
        }
        let mut bits = crate::testing::xorshift(0xF100_4F00);
        for _ in 0..200_000 {
            let b = bits.next().unwrap_or(0);
            check(f32::from_bits(b % 0x4A80_0001));
        }
    }
}
