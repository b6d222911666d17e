//! The coefficients of a compressed volume sorted for planes across one
//! axis, in the caller's buffers.
//!
//! The file keeps each band in (z, y, x) order, so the coefficients one
//! plane across z reads are a few stretches of it; across x or y they are
//! scattered through the whole band, and finding them costs a scan or a
//! search per row on every plane (92 % of a lateral frame of the MNI
//! head). An [`Order`] sorts every band by the coordinate along the
//! slicing axis once (a stable counting sort: two passes over the
//! entries), then by row and column — the file's order already — so a
//! plane's coefficients are runs of consecutive entries, one per slicing
//! coordinate in reach, each sorted by row for a tile's rows.

use crate::error::{check_len, Buffer, Error};
use crate::plan::Axes;
use crate::wavelet::sparse::{band_of, coords, Origin, Sparse};

/// One stored coefficient as an [`Order`] keeps it: its Mallat coordinates
/// along the sheet's column and row axes (the two axes that are not the
/// slicing axis, in ascending order), and its value.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Entry {
    pub(crate) col: u32,
    pub(crate) row: u32,
    pub(crate) value: f32,
}

/// A [`Sparse`]'s coefficients sorted for planes across `axis`: per band,
/// by the Mallat coordinate along `axis`, then by row and column.
#[derive(Clone, Copy, Debug)]
pub struct Order<'a> {
    axis: usize,
    /// The coefficients it was built from (a [`Sparse`] accepts only its
    /// own order).
    #[cfg_attr(not(feature = "wavelet-cache"), allow(dead_code))]
    origin: Origin,
    entries: &'a [Entry],
    /// Per band `b`, `dims[axis] + 1` bucket starts from `b (dims[axis] + 1)`.
    starts: &'a [u32],
}

impl<'a> Order<'a> {
    /// The elements an order of `coeffs` across `axis` needs: entries, and
    /// bucket starts.
    pub fn lens(coeffs: &Sparse, axis: usize) -> (usize, usize) {
        let d = coeffs.dims().get(axis).copied().unwrap_or(0);
        (
            coeffs.len(),
            (coeffs.levels() as usize + 1).saturating_mul(d.saturating_add(1)),
        )
    }

    /// Sorts `coeffs` for planes across `axis` (0 = x, 1 = y, 2 = z) into
    /// `entries` and `starts` (at least [`Order::lens`] elements each).
    ///
    /// ```
    /// use hisplat_core::order::{Entry, Order};
    /// use hisplat_core::sparse::{encode, encoded_len, Sparse};
    /// use hisplat_core::wavelet::Wavelet;
    /// let mut c = [0f32; 4 * 4 * 4];
    /// (c[1], c[4]) = (2.0, 3.0); // x = 1, and y = 1
    /// let mut bytes = vec![0u8; encoded_len(&c)];
    /// let n = encode(&c, [4; 3], Wavelet::Haar, 1, &mut bytes)?;
    /// let s = Sparse::parse(&bytes[..n])?;
    /// let (ne, ns) = Order::lens(&s, 0);
    /// let (mut e, mut st) = (vec![Entry::default(); ne], vec![0; ns]);
    /// let order = Order::build(&s, 0, &mut e, &mut st)?;
    /// assert_eq!(order.axis(), 0); // `s.with_order(order)` attaches it
    /// # Ok::<(), hisplat_core::Error>(())
    /// ```
    pub fn build(
        coeffs: &Sparse,
        axis: usize,
        entries: &'a mut [Entry],
        starts: &'a mut [u32],
    ) -> Result<Order<'a>, Error> {
        if axis > 2 {
            return Err(Error::Unsupported("an order's axis is 0, 1 or 2"));
        }
        let (ne, ns) = Order::lens(coeffs, axis);
        check_len(Buffer::Work, ne, entries.len())?;
        check_len(Buffer::Work, ns, starts.len())?;
        if ne > u32::MAX as usize {
            return Err(Error::TooLarge);
        }
        let (dims, levels) = (coeffs.dims(), coeffs.levels());
        let stride = dims[axis] + 1;
        let Axes { b: col, c: row, .. } = Axes::across(axis);
        let (entries, starts) = (&mut entries[..ne], &mut starts[..ns]);
        // Bucket of every entry: its band's, then its coordinate's.
        let bucket = |i: usize| {
            let c = coords(i, dims);
            (c, band_of(c, dims, levels) * stride + c[axis])
        };
        starts.fill(0);
        for (i, _) in coeffs.entries() {
            starts[bucket(i).1] += 1;
        }
        // Counts to starts (exclusive prefix sums); each bucket's start
        // then advances as it fills, ending at the next one's start.
        let mut sum = 0u32;
        for s in starts.iter_mut() {
            (*s, sum) = (sum, sum + *s);
        }
        for (i, value) in coeffs.entries() {
            let (c, b) = bucket(i);
            entries[starts[b] as usize] = Entry {
                col: c[col] as u32,
                row: c[row] as u32,
                value,
            };
            starts[b] += 1;
        }
        // Filled, every start is its successor's: shift them back.
        for b in (0..ns).rev() {
            starts[b] = if b == 0 { 0 } else { starts[b - 1] };
        }
        Ok(Order {
            axis,
            origin: coeffs.origin(),
            entries,
            starts,
        })
    }

    /// The slicing axis.
    pub fn axis(&self) -> usize {
        self.axis
    }

    /// The coefficients it was built from.
    // Attaching needs the `wavelet-cache` feature.
    #[cfg_attr(not(feature = "wavelet-cache"), allow(dead_code))]
    pub(crate) fn origin(&self) -> Origin {
        self.origin
    }

    /// The entries of `band` at Mallat coordinate `a` along the axis, by
    /// row then column (empty outside the volume).
    #[inline(always)]
    pub(crate) fn bucket(&self, band: usize, a: usize) -> &'a [Entry] {
        let n = self.origin.dims[self.axis];
        let stride = n + 1;
        if a >= n {
            return &[];
        }
        let at = band.saturating_mul(stride).saturating_add(a);
        match (self.starts.get(at), self.starts.get(at + 1)) {
            (Some(&s), Some(&e)) => self.entries.get(s as usize..e as usize).unwrap_or(&[]),
            _ => &[],
        }
    }
}
