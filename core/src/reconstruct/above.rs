//! Above: the cells of a plane's region whose four corners all lie in a
//! layer above the visible range, a bit each — what lets a pre-integrated
//! segment inside such a layer (white matter under a grey-matter band) be
//! passed over without its corners being read or interpolated. (Not on
//! bare metal, whose flash is the budget: only its type is used there.)
#![cfg_attr(target_os = "none", allow(dead_code))]

use crate::num::Num;
use crate::plan::Region;
use crate::reconstruct::sheet::Sheet;

/// The most cell rows a region may have (and 64 columns, a bit each); none
/// on bare metal, whose flash and stack are the budget, nor without
/// skipping.
const ROWS: usize = if cfg!(target_os = "none") || !cfg!(feature = "skip-empty") {
    0
} else {
    512
};

/// Bytes `b_i` in {0, 1} times this put `b_i` at bit `56 + i` (the other
/// products land at distinct bits below 56, or above 63).
const GATHER: u64 = 0x0102_0408_1020_4080;

/// The `u64`s [`Sheet::above`] needs for any region it takes.
pub(crate) const BUF_LEN: usize = ROWS;

/// Per cell row of a region, a bit per cell: set when its four corners
/// all lie in `[hi, 2 hi]`.
pub(crate) struct Above<'b> {
    m0: i64,
    n0: i64,
    rows: &'b [u64],
}

impl Above<'_> {
    /// Whether the cell whose lower corner is `(i, j)` has its four corners
    /// in the layer. (A cell clamped at the sheet's last sample is not
    /// marked: its upper neighbour lies outside the region.)
    #[inline(always)]
    pub fn holds(&self, (i, j): (i32, i32)) -> bool {
        // Offsets in wrapping 32-bit arithmetic: one below the region wraps
        // past every row and column, so one test each.
        let (di, dj) = (
            (i as i64).wrapping_sub(self.m0) as u32,
            (j as i64).wrapping_sub(self.n0) as u32,
        );
        let row = self.rows.get(dj as usize).copied().unwrap_or(0);
        di < 64 && (row >> di) & 1 == 1
    }
}

impl<N: Num> Sheet<'_, N> {
    /// The cells of `region` whose four corners all lie in `[hi, hi2]`, in
    /// `buf` ([`BUF_LEN`] elements; `None` when `region` is wider than 64
    /// samples, taller than the buffer, or outside the computed region).
    /// A byte per sample from two vector compares, eight packed at a time
    /// by one multiply: about 5 instructions a sample on x86-64, where a
    /// point passed over saves about 80.
    pub fn above<'b>(
        &self,
        (hi, hi2): (N, N),
        region: Region,
        buf: &'b mut [u64],
    ) -> Option<Above<'b>> {
        let cr = self.region;
        let inside = region.m0 >= cr.m0 && region.m1 <= cr.m1;
        if region.is_empty() || !inside || region.n0 < cr.n0 || region.n1 > cr.n1 {
            return None;
        }
        let (w, h) = (region.width(), region.height());
        let rows = buf.get_mut(..h).filter(|_| w <= 64)?;
        for (n, bits) in (region.n0..).zip(rows.iter_mut()) {
            // A byte per sample (vector compares), then eight bytes to eight
            // bits by one multiply.
            let mut flags = [0u8; 64];
            for (f, &v) in flags.iter_mut().zip(self.row(n, region.m0, w)) {
                *f = u8::from((v >= hi) & (v <= hi2));
            }
            let mut mask = 0u64;
            for (k, c) in flags.chunks_exact(8).take(w.div_ceil(8)).enumerate() {
                let x = c.iter().rev().fold(0u64, |x, &b| (x << 8) | u64::from(b));
                mask |= (x.wrapping_mul(GATHER) >> 56) << (8 * k);
            }
            *bits = mask;
        }
        // A cell: samples i and i + 1 of rows j and j + 1.
        for k in 0..h {
            let both = rows[k] & rows.get(k + 1).copied().unwrap_or(0);
            rows[k] = both & (both >> 1);
        }
        Some(Above {
            m0: region.m0,
            n0: region.n0,
            rows,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cell is marked exactly when its four corners lie in the layer and
    /// its upper neighbours in the region: random sheets with NaN, random
    /// regions and layers.
    #[test]
    fn marks_exactly_the_cells_inside_the_layer() {
        let mut next = crate::testing::below(0xAB0E_5EED);
        let mut buf = [0u64; BUF_LEN];
        let mut marked = 0;
        for case in 0..3000 {
            let (cr, region) = crate::testing::regions(&mut next, (70, 40));
            let data: [f32; 71 * 41] = core::array::from_fn(|_| match next(8) {
                0 if next(50) == 0 => f32::NAN,
                0 => 0.0,
                1 => 2.0,
                _ => 0.6 + next(40) as f32 / 100.0,
            });
            let sheet = Sheet {
                data: &data[..cr.width() * cr.height()],
                region: cr,
            };
            let hi = 0.5 + next(20) as f32 / 100.0;
            let Some(above) = sheet.above((hi, hi + hi), region, &mut buf) else {
                assert!(region.width() > 64, "case {case}: {region:?} refused");
                continue;
            };
            let layer = |m: i64, n: i64| (hi..=hi + hi).contains(&sheet.get(m, n));
            for j in region.n0 - 2..=region.n1 + 2 {
                for i in region.m0 - 2..=region.m1 + 2 {
                    let inside = region.m0 <= i && i < region.m1 && region.n0 <= j && j < region.n1;
                    let want = inside
                        && layer(i, j)
                        && layer(i + 1, j)
                        && layer(i, j + 1)
                        && layer(i + 1, j + 1);
                    assert_eq!(
                        above.holds((i as i32, j as i32)),
                        want,
                        "case {case}: ({i}, {j})"
                    );
                    marked += usize::from(want);
                }
            }
        }
        assert!(marked > 10_000, "{marked}");
    }
}
