//! A volume's density range in bricks: what lets a frame skip the space
//! its transfer function makes transparent.
//!
//! Built once per volume (a pass over the samples, a few KB for a head),
//! classified per frame in a few microseconds: a brick whose densities all
//! map to zero opacity is neither reconstructed nor visited. The skip is
//! exact — compositing zero changes nothing — so a frame renders the same
//! bytes with or without bricks.

use super::volume::{Samples, Volume};
use crate::error::{check_len, Buffer, Error};

/// Voxels along each side of a brick.
pub const BRICK: usize = 8;

/// Voxels beyond each face that a brick's range also covers: a sheet
/// sample reads voxels up to the kernel's radius away, and a sheet brick at
/// `k` samples per voxel reaches `1 - 1/k` voxel further, so ranges that
/// include three voxels around serve every kernel of radius up to two.
pub const REACH: usize = 3;

/// The density range `[min, max]` of every brick of `BRICK³` voxels, each
/// widened by [`REACH`] voxels on every side (zero where that leaves the
/// volume: the medium ends at the box), in the caller's buffer.
#[derive(Clone, Copy, Debug)]
pub struct Bricks<'a> {
    /// `[min, max]` per brick, x fastest.
    range: &'a [[f32; 2]],
    /// Bricks along x, y, z.
    count: [usize; 3],
    /// The volume's dimensions (bricks are only used with their volume).
    dims: [usize; 3],
}

/// Bricks along each axis of a volume of `dims`.
fn count(dims: [usize; 3]) -> [usize; 3] {
    dims.map(|n| n.div_ceil(BRICK))
}

/// The voxels of brick `b` with its reach, clipped to `0..n`, and whether
/// the reach left the volume.
fn span(b: usize, n: usize) -> (usize, usize, bool) {
    let lo = (b * BRICK).saturating_sub(REACH);
    let hi = b * BRICK + BRICK - 1 + REACH;
    let outside = b * BRICK < REACH || hi >= n;
    (lo, hi.min(n - 1), outside)
}

impl<'a> Bricks<'a> {
    /// Elements of the buffer [`Bricks::build`] needs for a volume of
    /// `dims` (one `[min, max]` pair per brick).
    pub fn len(dims: [usize; 3]) -> usize {
        let [x, y, z] = count(dims);
        x.saturating_mul(y).saturating_mul(z)
    }

    /// Summarises `vol` into `out` (at least [`Bricks::len`] pairs).
    ///
    /// ```
    /// use hisplat_core::*;
    /// let mut samples = [0u8; 16 * 8 * 8];
    /// samples[9] = 200; // one bright voxel in the second brick along x
    /// let vol = Volume::new(Samples::U8(&samples), [16, 8, 8])?;
    /// let mut buf = vec![[0f32; 2]; Bricks::len(vol.dims())];
    /// let bricks = Bricks::build(&vol, &mut buf)?;
    /// assert_eq!(bricks.range([1, 0, 0]), Some([0.0, 200.0 / 255.0]));
    /// // The first brick's reach covers voxels 0..=10: it sees the voxel too.
    /// assert_eq!(bricks.range([0, 0, 0]), Some([0.0, 200.0 / 255.0]));
    /// # Ok::<(), Error>(())
    /// ```
    pub fn build(vol: &Volume, out: &'a mut [[f32; 2]]) -> Result<Bricks<'a>, Error> {
        Self::build_rows(vol, 0..vol.dims()[2], out)
    }

    /// [`Bricks::build`] from the z slices `rows` alone (a caller that holds
    /// or may read only part of a volume — a rank's slab and its halo):
    /// each brick's range covers its widened box within `rows`, and a brick
    /// whose box misses `rows` is empty (`[∞, −∞]`: it never shows). A
    /// frame that samples only where every voxel its kernels read lies in
    /// `rows` ([`crate::Clip`] with that reach) is then skipped exactly as
    /// with the whole summary.
    ///
    /// ```
    /// use hisplat_core::*;
    /// let mut samples = [0u8; 8 * 8 * 32];
    /// samples[8 * 8 * 30] = 200; // a bright voxel in the last brick along z
    /// let vol = Volume::new(Samples::U8(&samples), [8, 8, 32])?;
    /// let mut buf = vec![[0f32; 2]; Bricks::len(vol.dims())];
    /// let part = Bricks::build_rows(&vol, 0..12, &mut buf)?;
    /// assert_eq!(part.range([0, 0, 0]), Some([0.0, 0.0]));
    /// assert_eq!(part.range([0, 0, 3]), Some([f32::INFINITY, f32::NEG_INFINITY]));
    /// # Ok::<(), Error>(())
    /// ```
    pub fn build_rows(
        vol: &Volume,
        rows: core::ops::Range<usize>,
        out: &'a mut [[f32; 2]],
    ) -> Result<Bricks<'a>, Error> {
        let dims = vol.dims();
        let rows = rows.start.min(dims[2])..rows.end.min(dims[2]);
        let c = count(dims);
        let n = Self::len(dims);
        check_len(Buffer::Bricks, n, out.len())?;
        let out = &mut out[..n];
        out.fill([f32::INFINITY, f32::NEG_INFINITY]);
        // Integer samples are folded as stored (exact in f32) and mapped to
        // densities once at the end: the densities are monotone in the
        // stored value, with or without a window.
        let density = |top: f32| {
            move |v: f32| {
                if vol.windowed() {
                    vol.window_f32(v)
                } else {
                    v / top
                }
            }
        };
        match vol.samples() {
            Samples::U8(s) => {
                fold_rows(dims, rows.clone(), out, |row, b0, w| {
                    windows(s, row, b0, w, u8::MAX)
                });
                out.iter_mut()
                    .filter(|r| r[0] <= r[1])
                    .for_each(|r| *r = r.map(density(255.0)));
            }
            Samples::U16(s) => {
                fold_rows(dims, rows.clone(), out, |row, b0, w| {
                    windows(s, row, b0, w, u16::MAX)
                });
                out.iter_mut()
                    .filter(|r| r[0] <= r[1])
                    .for_each(|r| *r = r.map(density(65535.0)));
            }
            Samples::F32(_) => fold_rows(dims, rows, out, |(first, _), b0, w| {
                let n = dims[0];
                w.iter_mut().enumerate().for_each(|(k, r)| {
                    let (lo, hi, _) = span(b0 + k, n);
                    *r = (first + lo..=first + hi).fold(
                        [f32::INFINITY, f32::NEG_INFINITY],
                        |[a, b], k| {
                            let d = vol.density_f64(k) as f32;
                            [a.min(d), b.max(d)]
                        },
                    );
                })
            }),
        }
        // Where a brick's reach leaves the volume its kernels see zeros
        // (a brick no row reached stays empty).
        for (i, cell) in out.iter_mut().enumerate() {
            let b = [i % c[0], (i / c[0]) % c[1], i / (c[0] * c[1])];
            if cell[0] <= cell[1] && (0..3).any(|a| span(b[a], dims[a]).2) {
                cell[0] = cell[0].min(0.0);
            }
        }
        Ok(Bricks {
            range: out,
            count: c,
            dims,
        })
    }

    /// A summary [`Bricks::build`] wrote earlier into `summary`, for a
    /// volume of `dims` (kept by the caller across frames: the summary is
    /// built once per volume and window).
    pub fn view(summary: &'a [[f32; 2]], dims: [usize; 3]) -> Result<Bricks<'a>, Error> {
        let n = Self::len(dims);
        check_len(Buffer::Bricks, n, summary.len())?;
        Ok(Bricks {
            range: &summary[..n],
            count: count(dims),
            dims,
        })
    }

    /// Bricks along x, y and z.
    pub fn count(&self) -> [usize; 3] {
        self.count
    }

    /// The dimensions of the volume summarised.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Brick `b`'s `[min, max]` density (with its reach), or `None` past the
    /// last brick.
    pub fn range(&self, b: [usize; 3]) -> Option<[f32; 2]> {
        let c = self.count;
        if (0..3).any(|a| b[a] >= c[a]) {
            return None;
        }
        self.range.get(b[0] + c[0] * (b[1] + c[1] * b[2])).copied()
    }
}

/// The bricks whose widened range along an axis holds voxel `v`.
fn bricks_holding(v: usize, count: usize) -> core::ops::Range<usize> {
    let lo = v.saturating_sub(BRICK - 1 + REACH).div_ceil(BRICK);
    let hi = ((v + REACH) / BRICK).min(count - 1);
    lo..hi + 1
}

/// The smallest and largest value of `row` (`(top, 0)` when it is empty).
fn extremes<T: Copy + Ord + Default>(row: &[T], top: T) -> (T, T) {
    row.iter()
        .fold((top, T::default()), |(a, b), &v| (a.min(v), b.max(v)))
}

/// The windows of bricks `b0..` of one row (`(first, n)`: its first memory
/// index and length) into `w`, as stored values.
fn windows<T: Copy + Ord + Default + Into<f32>>(
    s: &[T],
    (first, n): (usize, usize),
    b0: usize,
    w: &mut [[f32; 2]],
    top: T,
) {
    for (k, r) in w.iter_mut().enumerate() {
        let (lo, hi, _) = span(b0 + k, n);
        let (a, b) = extremes(s.get(first + lo..=first + hi).unwrap_or(&[]), top);
        *r = [a.into(), b.into()];
    }
}

/// Folds every brick's widened window along x (`windows(row, b0, w)` fills
/// the windows of bricks `b0..` of a row into `w`), row by row of the z
/// `slices`, into every brick whose widened y and z ranges hold the row.
fn fold_rows(
    dims: [usize; 3],
    slices: core::ops::Range<usize>,
    out: &mut [[f32; 2]],
    windows: impl Fn((usize, usize), usize, &mut [[f32; 2]]),
) {
    let c = count(dims);
    // One row's windows, a bounded batch of bricks at a time.
    const BATCH: usize = 64;
    let mut w = [[0f32; 2]; BATCH];
    for z in slices {
        let bz = bricks_holding(z, c[2]);
        for y in 0..dims[1] {
            let first = dims[0] * (y + dims[1] * z);
            let by = bricks_holding(y, c[1]);
            for b0 in (0..c[0]).step_by(BATCH) {
                let nb = BATCH.min(c[0] - b0);
                windows((first, dims[0]), b0, &mut w[..nb]);
                for (k, r) in w[..nb].iter().enumerate() {
                    let bx = b0 + k;
                    for z_b in bz.clone() {
                        for y_b in by.clone() {
                            if let Some(cell) = out.get_mut(bx + c[0] * (y_b + c[1] * z_b)) {
                                cell[0] = cell[0].min(r[0]);
                                cell[1] = cell[1].max(r[1]);
                            }
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every brick's range is the extremes of the voxels in its widened
    /// box, zero included where the box leaves the volume.
    fn check(dims: [usize; 3], s: &[u8], buf: &mut [[f32; 2]], window: Option<(f32, f32)>) {
        let mut vol = Volume::new(Samples::U8(s), dims).unwrap();
        if let Some((lo, hi)) = window {
            vol = vol.with_window(lo, hi).unwrap();
        }
        let bricks = Bricks::build(&vol, buf).unwrap();
        let c = bricks.count();
        for bz in 0..c[2] {
            for by in 0..c[1] {
                for bx in 0..c[0] {
                    let b = [bx, by, bz];
                    let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
                    for z in -3i64..11 {
                        for y in -3i64..11 {
                            for x in -3i64..11 {
                                let p = [x + 8 * bx as i64, y + 8 * by as i64, z + 8 * bz as i64];
                                let d = vol.density::<f32>(p, &mut 0);
                                lo = lo.min(d);
                                hi = hi.max(d);
                            }
                        }
                    }
                    assert_eq!(bricks.range(b), Some([lo, hi]), "{dims:?}: brick {b:?}");
                }
            }
        }
        assert_eq!(bricks.range([c[0], 0, 0]), None);
    }

    fn sparse(bits: &mut impl Iterator<Item = u32>) -> u8 {
        let v = bits.next().unwrap_or(0);
        if v.is_multiple_of(5) {
            (v >> 8) as u8
        } else {
            0
        }
    }

    #[test]
    fn ranges_match_the_definition() {
        let mut bits = crate::testing::xorshift(0x1234_5678);
        let s: [u8; 19 * 9 * 17] = core::array::from_fn(|_| sparse(&mut bits));
        let mut buf = [[0f32; 2]; 3 * 2 * 3];
        check([19, 9, 17], &s, &mut buf, None);
        // A window clamps at both ends (and maps zero above its bottom).
        if cfg!(feature = "integer-window") {
            check([19, 9, 17], &s, &mut buf, Some((40.0, 90.0)));
            check([19, 9, 17], &s, &mut buf, Some((-20.0, 90.0)));
        }
        // Rows longer than a batch of 64 bricks (and a partial last brick).
        let s: [u8; 530 * 3 * 2] = core::array::from_fn(|_| sparse(&mut bits));
        let mut buf = [[0f32; 2]; 67];
        check([530, 3, 2], &s, &mut buf, None);
    }

    #[test]
    fn a_short_buffer_is_an_error() {
        let s = [0u8; 9];
        let vol = Volume::new(Samples::U8(&s), [9, 1, 1]).unwrap();
        let mut buf = [[0f32; 2]; 1];
        assert!(matches!(
            Bricks::build(&vol, &mut buf),
            Err(Error::BufferTooSmall {
                buffer: Buffer::Bricks,
                needed: 2,
                got: 1
            })
        ));
    }
}
