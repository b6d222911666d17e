//! Where a row of points crosses a sheet interval: the columns of a
//! plane's row that may show, bounded once per row so the walker tests
//! only those points.

/// Where a plane's rows of points go along one sheet axis: point `x0 +
/// col` of the row at `a` has coordinate `a + (x0 + col) d`. What the rows
/// share — the reciprocal of `d`, the rounding terms — is computed once a
/// plane; [`Cols::span`] bounds one row.
#[derive(Clone, Copy)]
pub(super) struct Cols {
    d: f32,
    x0: f32,
    w: f32,
    ad: f32,
    inv: f32,
    /// `(|x0| + w) |d|`: how far the row's coordinate moves.
    reach: f32,
}

impl Cols {
    /// The columns of the row at `(a_u, a_v)` whose coordinates may lie in
    /// both intervals. (Out of line on bare-metal targets, where flash is
    /// the budget; inlined elsewhere.)
    #[cfg_attr(target_os = "none", inline(never))]
    #[cfg_attr(not(target_os = "none"), inline(always))]
    pub(super) fn row(
        [u, v]: &[Cols; 2],
        (au, ru): (f32, (f32, f32)),
        (av, rv): (f32, (f32, f32)),
    ) -> (u32, u32) {
        let (a0, a1) = u.span(au, ru);
        let (b0, b1) = v.span(av, rv);
        (a0.max(b0), a1.min(b1))
    }

    pub(super) fn new(d: f32, (x0, w): (i32, u32)) -> Cols {
        let ad = libm::fabsf(d);
        Cols {
            d,
            x0: x0 as f32,
            w: w as f32,
            ad,
            inv: 1.0 / d,
            reach: (libm::fabsf(x0 as f32) + w as f32) * ad,
        }
    }

    /// Columns `[c0, c1)` of the row at `a` whose coordinates may lie in
    /// `[s0, s1]` (columns count from the row's first point; empty: `c0 >=
    /// c1`): a conservative interval in single precision, the exact test
    /// is per pixel. Its slack: two pixels, and the f32 rounding of the
    /// pixel's coordinate `a + px d`, of the bounds and of the reciprocal,
    /// each a few units of 2^-24 of the magnitudes involved (1e-6 is eight
    /// of them).
    #[inline(always)]
    fn span(&self, a: f32, (s0, s1): (f32, f32)) -> (u32, u32) {
        let w = self.w;
        if !(self.ad >= 1e-2) {
            // Nearly constant along the row: the row is out when its whole
            // range `a ± reach` (and the rounding) misses the interval;
            // NaN bounds nothing.
            let reach = self.reach + (libm::fabsf(a) + libm::fabsf(s0) + libm::fabsf(s1)) * 1e-6;
            if a + reach < s0 || a - reach > s1 {
                return (0, 0);
            }
            return (0, w as u32);
        }
        // In column units: point x0 + col has coordinate a0 + col d (the
        // walker's own product (x0 + col) d rounds within the slack).
        let a0 = a + self.x0 * self.d;
        let (t0, t1) = ((s0 - a0) * self.inv, (s1 - a0) * self.inv);
        let (t0, t1) = if t0 < t1 { (t0, t1) } else { (t1, t0) };
        let size = libm::fabsf(s0) + libm::fabsf(s1);
        let slack = 2.0
            + (libm::fabsf(a) + libm::fabsf(a0) + size + self.reach) * 1e-6 * libm::fabsf(self.inv);
        // Floor and ceiling by truncation, of values clamped near the row
        // (a NaN bound cuts nothing).
        let x = (t0 - slack).max(-2.0).min(w + 2.0);
        let y = (t1 + slack).min(w + 2.0).max(-2.0);
        let (i, j) = (x as i32, y as i32);
        let lo = (i - i32::from(i as f32 > x)).max(0);
        let hi = (j + i32::from((j as f32) < y) + 1).min(w as i32);
        if hi <= lo {
            return (0, 0);
        }
        (lo as u32, hi as u32)
    }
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
            // Rows of pixels, and rows of intermediate samples that start
            // left of the origin.
            let first = (next() * 300.0) as i32 - if case % 7 == 0 { 500 } else { 0 };
            let width = 1 + (next() * 400.0) as u32;
            let mut axis = || {
                let d = (next() - 0.5) * [0.05f32, 1.0, 8.0][case % 3];
                // Half the cases put the sheet's edge on a pixel of the row,
                // where rounding decides.
                let a = if case % 2 == 0 {
                    (next() - 0.5) * 3.0 * scale
                } else {
                    -libm::floorf(first as f32 + next() * width as f32) * d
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
            let cols = [ux, vx].map(|d| Cols::new(d, (first, width)));
            let (c0, c1) = Cols::row(&cols, (au, (s0, s1)), (av, (s0, s1)));
            for col in 0..width {
                let px = first + col as i32;
                let (u, v) = (au + px as f32 * ux, av + px as f32 * vx);
                if u >= s0 && u <= s1 && v >= s0 && v <= s1 {
                    assert!(
                        c0 <= col && col < c1,
                        "case {case}: column {col} outside [{c0}, {c1})"
                    );
                }
            }
        }
    }
}
