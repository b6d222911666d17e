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
        // (Rows are gathered as stored: x fastest.)
        if !vol.x_fastest() {
            return Err(Error::Unsupported(
                "a brick summary reads samples stored x fastest",
            ));
        }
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
                let top = (u8::MAX, 0);
                fold_rows(dims, rows, out, top, |i, lo, hi| extend(s, i, lo, hi));
                out.iter_mut()
                    .filter(|r| r[0] <= r[1])
                    .for_each(|r| *r = r.map(density(255.0)));
            }
            Samples::U16(s) => {
                let top = (u16::MAX, 0);
                fold_rows(dims, rows, out, top, |i, lo, hi| extend(s, i, lo, hi));
                out.iter_mut()
                    .filter(|r| r[0] <= r[1])
                    .for_each(|r| *r = r.map(density(65535.0)));
            }
            Samples::F32(_) => {
                // Densities, windowed (a window maps NaN to zero).
                let floats = |first: usize, lo: &mut [f32], hi: &mut [f32]| {
                    for (k, (l, h)) in lo.iter_mut().zip(hi).enumerate() {
                        let d = vol.density_f64(first + k) as f32;
                        (*l, *h) = (least(*l, d), most(*h, d));
                    }
                };
                let top = (f32::INFINITY, f32::NEG_INFINITY);
                fold_rows(dims, rows, out, top, floats)
            }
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

/// The smaller of two values (written as a select, which vectorises to
/// one instruction a lane for every sample type).
#[inline(always)]
fn least<T: PartialOrd>(a: T, b: T) -> T {
    if b < a {
        b
    } else {
        a
    }
}

/// The larger of two values (as [`least`]).
#[inline(always)]
fn most<T: PartialOrd>(a: T, b: T) -> T {
    if b > a {
        b
    } else {
        a
    }
}

/// Folds the samples of `s` from index `first` on into the running
/// extremes `lo` and `hi` (as many as they hold).
fn extend<T: Copy + PartialOrd>(s: &[T], first: usize, lo: &mut [T], hi: &mut [T]) {
    let row = s.get(first..).unwrap_or(&[]);
    for ((l, h), &v) in lo.iter_mut().zip(hi).zip(row) {
        (*l, *h) = (least(*l, v), most(*h, v));
    }
}

/// Folds the voxels of the z `slices` into every brick whose widened box
/// holds them: a slice's rows are gathered per brick row, sample by sample
/// across the row (where it vectorises), and each brick's window is read
/// off the gathered row once per brick row. `gather(first, lo, hi)` folds
/// the samples from memory index `first` on into the running extremes `lo`
/// and `hi`, stored values of `T` whose extremes start at `(top, bottom)`.
fn fold_rows<T: Copy + PartialOrd + Into<f32>>(
    dims: [usize; 3],
    slices: core::ops::Range<usize>,
    out: &mut [[f32; 2]],
    (top, bottom): (T, T),
    gather: impl Fn(usize, &mut [T], &mut [T]),
) {
    let c = count(dims);
    // A row's bricks, a bounded batch at a time, and the voxels their
    // widened windows cover.
    const BATCH: usize = 64;
    const BLOCK: usize = BATCH * BRICK + 2 * REACH;
    // Brick row `by` gathers in slot `by % 2`: its widened rows
    // (`BRICK + 2 REACH`) are fewer than two bricks', so the two brick
    // rows a row belongs to differ in parity.
    let mut lo = [[top; BLOCK]; 2];
    let mut hi = [[bottom; BLOCK]; 2];
    for z in slices {
        let bz = bricks_holding(z, c[2]);
        for b0 in (0..c[0]).step_by(BATCH) {
            let nb = BATCH.min(c[0] - b0);
            let x0 = span(b0, dims[0]).0;
            let len = span(b0 + nb - 1, dims[0]).1 + 1 - x0;
            for y in 0..dims[1] {
                let first = dims[0] * (y + dims[1] * z) + x0;
                for by in bricks_holding(y, c[1]) {
                    let (lo, hi) = (&mut lo[by % 2][..len], &mut hi[by % 2][..len]);
                    gather(first, lo, hi);
                    if y < span(by, dims[1]).1 {
                        continue; // the brick row has more rows to come
                    }
                    for bx in b0..b0 + nb {
                        let (a, b, _) = span(bx, dims[0]);
                        let (a, b) = (a - x0, b - x0);
                        let min = lo[a..=b].iter().fold(top, |m, &v| least(m, v)).into();
                        let max = hi[a..=b].iter().fold(bottom, |m, &v| most(m, v)).into();
                        for z_b in bz.clone() {
                            if let Some(cell) = out.get_mut(bx + c[0] * (by + c[1] * z_b)) {
                                *cell = [cell[0].min(min), cell[1].max(max)];
                            }
                        }
                    }
                    lo.fill(top);
                    hi.fill(bottom);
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
        check_volume(vol, buf);
        // The same voxels in the other sample types.
        let (mut wide, mut float) = ([0u16; 8192], [0f32; 8192]);
        for ((w, f), &v) in wide.iter_mut().zip(&mut float).zip(s) {
            (*w, *f) = (u16::from(v) * 257, f32::from(v) - 0.5);
        }
        let n = s.len();
        check_volume(Volume::new(Samples::U16(&wide[..n]), dims).unwrap(), buf);
        let float = Volume::new(Samples::F32(&float[..n]), dims).unwrap();
        check_volume(float.with_window(-0.5, 254.5).unwrap(), buf);
    }

    fn check_volume(vol: Volume, buf: &mut [[f32; 2]]) {
        let dims = vol.dims();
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
        // Sizes that end a brick anywhere along each axis, a brick's
        // reach past the volume's far side included.
        let s: [u8; 17 * 11 * 9] = core::array::from_fn(|_| sparse(&mut bits));
        for dims in [
            [1, 1, 1],
            [3, 5, 2],
            [8, 8, 8],
            [9, 2, 8],
            [16, 11, 3],
            [17, 1, 9],
        ] {
            let n = dims.iter().product();
            check(dims, &s[..n], &mut buf, None);
        }
        // Dense voxels rising along y and z (every brick row its own
        // extremes), and bricks whose widened box stays inside: minima
        // above zero.
        let s: [u8; 20 * 19 * 21] = core::array::from_fn(|i| {
            let (y, z) = (i / 20 % 19, i / (20 * 19));
            (20 + 5 * y + 4 * z) as u8 + (bits.next().unwrap() % 9) as u8
        });
        let mut big = [[0f32; 2]; 27];
        check([20, 19, 21], &s, &mut big, None);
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
