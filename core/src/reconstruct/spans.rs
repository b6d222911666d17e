//! Spans: per line of a plane's sheet region, the cells that may show —
//! what lets the pixel walker cut each row of pixels to them.

use core::ops::Range;

use crate::num::Num;
use crate::plan::Region;
use crate::reconstruct::sheet::Sheet;

/// The most lines (rows, and columns) of a region that takes spans: a
/// tile's plane region spans a few dozen at one sheet sample per pixel,
/// a whole frame's a few hundred; beyond this, none — rows are then not
/// cut to what may show. None without skipping.
pub const SPAN_LINES: usize = if cfg!(feature = "skip-empty") { 512 } else { 0 };
const LINES: usize = SPAN_LINES;

/// The `i32`s [`Sheet::spans`] needs for any region it takes (a tile keeps
/// them on its stack): first and last samples of each row and column.
pub(crate) const BUF_LEN: usize = 4 * LINES;

/// Per line of a region's cells — its rows (`along` 0) or its columns
/// (`along` 1) — the cells that may show above density `lo`: a cell whose
/// four corners all lie at or below `lo` cannot (its bilinear values lie
/// between its corners, and the corner test rejects it), and every cell
/// outside its line's span is one. Cell `(i, j)` has corners in columns
/// `i, i + 1` and rows `j, j + 1` (clamped to the sheet). Around a head
/// most cells the corner test rejects lie at the ends of lines (MNI,
/// lateral, `fast`: 406 k of 409 k), so the walker cuts each row of points
/// to the spans of the cell lines it crosses — lines along the sheet axis
/// its rows follow most closely, where it crosses fewest.
pub(crate) struct Spans<'b> {
    /// 0: spans of cell rows (bounding columns), 1: of cell columns.
    pub along: usize,
    /// The first cell line.
    pub first: i64,
    /// Per cell line from `first`, its first and last cell (`first >
    /// last`: none).
    pub firsts: &'b [i32],
    pub lasts: &'b [i32],
}

/// [`Spans`] kept in their buffer past the plane that made them, without
/// its borrow: [`Kept::view`] reads them back.
#[derive(Clone, Copy)]
pub(crate) struct Kept {
    along: usize,
    first: i64,
    lines: usize,
}

impl Kept {
    /// The spans, from the buffer they were made in (none from another).
    pub fn view(self, buf: &[i32]) -> Option<Spans<'_>> {
        // Where `Sheet::spans` leaves them: rows' spans first, columns'
        // after.
        let base = if self.along == 0 { 0 } else { 2 * LINES };
        Some(Spans {
            along: self.along,
            first: self.first,
            firsts: buf.get(base..base + self.lines)?,
            lasts: buf.get(base + LINES..base + LINES + self.lines)?,
        })
    }
}

impl Spans<'_> {
    /// What [`Kept::view`] needs to read these spans back.
    pub fn keep(&self) -> Kept {
        Kept {
            along: self.along,
            first: self.first,
            lines: self.firsts.len(),
        }
    }

    /// Cell lines `floor(a) ..= floor(b)`, clamped to the spans' lines,
    /// counted from the first.
    #[inline(always)]
    pub fn lines(&self, a: f32, b: f32) -> (usize, usize) {
        // Floors in integers (`v - first` in f32 may round up to an
        // integer); the bounds are exact in f32 (sheets are below 2^24).
        let (first, last) = (self.first, self.first + self.firsts.len() as i64 - 1);
        let line = |v: f32| (v.max(first as f32).min(last as f32) as i64 - first) as usize;
        (line(a), line(b))
    }

    /// The cells that may show in `lines` ([`Spans::lines`]): the hull of
    /// their spans.
    #[inline(always)]
    pub fn hull(&self, (a, b): (usize, usize)) -> (i32, i32) {
        let (Some(f), Some(l)) = (self.firsts.get(a..=b), self.lasts.get(a..=b)) else {
            return (i32::MAX, i32::MIN);
        };
        let f = f.iter().fold(i32::MAX, |m, &v| m.min(v));
        (f, l.iter().fold(i32::MIN, |m, &v| m.max(v)))
    }

    /// The rows of `rows` whose `lines` ([`Spans::lines`]) include one with
    /// a span — those whose hull is not empty, and more where lines
    /// without spans lie between lines with them. `lines` must move
    /// monotonically with the row (both ends in the same direction): each
    /// end's test then holds on a prefix or a suffix of the rows, and a
    /// few rows answer where.
    pub fn crossing(&self, rows: Range<u32>, lines: impl Fn(u32) -> (usize, usize)) -> Range<u32> {
        let some = |k: &usize| self.firsts[*k] <= self.lasts[*k];
        let (Some(k0), Some(k1)) = (
            (0..self.firsts.len()).find(some),
            (0..self.firsts.len()).rev().find(some),
        ) else {
            return rows.start..rows.start;
        };
        let reach = monotone(rows, |r| lines(r).1 >= k0);
        monotone(reach, |r| lines(r).0 <= k1)
    }
}

/// The rows of `rows` where `holds`, which holds on a prefix or a suffix
/// of them (or on all, or none).
fn monotone(rows: Range<u32>, holds: impl Fn(u32) -> bool) -> Range<u32> {
    let Range { start, end } = rows;
    if start >= end {
        return start..start;
    }
    match (holds(start), holds(end - 1)) {
        (true, true) => start..end,
        (false, false) => start..start,
        // Where it changes: `holds(lo) != holds(hi)`.
        (first, _) => {
            let (mut lo, mut hi) = (start, end - 1);
            while hi - lo > 1 {
                let mid = lo + (hi - lo) / 2;
                if holds(mid) == first {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            if first {
                start..hi
            } else {
                hi..end
            }
        }
    }
}

impl<N: Num> Sheet<'_, N> {
    /// The [`Spans`] of `region`'s cell lines `along` an axis above `lo`,
    /// in `buf` ([`BUF_LEN`] elements; none when `region` has more rows
    /// or columns than [`LINES`], or lies outside the computed region).
    /// NaN counts as above. Each row is searched from both ends, eight
    /// samples a step: the work is the air at the ends, not the row. A
    /// column's span is where the rows' spans so far (from the top, and
    /// from the bottom) first cover it — wider than its own where the rows
    /// are not convex, never narrower.
    pub fn spans<'b>(
        &self,
        lo: N,
        region: Region,
        along: usize,
        buf: &'b mut [i32],
    ) -> Option<Spans<'b>> {
        let cr = self.region;
        let inside = region.m0 >= cr.m0 && region.m1 <= cr.m1 && region.n0 >= cr.n0;
        if region.is_empty() || !inside || region.n1 > cr.n1 {
            return None;
        }
        let (w, h) = (region.width(), region.height());
        if w > LINES || h > LINES || buf.len() < BUF_LEN {
            return None;
        }
        let (rows, cols) = buf.split_at_mut(2 * LINES);
        let (row_a, row_b) = rows.split_at_mut(LINES);
        let (row_a, row_b) = (&mut row_a[..h], &mut row_b[..h]);
        // Positions relative to the region (below 2^24: i32).
        let above = |d: N| !(d <= lo);
        for ((n, a), b) in (region.n0..).zip(row_a.iter_mut()).zip(row_b.iter_mut()) {
            let row = self.row(n, region.m0, w);
            (*a, *b) = match first_where(row, above) {
                Some(f) => {
                    let l = w - 1 - first_where_rev(row, above).unwrap_or(0);
                    (f as i32, l as i32)
                }
                None => (i32::MAX, i32::MIN),
            };
        }
        let (firsts, lasts, first, origin) = if along == 0 {
            (row_a, row_b, region.n0, region.m0)
        } else {
            let (col_a, col_b) = cols.split_at_mut(LINES);
            let (col_a, col_b) = (&mut col_a[..w], &mut col_b[..w]);
            cover((row_a, row_b), (col_a, i32::MAX), (0..h).map(|k| k as i32));
            cover(
                (row_a, row_b),
                (col_b, i32::MIN),
                (0..h).rev().map(|k| k as i32),
            );
            (col_a, col_b, region.m0, region.n0)
        };
        // Cell line k: sample lines k and k + 1 (the region's last line
        // alone: it is the sheet's, or its cells lie outside the region),
        // from the sample before a line's first; in sheet coordinates.
        let lines = firsts.len();
        let origin = origin as i32;
        for k in 0..lines {
            let (f1, l1) = match (firsts.get(k + 1), lasts.get(k + 1)) {
                (Some(&f), Some(&l)) => (f, l),
                _ => (i32::MAX, i32::MIN),
            };
            let (f, l) = (firsts[k].min(f1), lasts[k].max(l1));
            if f <= l {
                (firsts[k], lasts[k]) = (origin + f - 1, origin + l);
            }
        }
        Some(Spans {
            along,
            first,
            firsts,
            lasts,
        })
    }
}

/// Sets each column of `out` to the first row, in `order`, by which the
/// rows' spans `(a[row], b[row])` so far cover it (`empty` if none does;
/// `a > b`: an empty span): every sample a row's span holds then lies
/// between its column's rows from the top and from the bottom.
fn cover(
    (a, b): (&[i32], &[i32]),
    (out, empty): (&mut [i32], i32),
    order: impl Iterator<Item = i32>,
) {
    out.fill(empty);
    let (mut lo, mut hi) = (i32::MAX, i32::MIN);
    let mut set = |from: i32, to: i32, row: i32| {
        for o in out.get_mut(from as usize..to as usize).unwrap_or(&mut []) {
            *o = row;
        }
    };
    for row in order {
        let (f, l) = (a[row as usize], b[row as usize]);
        if f > l {
            continue;
        }
        if lo > hi {
            set(f, l + 1, row);
        } else {
            set(f, lo, row);
            set(hi + 1, l + 1, row);
        }
        (lo, hi) = (lo.min(f), hi.max(l));
    }
}

/// The index of the first value of `row` where `p` holds, testing eight
/// at a time (one vector compare) until one does.
#[inline(always)]
fn first_where<N: Copy>(row: &[N], p: impl Fn(N) -> bool) -> Option<usize> {
    let chunks = row.chunks_exact(8);
    let rest = chunks.remainder();
    scan(chunks, rest, &p, |c| c.iter().position(|&v| p(v)))
}

/// [`first_where`] from the end: the count of values after the last
/// where `p` holds.
#[inline(always)]
fn first_where_rev<N: Copy>(row: &[N], p: impl Fn(N) -> bool) -> Option<usize> {
    let chunks = row.rchunks_exact(8);
    let rest = chunks.remainder();
    scan(chunks, rest, &p, |c| c.iter().rev().position(|&v| p(v)))
}

/// The count of values before the first where `p` holds, in the order
/// `chunks` of eight and then `rest` present them (`at`: that count
/// within one of them).
#[inline(always)]
fn scan<'a, N: Copy + 'a>(
    chunks: impl Iterator<Item = &'a [N]>,
    rest: &[N],
    p: &impl Fn(N) -> bool,
    at: impl Fn(&[N]) -> Option<usize>,
) -> Option<usize> {
    let mut base = 0;
    for (c, b) in chunks.zip((0..).step_by(8)) {
        if c.iter().fold(false, |any, &v| any | p(v)) {
            return at(c).map(|k| b + k);
        }
        base = b + 8;
    }
    at(rest).map(|k| base + k)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every cell of a region with a corner above `lo` lies in its line's
    /// span, along either axis, and a line of cells whose corners are all
    /// at or below `lo` has none: random sheets of blobs and holes (rows
    /// and columns that are not convex), random regions and levels.
    #[test]
    fn spans_hold_every_cell_that_may_show() {
        let mut next = crate::testing::below(0x5EED_5A45);
        let mut buf = [0i32; BUF_LEN];
        for case in 0..3000 {
            let (cr, region) = crate::testing::regions(&mut next, (40, 40));
            let data: [f32; 41 * 41] = core::array::from_fn(|_| match next(4) {
                0 if next(50) == 0 => f32::NAN,
                0 => 0.0,
                _ => next(100) as f32 / 100.0,
            });
            let sheet = Sheet {
                data: &data[..cr.width() * cr.height()],
                region: cr,
            };
            let lo = next(110) as f32 / 100.0;
            let last = (region.m1 + next(2) as i64, region.n1 + next(2) as i64);
            for along in 0..2 {
                let kept = sheet.spans(lo, region, along, &mut buf).unwrap().keep();
                // Read back from their buffer, as the plane after reads them.
                let spans = kept.view(&buf).unwrap();
                for j in region.n0..=region.n1 {
                    for i in region.m0..=region.m1 {
                        let (i1, j1) = ((i + 1).min(last.0), (j + 1).min(last.1));
                        if i1 > region.m1 || j1 > region.n1 {
                            continue; // not a cell of the region
                        }
                        let c = [(i, j), (i1, j), (i, j1), (i1, j1)];
                        if c.iter().all(|&(m, n)| sheet.get(m, n) <= lo) {
                            continue;
                        }
                        let (line, at) = if along == 0 { (j, i) } else { (i, j) };
                        let k = (line - spans.first) as usize;
                        let (f, l) = (spans.firsts[k], spans.lasts[k]);
                        assert!(
                            f as i64 <= at && at <= l as i64,
                            "case {case} along {along}: cell ({i}, {j}) outside {f}..={l}"
                        );
                        assert_eq!(
                            spans.hull(spans.lines(line as f32 + 0.5, line as f32 + 0.99)),
                            (f, l)
                        );
                    }
                }
                if along == 0 {
                    // Rows' spans are their own: a line has one exactly
                    // when its two sample rows are not all at or below `lo`.
                    for k in 0..region.height() {
                        let n = region.n0 + k as i64;
                        let rows = [n, (n + 1).min(region.n1)];
                        let air = rows
                            .iter()
                            .all(|&n| (region.m0..=region.m1).all(|m| sheet.get(m, n) <= lo));
                        assert!(
                            !air || spans.firsts[k] > spans.lasts[k],
                            "case {case}: row {k} kept"
                        );
                        assert!(air || spans.firsts[k] <= spans.lasts[k]);
                    }
                }
            }
        }
    }

    /// `crossing` keeps every row whose hull is not empty, and drops at
    /// least the rows beyond the lines with spans: random spans (lines
    /// without one among them) and rows crossing lines that move up or
    /// down with the row, clamped at the ends.
    #[test]
    fn crossing_keeps_every_row_with_a_hull() {
        let mut next = crate::testing::below(0xC0A5_51E5);
        let (mut kept, mut dropped) = (0, 0);
        for case in 0..5000 {
            let lines = 1 + next(40) as usize;
            let mut firsts = [0i32; 40];
            let mut lasts = [0i32; 40];
            for k in 0..lines {
                let f = next(30) as i32;
                (firsts[k], lasts[k]) = if next(3) == 0 {
                    (i32::MAX, i32::MIN)
                } else {
                    (f, f + next(9) as i32)
                };
            }
            let spans = Spans {
                along: 0,
                first: next(20) as i64,
                firsts: &firsts[..lines],
                lasts: &lasts[..lines],
            };
            // Row r crosses coordinates [a + r d, a + r d + w].
            let a = next(120) as f32 - 40.0;
            let d = [(next(300) as f32 - 150.0) / 64.0, 0.0][usize::from(case % 9 == 0)];
            let w = next(50) as f32 / 8.0;
            let line = |r: u32| {
                let x = a + r as f32 * d;
                spans.lines(x, x + w)
            };
            let rows = next(10)..next(60);
            let range = spans.crossing(rows.clone(), line);
            for r in rows {
                let (f, l) = spans.hull(line(r));
                if f <= l {
                    assert!(
                        range.contains(&r),
                        "case {case}: row {r} has {f}..={l}, not in {range:?}"
                    );
                    kept += 1;
                } else if !range.contains(&r) {
                    dropped += 1;
                }
            }
        }
        assert!(
            kept > 20_000 && dropped > 20_000,
            "{kept} kept, {dropped} dropped"
        );
    }
}
