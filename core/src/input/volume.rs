//! A read-only view of the caller's volume samples.

use super::bricks::Bricks;
use crate::error::{check_len, sample_count, Buffer, Error, Mismatch, Parameter};
use crate::num::Num;

/// The caller's samples, in memory order `x + nx*(y + ny*z)`.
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
            spacing: [1.0; 3],
            window: (0.0, 1.0),
            windowed: false,
            boundary: Boundary::Zero,
            bricks: None,
            table: None,
        })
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
        // `!(d > 0)` maps NaN to 0; +Inf clamps to 1.
        if !(d > 0.0) {
            0.0
        } else if d > 1.0 {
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
        Some(q[0] + self.dims[0] * (q[1] + self.dims[1] * q[2]))
    }

    /// Memory stride of one step along `axis`.
    pub(crate) fn stride(&self, axis: usize) -> usize {
        match axis {
            0 => 1,
            1 => self.dims[0],
            _ => self.dims[0] * self.dims[1],
        }
    }

    /// `acc[i] += w * density(first + i * stride)` for every `i` (all
    /// indices in range), with the sample type decided once for the line.
    /// Its own function: inlined into the reconstruction, the loop's
    /// registers spill (a sixth more instructions per sample on a
    /// Cortex-M4).
    #[inline(never)]
    pub(crate) fn add_line<N: Num>(
        &self,
        first: usize,
        stride: usize,
        w: N,
        acc: &mut [N],
        sat: &mut u32,
    ) {
        self.each_density(first, stride, acc, sat, |a, d, sat| {
            *a = a.mul_add(d, w, sat)
        });
    }

    /// `acc[i] = density(first + i * stride)`: what [`Volume::add_line`]
    /// leaves in cleared samples with a weight of one (every density lies
    /// in `[0, 1]`, where `0 + d · 1 = d` exactly in every numeric type),
    /// without the multiply-add and the read of `acc` — `fast`'s planes,
    /// which read one slice at weight one.
    #[inline(never)]
    pub(crate) fn set_line<N: Num>(
        &self,
        first: usize,
        stride: usize,
        acc: &mut [N],
        sat: &mut u32,
    ) {
        self.each_density(first, stride, acc, sat, |a, d, _| *a = d);
    }

    /// `put(acc[i], density(first + i * stride))` for every `i`, the sample
    /// type and the density's source decided once for the line.
    #[inline(always)]
    fn each_density<N: Num>(
        &self,
        first: usize,
        stride: usize,
        acc: &mut [N],
        sat: &mut u32,
        put: impl Fn(&mut N, N, &mut u32) + Copy,
    ) {
        // A table's load is cheaper than the window's division on every
        // line: 4 instructions a sample against 11 where the line is
        // contiguous (the MNI head from above: 1.17x at two threads).
        if let Some(t) = self.table::<N>() {
            // A table of the type's full length reads without an index test,
            // and its entries are densities (`Volume::with_densities`
            // checked every one against the window's).
            let full8 = t.get(..256).and_then(|t| <&[f32; 256]>::try_from(t).ok());
            let full16 = t
                .get(..65536)
                .and_then(|t| <&[f32; 65536]>::try_from(t).ok());
            match (self.samples, full8, full16) {
                (Samples::U8(s), Some(t), _) => {
                    return line(s, (first, stride), acc, sat, put, |v, _| {
                        N::from_unit(t[v as usize])
                    })
                }
                (Samples::U16(s), _, Some(t)) => {
                    return line(s, (first, stride), acc, sat, put, |v, _| {
                        N::from_unit(t[v as usize])
                    })
                }
                _ => {}
            }
        }
        let win = |v: f32, sat: &mut u32| N::from_f32(self.window_f32(v), sat);
        let at = (first, stride);
        match self.samples {
            Samples::U8(s) if self.windowed() => {
                line(s, at, acc, sat, put, |v, sat| win(v.into(), sat))
            }
            Samples::U16(s) if self.windowed() => {
                line(s, at, acc, sat, put, |v, sat| win(v.into(), sat))
            }
            Samples::U8(s) => line(s, at, acc, sat, put, |v, _| N::from_unorm8(v)),
            Samples::U16(s) => line(s, at, acc, sat, put, |v, _| N::from_unorm16(v)),
            Samples::F32(s) => line(s, at, acc, sat, put, win),
        }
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

/// `put(acc[i], density(s[first + i * stride]))` (a density of 0 past the
/// end).
#[inline(always)]
fn line<N: Num, T: Copy>(
    s: &[T],
    (first, stride): (usize, usize),
    acc: &mut [N],
    sat: &mut u32,
    put: impl Fn(&mut N, N, &mut u32),
    density: impl Fn(T, &mut u32) -> N,
) {
    let step = match core::num::NonZeroUsize::new(stride) {
        Some(step) if !cfg!(target_os = "none") => step,
        // A zero stride, and bare metal, where flash is the budget: the
        // loop that tests every index (the same sums).
        _ => {
            for (i, a) in acc.iter_mut().enumerate() {
                let d = s
                    .get(first + i * stride)
                    .map_or(N::ZERO, |&v| density(v, sat));
                put(a, d, sat);
            }
            return;
        }
    };
    // The samples within the volume first, then the zeros past its end.
    let within = s.get(first..).unwrap_or(&[]);
    // (Without a division where the whole line lies inside, as the lines
    // of a reconstruction do: an integer division takes tens of cycles,
    // a short line a few per sample.)
    let n = match acc.len().checked_sub(1).map(|k| k.checked_mul(step.get())) {
        Some(Some(last)) if last < within.len() => acc.len(),
        _ => within.len().div_ceil(step.get()).min(acc.len()),
    };
    let (head, tail) = acc.split_at_mut(n);
    // Eight samples a step, one index test for the eight (their last
    // index, 8k + 7 steps, is below n steps: inside), then one at a time:
    // the loop's own instructions once per eight samples.
    let s = step.get();
    let (mut done, mut at) = (0, 0);
    for q in head.chunks_exact_mut(8) {
        let Some(v) = within.get(at..).and_then(|w| w.get(..=7 * s)) else {
            break;
        };
        for (k, o) in q.iter_mut().enumerate() {
            put(o, density(v[k * s], sat), sat);
        }
        (done, at) = (done + 8, at + 8 * s);
    }
    for (i, a) in head
        .get_mut(done..)
        .unwrap_or_default()
        .iter_mut()
        .enumerate()
    {
        let Some(&v) = within.get(at + i * s) else {
            break;
        };
        put(a, density(v, sat), sat);
    }
    tail.iter_mut().for_each(|a| put(a, N::ZERO, sat));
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

    /// A line by steps equals the loop that tests every index: the reads
    /// past the end add zero (`0 * w`, which is NaN for an infinite
    /// weight), for any start, stride (zero too) and length.
    #[test]
    fn lines_read_like_the_indexed_loop() {
        use crate::num::Q16;
        fn indexed<N: Num>(s: &[u8], first: usize, stride: usize, w: N, acc: &mut [N]) {
            for (i, a) in acc.iter_mut().enumerate() {
                let d = s
                    .get(first + i * stride)
                    .map_or(N::ZERO, |&v| N::from_unorm8(v));
                *a = a.mul_add(d, w, &mut 0);
            }
        }
        fn case<N: Num>(bits: &mut impl Iterator<Item = u32>, w: N) {
            let mut next = |m: u32| bits.next().unwrap_or(0) % m;
            let mut all = [0u8; 300];
            all.iter_mut().for_each(|v| *v = next(256) as u8);
            let samples = &all[..1 + next(300) as usize];
            let (first, stride, len) = (next(320) as usize, next(9) as usize, next(80) as usize);
            let mut a = [N::ZERO; 80];
            for (i, v) in a.iter_mut().enumerate() {
                *v = N::from_f32(i as f32 * 0.01, &mut 0);
            }
            let mut b = a;
            indexed(samples, first, stride, w, &mut a[..len]);
            let add = |a: &mut N, d: N, sat: &mut u32| *a = a.mul_add(d, w, sat);
            line(
                samples,
                (first, stride),
                &mut b[..len],
                &mut 0,
                add,
                |v, _| N::from_unorm8(v),
            );
            #[allow(clippy::eq_op)] // NaN is the one value unequal to itself
            let same = a.iter().zip(&b).all(|(x, y)| x == y || (x != x && y != y));
            assert!(same, "{} first {first} stride {stride} len {len}", N::NAME);
        }
        let mut bits = crate::testing::xorshift(0x1234_5679);
        for k in 0..3000 {
            case::<f32>(&mut bits, [0.75, f32::INFINITY, -2.5][k % 3]);
            case::<Q16>(&mut bits, Q16::from_f32(0.75, &mut 0));
        }
    }

    /// Reading through the density table gives every reader's values bit
    /// for bit, for every numeric type, with and without a window (fails
    /// when an entry is off by one unit: checked).
    #[test]
    fn density_tables_read_the_same_values() {
        use crate::num::{Fast32, Q16};
        fn same<N: Num>(plain: Volume, table: &[f32]) {
            let fast = plain.with_densities(table).unwrap();
            let w = N::from_f32(0.75, &mut 0);
            for first in (0..plain.dims()[0]).step_by(256) {
                let (mut a, mut b) = ([N::ZERO; 256], [N::ZERO; 256]);
                // Contiguous and strided lines read through the table: the
                // chunk's first half contiguously, its odd samples strided
                // (all within the chunk).
                plain.add_line(first, 1, w, &mut a[..128], &mut 0);
                fast.add_line(first, 1, w, &mut b[..128], &mut 0);
                plain.add_line(first + 1, 2, w, &mut a[128..], &mut 0);
                fast.add_line(first + 1, 2, w, &mut b[128..], &mut 0);
                for (i, (a, b)) in a.iter().zip(&b).enumerate() {
                    let (x, y) = (
                        plain.density_at::<N>(first + i, &mut 0),
                        fast.density_at(first + i, &mut 0),
                    );
                    assert!(x == y && a == b, "{} sample {}", N::NAME, first + i);
                }
                // A weight of one into cleared samples: `set_line` writes
                // what `add_line` adds, bit for bit (past the end too).
                for (vol, step) in [(plain, 1), (plain, 2), (fast, 1), (fast, 3)] {
                    let (mut c, mut d) = ([N::ZERO; 128], [N::ZERO; 128]);
                    vol.add_line(first, step, N::ONE, &mut c, &mut 0);
                    vol.set_line(first, step, &mut d, &mut 0);
                    let bits = |v: &N| v.to_f32().to_bits();
                    let same = c.iter().zip(&d).all(|(x, y)| bits(x) == bits(y));
                    assert!(same, "{} first {first} step {step}", N::NAME);
                }
            }
        }
        fn all(plain: Volume) {
            let mut table = [0f32; 1 << 16];
            let table = &mut table[..plain.densities_len()];
            plain.fill_densities(table).unwrap();
            same::<f32>(plain, table);
            same::<f64>(plain, table);
            same::<Q16>(plain, table);
            same::<Fast32>(plain, table);
        }
        static WORDS: [u16; 1 << 16] = {
            let mut a = [0; 1 << 16];
            let mut i = 0;
            while i < a.len() {
                a[i] = i as u16;
                i += 1;
            }
            a
        };
        let bytes: [u8; 256] = core::array::from_fn(|i| i as u8);
        let v8 = Volume::new(Samples::U8(&bytes), [256, 1, 1]).unwrap();
        let v16 = Volume::new(Samples::U16(&WORDS), [1 << 16, 1, 1]).unwrap();
        all(v8);
        all(v16);
        #[cfg(feature = "integer-window")]
        {
            all(v8.with_window(17.0, 203.5).unwrap());
            all(v16.with_window(-3.0, 1021.0).unwrap());
        }
        // A table of another window, a short one, and a window set after
        // the table.
        let mut table = [0f32; 256];
        v8.fill_densities(&mut table).unwrap();
        table[77] = f32::from_bits(table[77].to_bits() + 1);
        assert_eq!(
            v8.with_densities(&table).unwrap_err(),
            Error::Mismatch(Mismatch::DensitiesAndVolume)
        );
        assert!(matches!(
            v8.with_densities(&table[..255]).unwrap_err(),
            Error::BufferTooSmall {
                needed: 256,
                got: 255,
                ..
            }
        ));
        v8.fill_densities(&mut table).unwrap();
        #[cfg(feature = "integer-window")]
        assert!(v8
            .with_densities(&table)
            .unwrap()
            .with_window(0.0, 100.0)
            .unwrap()
            .table
            .is_none());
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
