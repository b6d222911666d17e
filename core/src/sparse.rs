//! A compressed wavelet volume as bytes, read in place (e.g. from flash):
//! no copy, no heap.
//!
//! Layout (all integers little-endian):
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | magic `HWV1` |
//! | 4 | 12 | `nx`, `ny`, `nz` (u32 each) |
//! | 16 | 1 | wavelet: 0 Haar, 1 Daubechies-4, 2/3/4 B-spline m = 2/3/4 |
//! | 17 | 1 | levels |
//! | 18 | 2 | reserved, 0 |
//! | 20 | 4 | `count`, the number of stored coefficients (u32) |
//! | 24 | 8 × count | entries: Mallat index (u32, strictly ascending, `x + nx (y + ny z)`) and value (f32) |
//!
//! Coefficients that are not stored are zero.

use crate::error::{check_len, Buffer, Error};
use crate::num::Num;
use crate::volume::sample_count;
use crate::wavelet::Wavelet;

const MAGIC: &[u8; 4] = b"HWV1";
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
    if n > u32::MAX as usize || dims.iter().any(|&d| d > u32::MAX as usize) || levels > 255 {
        return Err(Error::TooLarge);
    }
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
    for (i, v) in coeffs[..n].iter().enumerate() {
        if *v != N::ZERO {
            out[at..at + 4].copy_from_slice(&(i as u32).to_le_bytes());
            out[at + 4..at + 8].copy_from_slice(&v.to_f32().to_le_bytes());
            at += ENTRY;
        }
    }
    Ok(len)
}

/// A parsed compressed volume borrowing its bytes.
#[derive(Clone, Copy, Debug)]
pub struct Sparse<'a> {
    bytes: &'a [u8],
    dims: [usize; 3],
    wavelet: Wavelet,
    levels: u32,
    count: usize,
}

impl<'a> Sparse<'a> {
    /// Checks the header, the size and that indices ascend within the
    /// volume; afterwards every access is in bounds.
    pub fn parse(bytes: &'a [u8]) -> Result<Self, Error> {
        if bytes.len() < HEADER {
            return Err(Error::BadFormat("shorter than the 24-byte header"));
        }
        if &bytes[..4] != MAGIC {
            return Err(Error::BadFormat("not a HWV1 compressed volume (magic)"));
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
        if levels == 0
            || dims
                .iter()
                .any(|&d| levels >= usize::BITS || d % (1 << levels) != 0)
        {
            return Err(Error::BadFormat("levels do not divide the dimensions"));
        }
        let count = u32_at(bytes, 20) as usize;
        let body = count.checked_mul(ENTRY).ok_or(Error::TooLarge)?;
        if bytes.len() - HEADER < body {
            return Err(Error::BadFormat(
                "truncated: fewer entries than the header says",
            ));
        }
        let s = Sparse {
            bytes,
            dims,
            wavelet,
            levels,
            count,
        };
        let mut prev: Option<usize> = None;
        for k in 0..count {
            let i = s.index(k);
            if i >= n || prev.is_some_and(|p| p >= i) {
                return Err(Error::BadFormat(
                    "indices must ascend strictly within the volume",
                ));
            }
            if !s.value(k).is_finite() {
                return Err(Error::BadFormat("a coefficient is not finite"));
            }
            prev = Some(i);
        }
        Ok(s)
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
    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    fn index(&self, k: usize) -> usize {
        u32_at(self.bytes, HEADER + ENTRY * k) as usize
    }
    fn value(&self, k: usize) -> f32 {
        f32::from_bits(u32_at(self.bytes, HEADER + ENTRY * k + 4))
    }

    /// The stored `(Mallat index, value)` pairs, ascending.
    pub fn entries(&self) -> impl Iterator<Item = (usize, f32)> + '_ {
        (0..self.count).map(|k| (self.index(k), self.value(k)))
    }

    /// The coefficient at Mallat index `i` (binary search; 0 if not stored).
    pub fn get(&self, i: usize) -> f32 {
        let (mut lo, mut hi) = (0, self.count);
        while lo < hi {
            let mid = (lo + hi) / 2;
            match self.index(mid).cmp(&i) {
                core::cmp::Ordering::Less => lo = mid + 1,
                core::cmp::Ordering::Greater => hi = mid,
                core::cmp::Ordering::Equal => return self.value(mid),
            }
        }
        0.0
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
