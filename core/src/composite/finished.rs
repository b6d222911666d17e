//! Finished: a bit per point of a tile that has finished (early
//! termination), kept across its planes — what lets a row's walk pass over
//! eight finished points with one test instead of computing where each
//! meets the sheet and loading its transmittance. (Not on bare metal,
//! whose stack is the budget: the buffer is empty there.)

/// The most 64-point words a tile keeps (a 256 × 256 tile; a larger one
/// keeps none, and tests every point).
const WORDS: usize = if cfg!(target_os = "none") { 0 } else { 1024 };

/// The `u64`s a tile's bits take.
pub(crate) const BUF_LEN: usize = WORDS;

/// A tile's finished points, row by row (`per_row` words a row).
pub(crate) struct Finished<'b> {
    bits: &'b mut [u64],
    per_row: usize,
}

impl<'b> Finished<'b> {
    /// The bits of a `w × h` grid of points in `buf`, as earlier planes left
    /// them (`None` when they do not fit, and on bare metal).
    #[inline(always)]
    pub fn new(buf: &'b mut [u64], (w, h): (u32, u32)) -> Option<Self> {
        if cfg!(target_os = "none") {
            return None;
        }
        let per_row = (w as usize).div_ceil(64);
        let bits = buf.get_mut(..per_row.checked_mul(h as usize)?)?;
        (per_row > 0).then_some(Finished { bits, per_row })
    }

    /// Whether the `n` (at most 8) points of `row` from column `col` have
    /// all finished.
    #[inline(always)]
    pub fn all(&self, row: u32, col: u32, n: usize) -> bool {
        let at = row as usize * self.per_row + col as usize / 64;
        let word = |k: usize| self.bits.get(k).copied().unwrap_or(0);
        // The eight bits from `col`, across a word's end.
        let (lo, hi) = (word(at), word(at + 1));
        let shift = col % 64;
        let run = (lo >> shift) | if shift == 0 { 0 } else { hi << (64 - shift) };
        let mask = (1u64 << n.min(8)) - 1;
        run & mask == mask
    }

    /// Marks the point at `row`, `col` finished (it stays so: a point's
    /// transmittance only falls).
    #[inline(always)]
    pub fn set(&mut self, row: u32, col: u32) {
        let at = row as usize * self.per_row + col as usize / 64;
        if let Some(w) = self.bits.get_mut(at) {
            *w |= 1 << (col % 64);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Eight points from any column, across word ends, are all finished
    /// exactly when each was marked; rows do not mix; a grid larger than
    /// the buffer takes no bits.
    #[test]
    fn runs_are_all_finished_exactly_when_each_point_is() {
        let mut next = crate::testing::below(0xF1_4153);
        let (w, h) = (150u32, 5u32);
        let mut buf = [0u64; 15];
        let mut f = Finished::new(&mut buf, (w, h)).unwrap();
        let mut marked = [[false; 150]; 5];
        for _ in 0..600 {
            let (r, c) = (next(h), next(w));
            f.set(r, c);
            marked[r as usize][c as usize] = true;
            for row in 0..h {
                for col in 0..w {
                    let n = (w - col).min(8) as usize;
                    let want = (0..n).all(|k| marked[row as usize][col as usize + k]);
                    assert_eq!(f.all(row, col, n), want, "{row} {col} {n}");
                }
            }
        }
        assert!(Finished::new(&mut buf, (150, 6)).is_none());
        assert!(Finished::new(&mut buf, (0, 6)).is_none());
    }
}
