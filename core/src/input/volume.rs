//! A read-only view of the caller's volume samples.

use super::bricks::Bricks;
use crate::error::{check_len, sample_count, Buffer, Error, Mismatch, Parameter};
use crate::num::Num;

mod lines;

pub(crate) use lines::Lines;

/// The caller's samples, in memory order `x + nx*(y + ny*z)` (or another
/// order, [`Volume::reordered`]).
#[derive(Clone, Copy, Debug)]
pub enum Samples<'a> {
    /// 8-bit samples; density `v / 255`, or the window rule once a window
    /// is set ([`Volume::with_window`]), as for u16.
    U8(&'a [u8]),
    /// 16-bit samples; density `v / 65535` or the window rule.
    U16(&'a [u16]),
    /// Float samples; density `(v - lo) / (hi - lo)` clamped to `[0, 1]`
    /// with the volume's window. NaN counts as density 0, +Inf as 1 and
    /// -Inf as 0 (the clamp's rule).
    F32(&'a [f32]),
}

impl Samples<'_> {
    fn len(&self) -> usize {
        match self {
            Samples::U8(s) => s.len(),
            Samples::U16(s) => s.len(),
            Samples::F32(s) => s.len(),
        }
    }
}

/// How samples beyond the last one are seen by a reconstruction kernel.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Boundary {
    /// Zero density outside the volume (the medium ends at the box).
    #[default]
    Zero,
    /// The volume repeats periodically (as a wavelet transform sees it).
    Periodic,
}

/// A volume: samples, dimensions and spacing.
#[derive(Clone, Copy, Debug)]
pub struct Volume<'a> {
    samples: Samples<'a>,
    dims: [usize; 3],
    /// Memory steps along x, y and z ([`Volume::reordered`]).
    strides: [usize; 3],
    spacing: [f64; 3],
    window: (f32, f32),
    /// Whether integer samples follow `window` (floats always do).
    windowed: bool,
    boundary: Boundary,
    bricks: Option<Bricks<'a>>,
    /// Every stored integer value's density ([`Volume::with_densities`]).
    table: Option<&'a [f32]>,
}

impl<'a> Volume<'a> {
    /// A volume of `dims` samples (x, y, z) at unit spacing.
    pub fn new(samples: Samples<'a>, dims: [usize; 3]) -> Result<Self, Error> {
        let n = sample_count(dims)?;
        // A dimension must also fit comfortably in f64 / i64 index maths.
        if dims.iter().any(|&d| d > (1 << 24)) {
            return Err(Error::TooLarge);
        }
        check_len(Buffer::Samples, n, samples.len())?;
        Ok(Volume {
            samples,
            dims,
            strides: [1, dims[0], dims[0] * dims[1]],
            spacing: [1.0; 3],
            window: (0.0, 1.0),
            windowed: false,
            boundary: Boundary::Zero,
            bricks: None,
            table: None,
        })
    }

    /// The same volume read from a copy of its samples stored with axis
    /// `order[0]` fastest and `order[2]` slowest (`[0, 1, 2]` is x fastest,
    /// as [`Volume::new`] takes them): window, density table, brick summary
    /// and boundary stay. Stored across the slicing axis (`[1, 2, 0]` for
    /// sheets across x), a reconstruction reads its sheet lines in memory
    /// order; the same positions hold the same densities, so every image is
    /// the same. Refused: an order that is not a permutation of the axes,
    /// and samples of another type or count.
    pub fn reordered(mut self, samples: Samples<'a>, order: [usize; 3]) -> Result<Self, Error> {
        let mut seen = [false; 3];
        for &a in &order {
            match seen.get_mut(a) {
                Some(s) if !*s => *s = true,
                _ => return Err(Error::OutOfRange(Parameter::Order)),
            }
        }
        let same = matches!(
            (self.samples, samples),
            (Samples::U8(_), Samples::U8(_))
                | (Samples::U16(_), Samples::U16(_))
                | (Samples::F32(_), Samples::F32(_))
        );
        if !same || samples.len() != self.samples.len() {
            return Err(Error::Mismatch(Mismatch::CopyAndVolume));
        }
        let [f, m, l] = order;
        self.strides[f] = 1;
        self.strides[m] = self.dims[f];
        self.strides[l] = self.dims[f] * self.dims[m];
        self.samples = samples;
        Ok(self)
    }

    /// Whether x is stored fastest, then y, then z ([`Volume::reordered`]).
    pub fn x_fastest(&self) -> bool {
        self.strides == [1, self.dims[0], self.dims[0] * self.dims[1]]
    }

    /// Whether `axis` is stored slowest (`false` past z): each slice
    /// across it is then one run of memory, and a frame whose planes step
    /// along it reads its sheets in memory order.
    pub fn slices_contiguous(&self, axis: usize) -> bool {
        let s = self.strides;
        s.get(axis).is_some_and(|&a| s.iter().all(|&b| b <= a))
    }

    /// Sets the distance between samples along x, y and z (world units).
    pub fn with_spacing(mut self, spacing: [f64; 3]) -> Result<Self, Error> {
        if spacing.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
            return Err(Error::OutOfRange(Parameter::Spacing));
        }
        self.spacing = spacing;
        Ok(self)
    }

    /// Sets the window `(lo, hi)` mapping samples to densities: density
    /// `(v - lo) / (hi - lo)` clamped to `[0, 1]`, for every sample type
    /// (`v` as stored: 0…255 for u8, 0…65535 for u16). Without a window,
    /// floats use `(0, 1)` and integers their type's range exactly.
    /// Without the `integer-window` feature a window on integer samples is
    /// refused.
    pub fn with_window(mut self, lo: f32, hi: f32) -> Result<Self, Error> {
        let integer = !matches!(self.samples, Samples::F32(_));
        if !(lo.is_finite() && hi.is_finite() && hi > lo)
            || (integer && !cfg!(feature = "integer-window"))
        {
            return Err(Error::OutOfRange(Parameter::Window));
        }
        self.window = (lo, hi);
        self.windowed = true;
        // A table holds the densities of the window it was filled for.
        self.table = None;
        Ok(self)
    }

    /// Entries of the volume's density table: one per value an integer
    /// sample can hold (256 for u8, 65 536 for u16), none for floats.
    pub fn densities_len(&self) -> usize {
        match self.samples {
            Samples::U8(_) => 1 << 8,
            Samples::U16(_) => 1 << 16,
            Samples::F32(_) => 0,
        }
    }

    /// Fills `out` with the density of every value an integer sample can
    /// hold, through the volume's window ([`Volume::densities_len`]
    /// entries): the table [`Volume::with_densities`] reads through.
    pub fn fill_densities(&self, out: &mut [f32]) -> Result<(), Error> {
        let n = self.densities_len();
        check_len(Buffer::Densities, n, out.len())?;
        for (v, d) in out[..n].iter_mut().enumerate() {
            *d = self.table_entry(v, n);
        }
        Ok(())
    }

    /// Value `v`'s density in a table of `n` entries: the expressions of
    /// `density_at`'s readers.
    fn table_entry(&self, v: usize, n: usize) -> f32 {
        if self.windowed() {
            self.window_f32(v as f32)
        } else {
            v as f32 / (n - 1) as f32
        }
    }

    /// Reads integer samples through `table` ([`Volume::fill_densities`]
    /// of this volume, after its window is set): a load instead of a
    /// division per sample, the same densities exactly. A table that is
    /// not this volume's, entry for entry, is refused (it is checked: a
    /// few microseconds); [`Volume::with_window`] drops it. With a window
    /// every numeric type reads through it; without one the types whose
    /// `v / 255` is the f32 quotient (f32). Float samples need none and
    /// ignore it, and so does a core without the `density-table` feature.
    pub fn with_densities(mut self, table: &'a [f32]) -> Result<Self, Error> {
        let n = self.densities_len();
        if n == 0 {
            return Ok(self);
        }
        check_len(Buffer::Densities, n, table.len())?;
        let table = &table[..n];
        let exact = (table.iter().enumerate())
            .all(|(v, d)| d.to_bits() == self.table_entry(v, n).to_bits());
        if !exact {
            return Err(Error::Mismatch(Mismatch::DensitiesAndVolume));
        }
        self.table = Some(table);
        Ok(self)
    }

    /// The density table, where it gives `N` the readers' exact values.
    #[inline(always)]
    fn table<N: Num>(&self) -> Option<&'a [f32]> {
        self.table
            .filter(|_| cfg!(feature = "density-table") && (self.windowed() || N::UNORM_IS_F32))
    }

    /// Whether integer samples follow a window ([`Volume::with_window`];
    /// never without the `integer-window` feature).
    #[inline(always)]
    pub(crate) fn windowed(&self) -> bool {
        cfg!(feature = "integer-window") && self.windowed
    }

    /// Attaches the volume's brick summary ([`Bricks::build`] of this
    /// volume, with its window): frames then skip the bricks their transfer
    /// function makes transparent, with the same bytes. A summary of other
    /// dimensions is refused; one of other samples would skip wrongly.
    pub fn with_bricks(mut self, bricks: Bricks<'a>) -> Result<Self, Error> {
        if bricks.dims() != self.dims {
            return Err(Error::Mismatch(Mismatch::BricksAndVolume));
        }
        self.bricks = Some(bricks);
        Ok(self)
    }

    /// The attached brick summary.
    pub fn bricks(&self) -> Option<Bricks<'a>> {
        self.bricks
    }

    /// The samples.
    pub(crate) fn samples(&self) -> Samples<'a> {
        self.samples
    }

    /// Sets how kernels see the outside of the volume.
    pub fn with_boundary(mut self, boundary: Boundary) -> Self {
        self.boundary = boundary;
        self
    }

    /// Samples along x, y, z.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }
    /// Spacing along x, y, z.
    pub fn spacing(&self) -> [f64; 3] {
        self.spacing
    }
    /// The boundary rule.
    pub fn boundary(&self) -> Boundary {
        self.boundary
    }

    /// Density of the sample at memory index `idx` (0 past the end;
    /// [`Volume::index`] gives in-range indices).
    #[inline(always)]
    pub fn density_at<N: Num>(&self, idx: usize, sat: &mut u32) -> N {
        if let Some(t) = self.table::<N>() {
            let v = match self.samples {
                Samples::U8(s) => s.get(idx).map(|&v| v as usize),
                Samples::U16(s) => s.get(idx).map(|&v| v as usize),
                Samples::F32(_) => None,
            };
            return v
                .and_then(|v| t.get(v))
                .map_or(N::ZERO, |&d| N::from_f32(d, sat));
        }
        let win = |v: f32, sat: &mut u32| N::from_f32(self.window_f32(v), sat);
        match self.samples {
            Samples::U8(s) if self.windowed() => {
                s.get(idx).map_or(N::ZERO, |&v| win(v.into(), sat))
            }
            Samples::U16(s) if self.windowed() => {
                s.get(idx).map_or(N::ZERO, |&v| win(v.into(), sat))
            }
            Samples::U8(s) => s.get(idx).map_or(N::ZERO, |&v| N::from_unorm8(v)),
            Samples::U16(s) => s.get(idx).map_or(N::ZERO, |&v| N::from_unorm16(v)),
            Samples::F32(s) => s.get(idx).map_or(N::ZERO, |&v| win(v, sat)),
        }
    }

    /// Density of the sample at memory index `idx`, in f64 (0 past the end).
    pub fn density_f64(&self, idx: usize) -> f64 {
        let win = |v: f32| self.window_f32(v) as f64;
        match self.samples {
            Samples::U8(s) if self.windowed() => s.get(idx).map_or(0.0, |&v| win(v.into())),
            Samples::U16(s) if self.windowed() => s.get(idx).map_or(0.0, |&v| win(v.into())),
            Samples::U8(s) => s.get(idx).map_or(0.0, |&v| v as f64 / 255.0),
            Samples::U16(s) => s.get(idx).map_or(0.0, |&v| v as f64 / 65535.0),
            Samples::F32(s) => s.get(idx).map_or(0.0, |&v| win(v)),
        }
    }

    #[inline(always)]
    pub(crate) fn window_f32(&self, v: f32) -> f32 {
        let (lo, hi) = self.window;
        let d = (v - lo) / (hi - lo);
        // Two selects, which a line along memory computes in vector
        // registers: `d > 0` fails for NaN and -0 (both map to 0); +Inf
        // clamps to 1.
        let d = if d > 0.0 { d } else { 0.0 };
        if d > 1.0 {
            1.0
        } else {
            d
        }
    }

    /// Memory index of integer position `p`, or `None` outside the volume
    /// (under [`Boundary::Periodic`] every position wraps and is inside).
    #[inline(always)]
    pub fn index(&self, p: [i64; 3]) -> Option<usize> {
        let mut q = [0usize; 3];
        for a in 0..3 {
            let n = self.dims[a] as i64;
            let c = match self.boundary {
                Boundary::Zero => {
                    if p[a] < 0 || p[a] >= n {
                        return None;
                    }
                    p[a]
                }
                Boundary::Periodic => p[a].rem_euclid(n),
            };
            q[a] = c as usize;
        }
        let [sx, sy, sz] = self.strides;
        Some(q[0] * sx + q[1] * sy + q[2] * sz)
    }

    /// Memory stride of one step along `axis`.
    pub(crate) fn stride(&self, axis: usize) -> usize {
        self.strides[axis.min(2)]
    }

    /// Density at integer position `p` with the boundary rule (0 outside).
    #[inline(always)]
    pub fn density<N: Num>(&self, p: [i64; 3], sat: &mut u32) -> N {
        match self.index(p) {
            Some(i) => self.density_at(i, sat),
            None => N::ZERO,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_shapes() {
        let s = [0u8; 8];
        assert_eq!(
            Volume::new(Samples::U8(&s), [2, 2, 0]).unwrap_err(),
            Error::ZeroSize
        );
        assert!(matches!(
            Volume::new(Samples::U8(&s), [2, 2, 3]).unwrap_err(),
            Error::BufferTooSmall {
                needed: 12,
                got: 8,
                ..
            }
        ));
        assert_eq!(
            Volume::new(Samples::U8(&s), [usize::MAX, 2, 2]).unwrap_err(),
            Error::TooLarge
        );
        let v = Volume::new(Samples::U8(&s), [2, 2, 2]).unwrap();
        assert!(v.with_spacing([1.0, f64::NAN, 1.0]).is_err());
        assert!(v.with_spacing([1.0, 0.0, 1.0]).is_err());
    }

    #[test]
    fn float_samples_follow_the_window_rule() {
        let s = [
            f32::NAN,
            f32::INFINITY,
            -1.0,
            5.0,
            7.5,
            10.0,
            f32::NEG_INFINITY,
            0.0,
        ];
        let v = Volume::new(Samples::F32(&s), [2, 2, 2])
            .unwrap()
            .with_window(5.0, 10.0)
            .unwrap();
        let d: [f64; 8] = core::array::from_fn(|i| v.density_f64(i));
        assert_eq!(d, [0.0, 1.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0]);
    }

    #[test]
    #[cfg(feature = "integer-window")]
    fn integer_samples_follow_a_window_once_set() {
        let s: [u16; 8] = [0, 100, 200, 1020, 1021, 65535, 510, 5];
        let v = Volume::new(Samples::U16(&s), [2, 2, 2]).unwrap();
        assert_eq!(v.density_f64(3), 1020.0 / 65535.0);
        let w = v.with_window(0.0, 1020.0).unwrap();
        let d: [f64; 8] = core::array::from_fn(|i| w.density_f64(i));
        assert_eq!(
            d[..6],
            [0.0, 100f32 / 1020.0, 200f32 / 1020.0, 1.0, 1.0, 1.0].map(f64::from)
        );
        // The fixed-point path and the line reader agree with the f64 view.
        let mut acc = [crate::num::Q16::ZERO; 8];
        w.add_line(0, 1, crate::num::Q16::ONE, &mut acc, &mut 0);
        for (i, a) in acc.iter().enumerate() {
            assert_eq!(*a, w.density_at::<crate::num::Q16>(i, &mut 0));
            assert!((a.to_f32() as f64 - d[i]).abs() < 1e-4, "{i}");
        }
        let b = [7u8, 250];
        let v = Volume::new(Samples::U8(&b), [2, 1, 1]).unwrap();
        let w = v.with_window(10.0, 250.0).unwrap();
        assert_eq!([w.density_f64(0), w.density_f64(1)], [0.0, 1.0]);
    }

    #[test]
    fn periodic_boundary_wraps() {
        let s: [u8; 8] = core::array::from_fn(|i| i as u8);
        let v = Volume::new(Samples::U8(&s), [2, 2, 2]).unwrap();
        assert_eq!(v.index([-1, 0, 0]), None);
        let p = v.with_boundary(Boundary::Periodic);
        assert_eq!(p.index([-1, 0, 0]), Some(1));
        assert_eq!(p.index([2, 3, -1]), Some(2 + 4));
    }
}
