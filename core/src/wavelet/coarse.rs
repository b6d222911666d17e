//! A compressed volume's coarse levels synthesised once, in the caller's
//! buffers: the approximation on grid `g` (the inverse transform of bands
//! `0..=g`, a volume of `1/8^(L-g)` the voxels), laid out for planes
//! across one axis.
//!
//! Without it every plane combines the coarse bands' coefficients along
//! the slicing axis and synthesises them up the levels in its sheet, and
//! every tile repeats that over its region grown by the filters' margins:
//! a level-0 coefficient of four levels is read by some 60 planes, and the
//! coarse bands are the ones a threshold keeps. Synthesised once, grid `g`
//! is read like voxel slices: a plane weighs the few slices its window
//! covers. The result is the same reconstruction (synthesis is linear and
//! separable, and the slab weights are its transpose), rounded otherwise.

use crate::error::{check_len, Buffer, Error, Parameter};
use crate::plan::Axes;
use crate::wavelet::sparse::{coords, Origin, Sparse};
use crate::wavelet::transform::{recompose, scratch_len};

/// The largest magnitude a grid value keeps: densities lie in `[0, 1]`, so
/// a value beyond ±2^14 comes from a corrupt file. Bounded (and NaN as
/// zero), a value converts to every numeric type without saturating, and
/// the planes that read it need no test per value.
pub const LIMIT: f32 = 16384.0;

/// The approximation of a [`Sparse`] volume on one grid, slices across
/// one axis: finite values within ±[`LIMIT`].
#[derive(Clone, Copy, Debug)]
pub struct Coarse<'a> {
    grid: usize,
    axis: usize,
    /// Grid sides along the slicing, column and row axes.
    sides: [usize; 3],
    /// Slices across the axis, each rows of columns.
    values: &'a [f32],
    /// The coefficients it was synthesised from.
    #[cfg_attr(not(feature = "wavelet-cache"), allow(dead_code))]
    origin: Origin,
}

impl<'a> Coarse<'a> {
    /// The elements [`Coarse::build`] needs for grid `grid`: values, and
    /// scratch.
    pub fn lens(coeffs: &Sparse, grid: u32) -> Result<(usize, usize), Error> {
        if grid > coeffs.levels() {
            return Err(Error::OutOfRange(Parameter::WaveletLevels));
        }
        let side = coeffs.dims().map(|d| d >> (coeffs.levels() - grid));
        let n = side
            .iter()
            .try_fold(1usize, |a, &s| a.checked_mul(s))
            .ok_or(Error::TooLarge)?;
        let scratch = n.checked_add(scratch_len(side)).ok_or(Error::TooLarge)?;
        Ok((n, scratch))
    }

    /// Synthesises the approximation on grid `grid` (0 = the stored
    /// approximation, `levels` = the whole volume) from `coeffs` into
    /// `values`, slices across `axis` (0 = x, 1 = y, 2 = z); `scratch`
    /// holds the Mallat block while it is transformed.
    ///
    /// ```
    /// use hisplat_core::coarse::Coarse;
    /// use hisplat_core::sparse::{encode, encoded_len, Sparse};
    /// use hisplat_core::wavelet::{decompose, scratch_len, Wavelet};
    /// let dims = [8, 8, 8];
    /// let mut c: Vec<f32> = (0..512).map(|i| (i as f32 * 0.1).sin()).collect();
    /// let v = c.clone();
    /// decompose(Wavelet::Haar, &mut c, dims, 2, &mut vec![0.0; scratch_len(dims)], &mut 0)?;
    /// let mut bytes = vec![0u8; encoded_len(&c)];
    /// let n = encode(&c, dims, Wavelet::Haar, 2, &mut bytes)?;
    /// let s = Sparse::parse(&bytes[..n])?;
    /// let (nv, ns) = Coarse::lens(&s, 2)?;
    /// let (mut values, mut scratch) = (vec![0.0; nv], vec![0.0; ns]);
    /// let whole = Coarse::build(&s, 2, 2, &mut values, &mut scratch)?;
    /// assert!((values[9] - v[9]).abs() < 1e-5); // grid 2 is the volume itself
    /// # Ok::<(), hisplat_core::Error>(())
    /// ```
    pub fn build(
        coeffs: &Sparse,
        grid: u32,
        axis: usize,
        values: &'a mut [f32],
        scratch: &mut [f32],
    ) -> Result<Coarse<'a>, Error> {
        if axis > 2 {
            return Err(Error::Unsupported("a coarse grid's axis is 0, 1 or 2"));
        }
        let (n, ns) = Coarse::lens(coeffs, grid)?;
        check_len(Buffer::Work, n, values.len())?;
        check_len(Buffer::Work, ns, scratch.len())?;
        let dims = coeffs.dims();
        let side = dims.map(|d| d >> (coeffs.levels() - grid));
        let (block, work) = scratch.split_at_mut(n);
        block.fill(0.0);
        // The Mallat block `[0, side)³` holds bands `0..=grid` and is the
        // Mallat layout of their `grid`-level decomposition.
        for (i, v) in coeffs.entries() {
            let c = coords(i, dims);
            if c.iter().zip(&side).all(|(c, s)| c < s) {
                block[c[0] + side[0] * (c[1] + side[1] * c[2])] = v;
            }
        }
        if grid > 0 {
            recompose(coeffs.wavelet(), block, side, grid, work, &mut 0)?;
        }
        let Axes { b: col, c: row, .. } = Axes::across(axis);
        let sides = [side[axis], side[col], side[row]];
        let mut at = 0;
        for a in 0..sides[0] {
            for r in 0..sides[2] {
                for c in 0..sides[1] {
                    let mut p = [0; 3];
                    (p[axis], p[col], p[row]) = (a, c, r);
                    let v = block[p[0] + side[0] * (p[1] + side[1] * p[2])];
                    values[at] = if v.is_finite() {
                        v.clamp(-LIMIT, LIMIT)
                    } else {
                        0.0
                    };
                    at += 1;
                }
            }
        }
        Ok(Coarse {
            grid: grid as usize,
            axis,
            sides,
            values: &values[..n],
            origin: coeffs.origin(),
        })
    }

    /// The grid.
    pub fn grid(&self) -> u32 {
        self.grid as u32
    }

    /// The slicing axis.
    pub fn axis(&self) -> usize {
        self.axis
    }

    /// The coefficients it was synthesised from.
    // Attaching needs the `wavelet-cache` feature.
    #[cfg_attr(not(feature = "wavelet-cache"), allow(dead_code))]
    pub(crate) fn origin(&self) -> Origin {
        self.origin
    }

    /// Grid sides along the slicing, column and row axes.
    pub(crate) fn sides(&self) -> [usize; 3] {
        self.sides
    }

    /// The value at grid position `p` (x, y, z; 0 outside the grid).
    pub fn value(&self, p: [usize; 3]) -> f32 {
        let Axes { b: col, c: row, .. } = Axes::across(self.axis);
        let [_, w, h] = self.sides;
        let (a, r, c) = (p[self.axis], p[row], p[col]);
        if a >= self.sides[0] || r >= h || c >= w {
            return 0.0;
        }
        self.values.get((a * h + r) * w + c).copied().unwrap_or(0.0)
    }

    /// Row `r` of slice `a` (both within the grid; empty otherwise).
    #[inline(always)]
    pub(crate) fn row(&self, a: usize, r: usize) -> &'a [f32] {
        let [_, w, h] = self.sides;
        self.values
            .get((a * h + r) * w..(a * h + r + 1) * w)
            .unwrap_or(&[])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wavelet::sparse::{encode, encoded_len};
    use crate::wavelet::Wavelet;

    /// The grid's largest magnitude, after checking every value is finite
    /// and within ±LIMIT, for a Haar volume whose coefficients are `m` and
    /// `-m` alternately.
    fn largest(m: f32) -> f32 {
        let dims = [8, 8, 8];
        let mut c = [m; 512];
        for v in c.iter_mut().step_by(3) {
            *v = -m;
        }
        let mut bytes = [0u8; 16384];
        let bytes = &mut bytes[..encoded_len(&c)];
        let n = encode(&c, dims, Wavelet::Haar, 3, bytes).unwrap();
        let s = Sparse::parse(&bytes[..n]).unwrap();
        let (nv, ns) = Coarse::lens(&s, 3).unwrap();
        let (mut values, mut scratch) = ([0f32; 512], [0f32; 4096]);
        let values = &mut values[..nv];
        Coarse::build(&s, 3, 0, values, &mut scratch[..ns]).unwrap();
        assert!(values.iter().all(|v| v.is_finite() && v.abs() <= LIMIT));
        values.iter().fold(0f32, |a, v| a.max(v.abs()))
    }

    /// Coefficients that are finite (all a file may hold) can still
    /// synthesise to values past any density, or to infinities and NaN:
    /// the grid keeps finite values within ±LIMIT, which the planes
    /// convert without a test.
    #[test]
    fn out_of_range_synthesis_stays_bounded() {
        assert_eq!(largest(1e6), LIMIT);
        largest(3e38);
        assert!(largest(0.1) < 1.0);
    }
}
