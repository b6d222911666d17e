//! A compressed wavelet volume as bytes, read in place (e.g. from flash):
//! no copy, no heap.
//!
//! Layout (all integers little-endian):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | magic `HWV2` |
//! | 4 | 12 | `nx`, `ny`, `nz` (u32 each) |
//! | 16 | 1 | wavelet: 0 Haar, 1 Daubechies-4, 2/3/4 B-spline m = 2/3/4 |
//! | 17 | 1 | levels |
//! | 18 | 2 | reserved, 0 |
//! | 20 | 4 | `count`, the number of stored coefficients (u32) |
//! | 24 | 8 × count | entries: Mallat index (u32, `x + nx (y + ny z)`) and value (f32) |
//!
//! Entries are sorted by **band**, then by Mallat index, strictly ascending.
//! Band 0 is the approximation block `[0, n/2^L)³`; band `1 + g` holds the
//! detail coefficients of level `g` (0 = coarsest, block side
//! `s_g = n / 2^(L-g)`). Within a band the index order is (z, y, x), so
//! the coefficients a renderer needs for one slice — a few z rows of each
//! band — are found by binary search, wherever the bytes live.
//! Coefficients that are not stored are zero.

use crate::error::sample_count;
use crate::error::{check_len, Buffer, Error, Mismatch, Parameter};
use crate::input::Bricks;
use crate::num::Num;
use crate::wavelet::coarse::Coarse;
use crate::wavelet::compress::MAX_LEVELS;
use crate::wavelet::order::Order;
use crate::wavelet::Wavelet;

const MAGIC: &[u8; 4] = b"HWV2";
const HEADER: usize = 24;
const ENTRY: usize = 8;

fn wavelet_id(w: Wavelet) -> u8 {
    match w {
        Wavelet::Haar => 0,
        Wavelet::Daub4 => 1,
        Wavelet::BSpline2 => 2,
        Wavelet::BSpline3 => 3,
        Wavelet::BSpline4 => 4,
    }
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

/// The `(x, y, z)` Mallat coordinates of index `i` in a `dims` volume.
#[inline(always)]
pub(crate) fn coords(i: usize, dims: [usize; 3]) -> [usize; 3] {
    let plane = dims[0] * dims[1];
    [i % dims[0], (i / dims[0]) % dims[1], i / plane]
}

/// The band of Mallat coordinates `c` (see the module docs); `dims` must
/// be divisible by `2^levels`.
#[inline(always)]
pub(crate) fn band_of(c: [usize; 3], dims: [usize; 3], levels: u32) -> usize {
    let mut band = 0;
    for a in 0..3 {
        let q = c[a] / (dims[a] >> levels).max(1);
        if q > 0 {
            band = band.max(1 + (usize::BITS - 1 - q.leading_zeros()) as usize);
        }
    }
    band
}

/// Checks a decomposition's shape: `1..=MAX_LEVELS` levels dividing every
/// dimension.
pub(crate) fn check_levels(dims: [usize; 3], levels: u32) -> Result<(), Error> {
    if levels == 0 || levels as usize > MAX_LEVELS {
        return Err(Error::OutOfRange(Parameter::WaveletLevels));
    }
    if dims.iter().any(|&d| !d.is_multiple_of(1 << levels)) {
        return Err(Error::Unsupported(
            "wavelet volumes need every dimension divisible by 2^levels",
        ));
    }
    Ok(())
}

/// Bytes needed to encode `coeffs` (its non-zero values).
pub fn encoded_len<N: Num>(coeffs: &[N]) -> usize {
    HEADER + ENTRY * coeffs.iter().filter(|v| **v != N::ZERO).count()
}

/// Writes the non-zero `coeffs` (Mallat layout of a `dims` volume) into
/// `out`; returns the bytes written.
pub fn encode<N: Num>(
    coeffs: &[N],
    dims: [usize; 3],
    wavelet: Wavelet,
    levels: u32,
    out: &mut [u8],
) -> Result<usize, Error> {
    let n = sample_count(dims)?;
    if n > u32::MAX as usize || dims.iter().any(|&d| d > u32::MAX as usize) {
        return Err(Error::TooLarge);
    }
    check_levels(dims, levels)?;
    check_len(Buffer::Samples, n, coeffs.len())?;
    let len = encoded_len(&coeffs[..n]);
    check_len(Buffer::Work, len, out.len())?;
    out[..4].copy_from_slice(MAGIC);
    for (a, d) in dims.iter().enumerate() {
        out[4 + 4 * a..8 + 4 * a].copy_from_slice(&(*d as u32).to_le_bytes());
    }
    out[16] = wavelet_id(wavelet);
    out[17] = levels as u8;
    out[18] = 0;
    out[19] = 0;
    out[20..24].copy_from_slice(&(((len - HEADER) / ENTRY) as u32).to_le_bytes());
    let mut at = HEADER;
    for band in 0..=levels as usize {
        for (i, v) in coeffs[..n].iter().enumerate() {
            if *v != N::ZERO && band_of(coords(i, dims), dims, levels) == band {
                out[at..at + 4].copy_from_slice(&(i as u32).to_le_bytes());
                out[at + 4..at + 8].copy_from_slice(&v.to_f32().to_le_bytes());
                at += ENTRY;
            }
        }
    }
    Ok(len)
}

/// Inclusive ranges of Mallat coordinates along one axis, ascending and
/// disjoint (at most four: two type bits, each possibly wrapping).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Spans {
    pub r: [(usize, usize); 4],
    pub n: usize,
}

impl Spans {
    /// Appends `(lo, hi)` (callers add them in ascending order), merged
    /// with the previous span when they touch.
    pub fn push(&mut self, lo: usize, hi: usize) {
        if lo > hi {
            return;
        }
        if self.n > 0 && self.r[self.n - 1].1 + 1 >= lo {
            let last = &mut self.r[self.n - 1];
            last.1 = last.1.max(hi);
        } else if self.n < 4 {
            self.r[self.n] = (lo, hi);
            self.n += 1;
        }
    }
    /// Adds the positions `w0..=w1` (unwrapped) of a block of side `s`,
    /// reduced modulo `s`, offset by `base`.
    pub fn push_window(&mut self, w0: i64, w1: i64, s: usize, base: usize) {
        if w1 < w0 || s == 0 {
            return;
        }
        if w1 - w0 + 1 >= s as i64 {
            self.push(base, base + s - 1);
            return;
        }
        let (a, b) = (
            w0.rem_euclid(s as i64) as usize,
            w1.rem_euclid(s as i64) as usize,
        );
        if a <= b {
            self.push(base + a, base + b);
        } else {
            self.push(base, base + b);
            self.push(base + a, base + s - 1);
        }
    }
    fn covers(&self, extent: usize) -> bool {
        self.n == 1 && self.r[0] == (0, extent - 1)
    }
    fn count(&self) -> usize {
        self.r[..self.n].iter().map(|(a, b)| b - a + 1).sum()
    }
    /// The spans, ascending.
    #[inline(always)]
    pub fn ranges(&self) -> &[(usize, usize)] {
        &self.r[..self.n.min(4)]
    }
    #[inline(always)]
    pub fn contains(&self, v: usize) -> bool {
        self.ranges().iter().any(|&(a, b)| a <= v && v <= b)
    }
}

/// Where a [`Sparse`]'s bytes are, and its dimensions: what the caches made
/// from it are checked against before they are attached.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Origin {
    bytes: (usize, usize),
    pub dims: [usize; 3],
}

/// A parsed compressed volume borrowing its bytes.
#[derive(Clone, Copy, Debug)]
pub struct Sparse<'a> {
    bytes: &'a [u8],
    dims: [usize; 3],
    wavelet: Wavelet,
    levels: u32,
    count: usize,
    /// First entry of every band (`bands[levels + 1] == count`).
    bands: [usize; MAX_LEVELS + 2],
    /// The entries sorted for planes across one axis, if attached (not
    /// even the field in a core built without `wavelet-cache`: a bigger
    /// struct cost the firmware 1.6 KB of flash).
    #[cfg(feature = "wavelet-cache")]
    order: Option<Order<'a>>,
    /// A coarse grid synthesised for planes across one axis, if attached.
    #[cfg(feature = "wavelet-cache")]
    coarse: Option<Coarse<'a>>,
    /// The density range of the reconstruction in bricks, if attached.
    #[cfg(feature = "wavelet-cache")]
    bricks: Option<Bricks<'a>>,
}

impl<'a> Sparse<'a> {
    /// Checks the header, the size, that every coefficient is finite and
    /// that entries ascend by (band, index) within the volume; afterwards
    /// every access is in bounds.
    ///
    /// ```
    /// use hisplat_core::sparse::{encode, encoded_len, Sparse};
    /// use hisplat_core::wavelet::Wavelet;
    /// let mut coeffs = [0f32; 4 * 4 * 4];
    /// coeffs[0] = 1.5; // the approximation
    /// coeffs[9] = -0.25; // a detail
    /// let mut bytes = vec![0u8; encoded_len(&coeffs)];
    /// let n = encode(&coeffs, [4, 4, 4], Wavelet::Haar, 2, &mut bytes)?;
    /// let s = Sparse::parse(&bytes[..n])?; // in place: no copy
    /// assert_eq!((s.dims(), s.len()), ([4, 4, 4], 2));
    /// let mut back = [0f32; 64];
    /// s.decode_into(&mut back, &mut 0)?;
    /// assert_eq!(back, coeffs);
    /// assert!(Sparse::parse(&bytes[..n - 1]).is_err()); // truncated
    /// # Ok::<(), hisplat_core::Error>(())
    /// ```
    pub fn parse(bytes: &'a [u8]) -> Result<Self, Error> {
        if bytes.len() < HEADER {
            return Err(Error::BadFormat("shorter than the 24-byte header"));
        }
        if &bytes[..4] != MAGIC {
            return Err(Error::BadFormat("not a HWV2 compressed volume (magic)"));
        }
        let dims = [u32_at(bytes, 4), u32_at(bytes, 8), u32_at(bytes, 12)].map(|v| v as usize);
        let n = sample_count(dims)?;
        let wavelet = match bytes[16] {
            0 => Wavelet::Haar,
            1 => Wavelet::Daub4,
            2 => Wavelet::BSpline2,
            3 => Wavelet::BSpline3,
            4 => Wavelet::BSpline4,
            _ => return Err(Error::BadFormat("unknown wavelet id")),
        };
        let levels = bytes[17] as u32;
        if check_levels(dims, levels).is_err() {
            return Err(Error::BadFormat("levels do not divide the dimensions"));
        }
        let count = u32_at(bytes, 20) as usize;
        let body = count.checked_mul(ENTRY).ok_or(Error::TooLarge)?;
        if bytes.len() - HEADER < body {
            return Err(Error::BadFormat(
                "truncated: fewer entries than the header says",
            ));
        }
        let mut s = Sparse {
            bytes,
            dims,
            wavelet,
            levels,
            count,
            bands: [count; MAX_LEVELS + 2],
            #[cfg(feature = "wavelet-cache")]
            order: None,
            #[cfg(feature = "wavelet-cache")]
            coarse: None,
            #[cfg(feature = "wavelet-cache")]
            bricks: None,
        };
        let mut prev: Option<(usize, usize)> = None;
        for k in 0..count {
            let i = s.index(k);
            if i >= n {
                return Err(Error::BadFormat("an index lies outside the volume"));
            }
            let key = (band_of(coords(i, dims), dims, levels), i);
            if prev.is_some_and(|p| p >= key) {
                return Err(Error::BadFormat(
                    "entries must ascend strictly by band, then index",
                ));
            }
            if !s.value(k).is_finite() {
                return Err(Error::BadFormat("a coefficient is not finite"));
            }
            let first = prev.map_or(0, |p| p.0 + 1);
            for b in first..=key.0 {
                s.bands[b] = k;
            }
            prev = Some(key);
        }
        let after = prev.map_or(0, |p| p.0 + 1);
        for b in s.bands.iter_mut().skip(after) {
            *b = count;
        }
        Ok(s)
    }

    /// These coefficients with `order` attached (in place of any earlier
    /// one): planes across its axis then find their coefficients in it (the same values, added in the
    /// same order: the same bytes). Refused unless it was built from these
    /// very bytes.
    #[cfg(feature = "wavelet-cache")]
    pub fn with_order(mut self, order: Order<'a>) -> Result<Self, Error> {
        self.check_origin(order.origin())?;
        self.order = Some(order);
        Ok(self)
    }

    /// These coefficients with the coarse grid `coarse` attached (in place
    /// of any earlier one): planes
    /// across its axis then read its slices instead of the bands it
    /// synthesises (the same reconstruction, rounded otherwise). Refused
    /// unless it was synthesised from these very bytes.
    #[cfg(feature = "wavelet-cache")]
    pub fn with_coarse(mut self, coarse: Coarse<'a>) -> Result<Self, Error> {
        self.check_origin(coarse.origin())?;
        self.coarse = Some(coarse);
        Ok(self)
    }

    /// These coefficients with a brick summary of what they reconstruct
    /// attached: frames then skip the bricks their transfer function makes
    /// transparent, as over samples. The summary must bound the
    /// reconstruction over the rendered box as wavelet splatting computes
    /// it — each brick's range over its voxels and [`crate::REACH`]
    /// around, read periodically (the pad and the wrap are what the kernels
    /// see there), widened by the rounding of the synthesis; a frame checks
    /// only that its dimensions are the box's, and uses it only when it
    /// renders every level (no level of detail dropped, no single band).
    #[cfg(feature = "wavelet-cache")]
    pub fn with_bricks(mut self, bricks: Bricks<'a>) -> Self {
        self.bricks = Some(bricks);
        self
    }

    /// The attached brick summary, if any.
    pub fn bricks(&self) -> Option<Bricks<'a>> {
        #[cfg(feature = "wavelet-cache")]
        return self.bricks;
        #[cfg(not(feature = "wavelet-cache"))]
        return None;
    }

    /// The attached coarse grid for planes across `axis`, if any.
    pub fn coarse(&self, axis: usize) -> Option<Coarse<'a>> {
        #[cfg(feature = "wavelet-cache")]
        return self.coarse.filter(|c| c.axis() == axis);
        #[cfg(not(feature = "wavelet-cache"))]
        return None.filter(|_: &Coarse| axis < 3);
    }

    /// The attached order for planes across `axis`, if any.
    pub fn order(&self, axis: usize) -> Option<Order<'a>> {
        #[cfg(feature = "wavelet-cache")]
        return self.order.filter(|o| o.axis() == axis);
        #[cfg(not(feature = "wavelet-cache"))]
        return None.filter(|_: &Order| axis < 3);
    }

    /// Which bytes these are (what an [`Order`] or a [`Coarse`] grid
    /// records of the coefficients it was made from).
    pub(crate) fn origin(&self) -> Origin {
        Origin {
            bytes: (self.bytes.as_ptr() as usize, self.bytes.len()),
            dims: self.dims,
        }
    }

    /// Whether something made from `origin` was made from these bytes.
    #[cfg_attr(not(feature = "wavelet-cache"), allow(dead_code))]
    fn check_origin(&self, origin: Origin) -> Result<(), Error> {
        if origin == self.origin() {
            Ok(())
        } else {
            Err(Error::Mismatch(Mismatch::OrderAndCoefficients))
        }
    }

    /// Volume dimensions.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }
    /// The wavelet family.
    pub fn wavelet(&self) -> Wavelet {
        self.wavelet
    }
    /// Decomposition levels.
    pub fn levels(&self) -> u32 {
        self.levels
    }
    /// Stored coefficients.
    pub fn len(&self) -> usize {
        self.count
    }
    /// Where the entries end in the bytes (what follows is not read).
    pub fn entries_end(&self) -> usize {
        HEADER + ENTRY * self.count
    }
    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }
    /// Stored coefficients of `band` (0 approximation, `1 + g` level `g`).
    pub fn band_len(&self, band: usize) -> usize {
        self.band_range(band).len()
    }

    fn index(&self, k: usize) -> usize {
        u32_at(self.bytes, HEADER + ENTRY * k) as usize
    }
    fn value(&self, k: usize) -> f32 {
        f32::from_bits(u32_at(self.bytes, HEADER + ENTRY * k + 4))
    }
    fn band_range(&self, band: usize) -> core::ops::Range<usize> {
        if band > self.levels as usize {
            return 0..0;
        }
        self.bands[band]..self.bands[band + 1]
    }

    /// The stored `(Mallat index, value)` pairs in file order.
    pub fn entries(&self) -> impl Iterator<Item = (usize, f32)> + '_ {
        (0..self.count).map(|k| (self.index(k), self.value(k)))
    }

    /// First entry of `band` whose index is at least `i`.
    fn seek(&self, band: usize, i: usize) -> usize {
        let r = self.band_range(band);
        let (mut lo, mut hi) = (r.start, r.end);
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if self.index(mid) < i {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// The coefficient at Mallat index `i` (binary search within its band;
    /// 0 if not stored).
    pub fn get(&self, i: usize) -> f32 {
        if i >= self.dims.iter().product() {
            return 0.0;
        }
        let band = band_of(coords(i, self.dims), self.dims, self.levels);
        self.get_in(band, i)
    }

    /// [`Sparse::get`] with the band known.
    pub(crate) fn get_in(&self, band: usize, i: usize) -> f32 {
        let k = self.seek(band, i);
        if k < self.band_range(band).end && self.index(k) == i {
            self.value(k)
        } else {
            0.0
        }
    }

    /// Calls `f(coords, value)` for every stored coefficient of `band`
    /// whose Mallat coordinates lie in `spans` (per axis, each within the
    /// band's extent), in ascending index order: per z span the band's
    /// stretch of entries in those rows (two binary searches), scanned and
    /// filtered, or searched row by row where the x and y spans leave few
    /// rows.
    pub(crate) fn for_each_in(
        &self,
        band: usize,
        spans: &[Spans; 3],
        mut f: impl FnMut([usize; 3], f32),
    ) {
        let range = self.band_range(band);
        if range.is_empty() || spans.iter().any(|s| s.n == 0) {
            return;
        }
        let [nx, ny, _] = self.dims;
        let extent: [usize; 3] = core::array::from_fn(|a| {
            let s0 = self.dims[a] >> self.levels;
            if band == 0 {
                s0
            } else {
                s0 << band
            }
        });
        let full = [0, 1].map(|a| spans[a].covers(extent[a]));
        let log = (usize::BITS - range.len().leading_zeros()) as usize;
        let end = range.end;
        let at = |x: usize, y: usize, z: usize| x + nx * (y + ny * z);
        // Every entry with an index in `lo..=hi`, filtered by the x and y
        // spans, in ascending order.
        let mut run = |lo: usize, hi: usize| {
            let mut k = self.seek(band, lo);
            while k < end {
                let i = self.index(k);
                if i > hi {
                    break;
                }
                let c = coords(i, self.dims);
                if spans[0].contains(c[0]) && spans[1].contains(c[1]) {
                    f(c, self.value(k));
                }
                k += 1;
            }
        };
        for &(z0, z1) in &spans[2].r[..spans[2].n] {
            // The band's entries in these z rows are one stretch of the
            // file: scan it, unless the x and y spans leave so few rows
            // that searching each is cheaper.
            let (lo, hi) = (at(0, 0, z0), at(nx - 1, ny - 1, z1));
            let stretch = self.seek(band, hi + 1) - self.seek(band, lo);
            let rows = (z1 - z0 + 1).saturating_mul(match full {
                [true, true] => 0,
                [true, false] => spans[1].n,
                _ => spans[1].count().saturating_mul(spans[0].n),
            });
            if full == [true, true] || rows.saturating_mul(log + 2) >= stretch {
                run(lo, hi);
                continue;
            }
            for z in z0..=z1 {
                for &(y0, y1) in &spans[1].r[..spans[1].n] {
                    if full[0] {
                        run(at(0, y0, z), at(nx - 1, y1, z));
                        continue;
                    }
                    for y in y0..=y1 {
                        for &(x0, x1) in &spans[0].r[..spans[0].n] {
                            run(at(x0, y, z), at(x1, y, z));
                        }
                    }
                }
            }
        }
    }

    /// Writes the dense Mallat-layout coefficients into `out`.
    pub fn decode_into<N: Num>(&self, out: &mut [N], sat: &mut u32) -> Result<(), Error> {
        let n = self.dims.iter().product();
        check_len(Buffer::Samples, n, out.len())?;
        out[..n].fill(N::ZERO);
        for (i, v) in self.entries() {
            out[i] = N::from_f32(v, sat);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_in_place_reads() {
        let mut c = [0f32; 64];
        c[0] = 1.5;
        c[9] = -0.25;
        c[63] = 3.0;
        let mut bytes = [0u8; 64];
        let n = encode(&c, [4; 3], Wavelet::BSpline3, 2, &mut bytes).unwrap();
        assert_eq!(n, 24 + 3 * 8);
        let s = Sparse::parse(&bytes[..n]).unwrap();
        assert_eq!(
            (s.dims(), s.levels(), s.wavelet(), s.len()),
            ([4; 3], 2, Wavelet::BSpline3, 3)
        );
        assert_eq!(s.get(9), -0.25);
        assert_eq!(s.get(10), 0.0);
        let mut back = [9f32; 64];
        s.decode_into(&mut back, &mut 0).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn malformed_bytes_are_refused() {
        let mut c = [0f32; 64];
        c[5] = 1.0;
        c[7] = 2.0;
        let mut b = [0u8; 64];
        let n = encode(&c, [4; 3], Wavelet::Haar, 2, &mut b).unwrap();
        assert!(Sparse::parse(&b[..10]).is_err(), "short header");
        assert!(Sparse::parse(&b[..n - 1]).is_err(), "truncated");
        let mut bad = b;
        bad[0] = b'X';
        assert!(Sparse::parse(&bad[..n]).is_err(), "magic");
        let mut bad = b;
        bad[16] = 9;
        assert!(Sparse::parse(&bad[..n]).is_err(), "wavelet id");
        let mut bad = b;
        bad[17] = 3;
        assert!(Sparse::parse(&bad[..n]).is_err(), "levels");
        let mut bad = b;
        bad[24..28].copy_from_slice(&7u32.to_le_bytes());
        assert!(Sparse::parse(&bad[..n]).is_err(), "not ascending");
        let mut bad = b;
        bad[20..24].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(Sparse::parse(&bad[..n]).is_err(), "count overflow");
        assert!(
            encode(&c, [4; 3], Wavelet::Haar, 2, &mut b[..20]).is_err(),
            "small output"
        );
    }
}
