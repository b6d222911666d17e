//! Wavelet splatting, the separable path: for one plane,
//!
//! 1. combine each level's coefficients along the slicing axis with their
//!    slab weights into four 2D planes (scaling or wavelet along each sheet
//!    axis), reading only the rows of the compressed volume in reach;
//! 2. synthesise the levels in the sheet's plane, coarse to fine — the 2D
//!    inverse transform, over just the positions the region needs;
//! 3. splat the result once, with the scaling-function table of the final
//!    grid (the voxel grid, or a coarser one at a reduced level of detail).
//!
//! Each step is linear, so this equals the direct splat of every
//! coefficient (`reconstruct::octree`) up to rounding, with far fewer
//! operations: the coarse levels' wide footprints are never splatted.
//! Every value sums its contributions in an order fixed by position, never
//! by the region, so tiles assemble into exactly the full frame.

use crate::num::Num;
use crate::plan::{Region, Tile};
use crate::reconstruct::footprint::Taps;
use crate::reconstruct::pyramid::{Coded, Tables, Weights, Window};
use crate::reconstruct::sheet::{splat_row, SheetMut};
use crate::wavelet::coarse::Coarse;
use crate::wavelet::compress::MAX_LEVELS;
use crate::wavelet::sparse::{Spans, Sparse};
use crate::wavelet::{Shape, MAX_FILTER, PHI, PSI};

/// Inclusive unwrapped position range.
type Range = (i64, i64);

fn len(r: Range) -> usize {
    (r.1 - r.0 + 1).max(0) as usize
}

/// Grid-`fin` positions whose splat reaches sheet samples `lo..=hi`.
fn final_range(sh: &Shape, table_len: usize, lo: i64, hi: i64) -> Range {
    let step = sh.k * sh.scale(sh.fin);
    let t0 = sh.table_lo(sh.fin, PHI);
    let t1 = t0 + table_len as i64 - 1;
    (
        (lo - t1 + step - 1).div_euclid(step),
        (hi - t0).div_euclid(step),
    )
}

/// Per grid `first..=fin`, the position ranges along the sheet axes.
fn ranges(sh: &Shape, table_len: usize, region: Region) -> [[Range; 2]; MAX_LEVELS + 1] {
    let mut r = [[(0, -1); 2]; MAX_LEVELS + 1];
    r[sh.fin] = [
        final_range(sh, table_len, region.m0, region.m1),
        final_range(sh, table_len, region.n0, region.n1),
    ];
    for g in (sh.first..sh.fin).rev() {
        r[g] = r[g + 1].map(|x| sh.coarser(x));
    }
    r
}

/// Scratch split: the approximation plane, three detail planes and the
/// two half-synthesised planes, each sized for the largest grid that uses
/// it (coarse grids can be wider than fine ones: filters add margins).
struct Split {
    approx: usize,
    details: usize,
    tmp: usize,
}

impl Split {
    /// From the (width, height) per grid `first..=fin` and the region's rows.
    /// Saturating: a size beyond `usize` (a 32-bit target's, say) becomes
    /// `usize::MAX`, which the plan's total then refuses as too large.
    fn new(sh: &Shape, sizes: &[(usize, usize); MAX_LEVELS + 1], rows: usize) -> Split {
        let area = |w: usize, h: usize| w.saturating_mul(h);
        let (mut approx, mut details, mut tmp) = (0usize, 0usize, area(sizes[sh.fin].0, rows));
        for g in sh.first..=sh.fin {
            let (w, h) = sizes[g];
            approx = approx.max(area(w, h));
            if g < sh.fin {
                details = details.max(area(w, h).saturating_mul(3));
                tmp = tmp.max(area(sizes[g + 1].0, h).saturating_mul(2));
            }
        }
        Split {
            approx,
            details,
            tmp,
        }
    }
    fn total(&self) -> usize {
        self.approx
            .saturating_add(self.details)
            .saturating_add(self.tmp)
    }
}

/// Scratch elements for density regions of at most `dens` samples (see
/// [`reconstruct`]).
pub(crate) fn scratch_len(sh: &Shape, table_len: usize, dens: [usize; 2]) -> usize {
    let step = (sh.k * sh.scale(sh.fin)) as usize;
    let mut sizes = [(0, 0); MAX_LEVELS + 1];
    let [wf, hf] = dens.map(|d| (d + table_len) / step + 2);
    sizes[sh.fin] = (wf, hf);
    for g in (sh.first..sh.fin).rev() {
        let (w, h) = sizes[g + 1];
        sizes[g] = (sh.coarser_bound(w), sh.coarser_bound(h));
    }
    Split::new(sh, &sizes, dens[1]).total()
}

/// Adds plane `taps` of the wavelet volume over the non-empty `region`
/// into the cleared `out` (row-major, `region.width()` a row). Out of
/// line: its per-level weights are kilobytes of stack, which a render of
/// samples would otherwise reserve in every plane's reconstruction.
#[inline(never)]
pub(crate) fn reconstruct<N: Num>(
    t: &mut Tile,
    coded: &Coded<N>,
    taps: &Taps<N>,
    sheet: SheetMut<N>,
    scratch: &mut [N],
) {
    let (sh, tabs, coeffs) = (coded.shape, coded.tables, coded.coeffs);
    let h = sheet.region.height();
    let region = sheet.region;
    let table = tabs.table(sh, sh.fin, PHI);
    let r = ranges(sh, table.len(), region);
    let sizes = r.map(|[x, y]| (len(x), len(y)));
    let split = Split::new(sh, &sizes, h);
    if scratch.len() < split.total() {
        return; // the plan sizes scratch for every region: unreachable
    }
    let (approx, rest) = scratch.split_at_mut(split.approx);
    let (details, tmp) = rest.split_at_mut(split.details);
    let tmp = &mut tmp[..split.tmp];
    let weights = Weights::new(sh, &tabs.filters, taps, &mut t.sat);
    let lv = Level {
        sh,
        coeffs,
        weights: &weights,
    };

    // A coarse grid synthesised once stands for the approximation and the
    // bands below it (when the render keeps them all).
    // (A core built without `wavelet-cache` leaves this code out.)
    let coarse = if cfg!(feature = "wavelet-cache") && sh.approx && sh.first == 0 {
        coeffs
            .coarse(t.plan.axes.a)
            .filter(|c| c.grid() as usize <= sh.fin)
    } else {
        None
    };
    let g0 = coarse.map_or(sh.first, |c| c.grid() as usize);
    approx[..len(r[g0][0]) * len(r[g0][1])].fill(N::ZERO);
    match coarse {
        Some(c) => combine_coarse(&c, &weights.w[g0][PHI], r[g0], approx, t),
        None if sh.approx => lv.combine(0, 0, r[0], approx, &mut [], t),
        None => {}
    }
    for g in g0..sh.fin {
        let area = len(r[g][0]) * len(r[g][1]);
        let d = &mut details[..3 * area];
        d.fill(N::ZERO);
        lv.combine(1 + g, g, r[g], approx, d, t);
        synthesize(sh, tabs, r[g], r[g + 1], approx, d, tmp, &mut t.sat);
    }
    splat(sh, table, r[sh.fin], approx, tmp, sheet, t);
}

/// What combining a level along the slicing axis reads.
struct Level<'a, N> {
    sh: &'a Shape,
    coeffs: &'a Sparse<'a>,
    weights: &'a Weights<N>,
}

impl<N: Num> Level<'_, N> {
    /// Adds the coefficients of `band` (grid `g`) times their slab weights
    /// into the four planes over ranges `r`: scaling along both sheet axes
    /// into `approx`, the other three into `details`.
    #[allow(clippy::too_many_arguments)]
    fn combine(
        &self,
        band: usize,
        g: usize,
        r: [Range; 2],
        approx: &mut [N],
        details: &mut [N],
        t: &mut Tile,
    ) {
        let (sh, ax) = (self.sh, t.plan.axes);
        let side: [usize; 3] = core::array::from_fn(|a| sh.side(g, a));
        let win = &self.weights.w[g];
        let kinds: &[usize] = if band == 0 { &[PHI] } else { &[PHI, PSI] };
        let mut spans = [Spans::default(); 3];
        for &kind in kinds {
            let base = kind * side[ax.a];
            let (z0, z1) = win[kind].range();
            spans[ax.a].push_window(z0, z1, side[ax.a], base);
            for (i, axis) in [ax.b, ax.c].into_iter().enumerate() {
                spans[axis].push_window(r[i].0, r[i].1, side[axis], kind * side[axis]);
            }
        }
        let (wg, area) = (len(r[0]), len(r[0]) * len(r[1]));
        let sides = [side[ax.b], side[ax.c]];
        // Adds a coefficient at Mallat coordinates `(col, row)` along the
        // sheet axes, its value times its slab weight `wz`, into its plane.
        let mut add = |[col, row]: [usize; 2], value: f32, wz: N, t: &mut Tile| {
            let bit = |c: usize, s: usize| usize::from(band > 0 && c >= s);
            let (bb, bc) = (bit(col, sides[0]), bit(row, sides[1]));
            let v = N::from_f32(value, &mut t.sat).mul(wz, &mut t.sat);
            let dst = match bb + 2 * bc {
                0 => &mut approx[..area],
                plane => &mut details[(plane - 1) * area..][..area],
            };
            let local = [col - bb * sides[0], row - bc * sides[1]];
            deposit(dst, wg, r, local, sides, v, t);
        };
        let order = if cfg!(feature = "wavelet-cache") {
            self.coeffs.order(ax.a)
        } else {
            None
        };
        if let Some(order) = order {
            // Per slicing coordinate in reach, its run of entries, by row.
            for &(a0, a1) in spans[ax.a].ranges() {
                for ca in a0..=a1 {
                    let bucket = order.bucket(band, ca);
                    if bucket.is_empty() {
                        continue;
                    }
                    let bit = usize::from(band > 0 && ca >= side[ax.a]);
                    let wz = win[bit].images(ca - bit * side[ax.a], side[ax.a], &mut t.sat);
                    if wz == N::ZERO {
                        continue;
                    }
                    for &(r0, r1) in spans[ax.c].ranges() {
                        let from = bucket.partition_point(|e| (e.row as usize) < r0);
                        for e in &bucket[from..] {
                            let (col, row) = (e.col as usize, e.row as usize);
                            if row > r1 {
                                break;
                            }
                            if spans[ax.b].contains(col) {
                                add([col, row], e.value, wz, t);
                            }
                        }
                    }
                }
            }
            return;
        }
        self.coeffs.for_each_in(band, &spans, |c, value| {
            let bit = usize::from(band > 0 && c[ax.a] >= side[ax.a]);
            let wz = win[bit].images(c[ax.a] - bit * side[ax.a], side[ax.a], &mut t.sat);
            if wz != N::ZERO {
                add([c[ax.b], c[ax.c]], value, wz, t);
            }
        });
    }
}

/// Adds the coarse grid's slices, times their slab weights `win`, into the
/// approximation plane `approx` over ranges `r` (its periodic images).
/// Each value sums its slices in window order: the same in every tile.
fn combine_coarse<N: Num>(
    coarse: &Coarse,
    win: &Window<N>,
    r: [Range; 2],
    approx: &mut [N],
    t: &mut Tile,
) {
    let [sa, sb, sc] = coarse.sides().map(|s| s as i64);
    let wg = len(r[0]);
    for (i, &w) in win.w[..win.len].iter().enumerate() {
        if w == N::ZERO {
            continue;
        }
        let a = (win.lo + i as i64).rem_euclid(sa) as usize;
        for (y, dst) in (r[1].0..=r[1].1).zip(approx.chunks_exact_mut(wg)) {
            let row = coarse.row(a, y.rem_euclid(sc) as usize);
            // The row's periodic images, a contiguous stretch at a time.
            let mut x = r[0].0;
            let mut out = &mut dst[..];
            while x <= r[0].1 && !row.is_empty() {
                let from = x.rem_euclid(sb) as usize;
                let n = (row.len() - from).min((r[0].1 - x + 1) as usize);
                let (head, tail) = out.split_at_mut(n.min(out.len()));
                // Grid values are finite and within ±2^14 (`Coarse`): their
                // conversion never saturates, so it counts nothing (and,
                // free of the count, the loop vectorises).
                let mut never = 0;
                for (o, &v) in head.iter_mut().zip(&row[from..]) {
                    *o = o.mul_add(w, N::from_f32(v, &mut never), &mut t.sat);
                }
                t.stats.splats += head.len() as u64;
                out = tail;
                x += n as i64;
            }
        }
    }
}

/// Adds `v` into `dst` (`wg` a row, over ranges `r`) at every image of
/// the local position `l` modulo the block sides `s` within the ranges.
#[inline(always)]
fn deposit<N: Num>(
    dst: &mut [N],
    wg: usize,
    r: [Range; 2],
    l: [usize; 2],
    s: [usize; 2],
    v: N,
    t: &mut Tile,
) {
    // The first image at or after the range's start: mostly the position
    // itself (ranges start within one block), without a division.
    let first = |l: usize, s: usize, r: Range| {
        let d = l as i64 - r.0;
        r.0 + if (0..s as i64).contains(&d) {
            d
        } else {
            d.rem_euclid(s as i64)
        }
    };
    let x0 = first(l[0], s[0], r[0]);
    let mut y = first(l[1], s[1], r[1]);
    while y <= r[1].1 {
        let row = (y - r[1].0) as usize * wg;
        let mut x = x0;
        while x <= r[0].1 {
            let o = &mut dst[row + (x - r[0].0) as usize];
            *o = o.add(v, &mut t.sat);
            t.stats.splats += 1;
            x += s[0] as i64;
        }
        y += s[1] as i64;
    }
}

/// Adds the synthesis of one line pair into `out` (positions `o0..`):
/// coefficient `l` (from `l0`) of `lo` (scaling) and `hi` (wavelet) lands
/// at `2l + p0 + τ`. Every output sums its inputs in ascending `l`, so the
/// result at a position never depends on the ranges around it.
#[inline(always)]
fn synth_line<N: Num>(
    sh: &Shape,
    f: &[[N; MAX_FILTER]; 2],
    (lo, hi): (&[N], &[N]),
    l0: i64,
    out: &mut [N],
    o0: i64,
    sat: &mut u32,
) {
    let n = out.len() as i64;
    for (i, (&a, &d)) in lo.iter().zip(hi).enumerate() {
        let base = 2 * (l0 + i as i64) + sh.p0 - o0;
        // All of `a`'s taps, then `d`'s: every output still adds this
        // input's scaling term before its wavelet term, as it did tap by
        // tap (the same bytes), and a zero costs nothing.
        for (kind, v) in [(PHI, a), (PSI, d)] {
            let taps = sh.taps[kind].min(MAX_FILTER);
            if v == N::ZERO {
                continue;
            }
            // The taps that land inside `out`.
            let t0 = (-base).clamp(0, taps as i64);
            let t1 = (n - base).clamp(t0, taps as i64);
            let (t0, t1) = (t0 as usize, t1 as usize);
            let Some(dst) = out.get_mut((base + t0 as i64) as usize..) else {
                continue;
            };
            for (o, &c) in dst.iter_mut().zip(&f[kind][t0..t1]) {
                *o = o.mul_add(c, v, sat);
            }
        }
    }
}

/// One 2D synthesis level: `approx` and the three `details` planes over
/// ranges `r` into `approx` over ranges `next` — along the sheet columns
/// row by row into `tmp`, then along the rows as whole-row updates.
#[allow(clippy::too_many_arguments)]
fn synthesize<N: Num>(
    sh: &Shape,
    tabs: &Tables<N>,
    r: [Range; 2],
    next: [Range; 2],
    approx: &mut [N],
    details: &[N],
    tmp: &mut [N],
    sat: &mut u32,
) {
    let f = &tabs.filters.f;
    let (wg, hg) = (len(r[0]), len(r[1]));
    let (wn, hn) = (len(next[0]), len(next[1]));
    let area = wg * hg;
    let (lo_rows, hi_rows) = tmp[..2 * wn * hg].split_at_mut(wn * hg);
    lo_rows.fill(N::ZERO);
    hi_rows.fill(N::ZERO);
    let (d1, rest) = details.split_at(area);
    let (d2, d3) = rest.split_at(area);
    for y in 0..hg {
        let (lo, hi) = (&mut lo_rows[y * wn..][..wn], &mut hi_rows[y * wn..][..wn]);
        let at = y * wg..(y + 1) * wg;
        let (a, b) = (&approx[at.clone()], &d1[at.clone()]);
        synth_line(sh, f, (a, b), r[0].0, lo, next[0].0, sat);
        synth_line(
            sh,
            f,
            (&d2[at.clone()], &d3[at]),
            r[0].0,
            hi,
            next[0].0,
            sat,
        );
    }
    let out = &mut approx[..wn * hn];
    out.fill(N::ZERO);
    let [np, nq] = sh.taps;
    // Accumulators start at +0, so skipping zero terms changes no bit.
    let zero = |row: &[N]| row.iter().all(|v| *v == N::ZERO);
    for j in 0..hg {
        let (lo, hi) = (&lo_rows[j * wn..][..wn], &hi_rows[j * wn..][..wn]);
        let (skip_lo, skip_hi) = (zero(lo), zero(hi));
        let base = 2 * (r[1].0 + j as i64) + sh.p0 - next[1].0;
        for tau in 0..np.max(nq) {
            let Some(dst) = usize::try_from(base + tau as i64)
                .ok()
                .filter(|&m| m < hn)
                .map(|m| &mut out[m * wn..][..wn])
            else {
                continue;
            };
            if tau < np && !skip_lo {
                for (o, &a) in dst.iter_mut().zip(lo) {
                    *o = o.mul_add(f[PHI][tau], a, sat);
                }
            }
            if tau < nq && !skip_hi {
                for (o, &d) in dst.iter_mut().zip(hi) {
                    *o = o.mul_add(f[PSI][tau], d, sat);
                }
            }
        }
    }
}

/// Splats the final grid's values `a` (ranges `r`) with the scaling table
/// into the sheet region: along the rows into `tmp`, then the columns.
fn splat<N: Num>(
    sh: &Shape,
    table: &[N],
    r: [Range; 2],
    a: &[N],
    tmp: &mut [N],
    sheet: SheetMut<N>,
    t: &mut Tile,
) {
    let (region, out) = (sheet.region, sheet.data);
    if table.is_empty() {
        return; // not built: unreachable for a planned frame
    }
    let (wf, w) = (len(r[0]), region.width());
    let step = sh.k * sh.scale(sh.fin);
    // The table without its zero ends (the tent's at k = 1 are two of
    // three): accumulators start at +0, so skipped zeros change no bit.
    let first = table.iter().position(|v| *v != N::ZERO).unwrap_or(0);
    let last = table.iter().rposition(|v| *v != N::ZERO).unwrap_or(0);
    let table = &table[first..=last.max(first)];
    let t0 = sh.table_lo(sh.fin, PHI) + first as i64;
    let t1 = t0 + table.len() as i64 - 1;
    // The samples `lo..=hi` that position `l`'s table covers.
    let cover = |l: i64, lo: i64, hi: i64| ((step * l + t0).max(lo), (step * l + t1).min(hi));
    let tmp = &mut tmp[..wf * region.height()];
    tmp.fill(N::ZERO);
    for (jj, src) in a.chunks_exact(wf).take(len(r[1])).enumerate() {
        let l = r[1].0 + jj as i64;
        let (na, nb) = cover(l, region.n0, region.n1);
        for n in na..=nb {
            let u = table[(n - step * l - t0) as usize];
            let dst = &mut tmp[(n - region.n0) as usize * wf..][..wf];
            for (o, c) in dst.iter_mut().zip(src) {
                *o = o.mul_add(*c, u, &mut t.sat);
            }
        }
    }
    for (row, src) in out.chunks_exact_mut(w).zip(tmp.chunks_exact(wf)) {
        let along = (row, region.m0);
        t.stats.sheet_samples += splat_row(along, (src, r[0].0), (table, t0), step, &mut t.sat);
    }
}
