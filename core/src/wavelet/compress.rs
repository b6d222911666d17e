//! Compression of Mallat-layout wavelet coefficients (thesis §5.2): drop
//! detail coefficients below a threshold, or greedily down to a retained
//! fraction, and bound the error of what was dropped.
//!
//! A coefficient's place in the layout says its depth `j` (1 = finest) and
//! type (one bit per axis: scaling or wavelet); its synthesis function is the
//! product of three 1D functions, so the largest value it can add to the
//! volume is `k_max = Π_axis max|basis_axis|`, measured by synthesising a unit
//! coefficient. The L∞ bound of the reconstruction error is
//! `Σ_dropped k_max |d|`. The approximation block is always kept.

use crate::error::{check_len, Buffer, Error, Parameter};
use crate::num::Num;
use crate::wavelet::{synthesize, Wavelet};

/// Deepest level supported (block sizes down to `n / 2^MAX_LEVELS`).
pub const MAX_LEVELS: usize = 16;

/// What a compression kept and what it may cost.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Compression {
    /// Coefficients kept (approximation included).
    pub kept: usize,
    /// All coefficients.
    pub total: usize,
    /// `Σ_dropped k_max |d|`: no sample of the reconstruction moves more.
    pub linf_bound: f64,
}

impl Compression {
    /// `kept / total`.
    pub fn retained(&self) -> f64 {
        self.kept as f64 / self.total.max(1) as f64
    }
}

/// Per axis and depth, the largest absolute sample of the 1D scaling and
/// wavelet functions (index `[axis][depth][kind]`, kind 0 scaling, 1
/// wavelet; depth 1..=levels).
#[derive(Clone, Copy, Debug)]
pub struct BasisMax {
    max: [[[f64; 2]; MAX_LEVELS + 1]; 3],
    dims: [usize; 3],
    levels: u32,
}

impl BasisMax {
    /// Measures the maxima by synthesising unit coefficients; `scratch`
    /// needs `2 * max(dims)` elements.
    pub fn new(
        w: Wavelet,
        dims: [usize; 3],
        levels: u32,
        scratch: &mut [f64],
    ) -> Result<Self, Error> {
        if levels == 0 || levels as usize > MAX_LEVELS {
            return Err(Error::OutOfRange(Parameter::WaveletLevels));
        }
        let longest = dims.iter().copied().max().unwrap_or(0);
        check_len(Buffer::Work, 2 * longest, scratch.len())?;
        let mut max = [[[0.0; 2]; MAX_LEVELS + 1]; 3];
        for a in 0..3 {
            let n = dims[a];
            if !n.is_multiple_of(1 << levels) {
                return Err(Error::Unsupported("sizes not divisible by 2^levels"));
            }
            for depth in 1..=levels {
                for kind in 0..2 {
                    let (buf, tmp) = scratch.split_at_mut(n);
                    let tmp = &mut tmp[..n];
                    buf.fill(0.0);
                    // One coefficient at position 0 of the depth's band.
                    let band = n >> depth;
                    buf[kind * band] = 1.0;
                    for d in (1..=depth).rev() {
                        let len = n >> (d - 1);
                        synthesize(w, &buf[..len], tmp, &mut 0)?;
                        buf[..len].copy_from_slice(&tmp[..len]);
                    }
                    max[a][depth as usize][kind] =
                        buf.iter().fold(0.0f64, |m, v| m.max(libm::fabs(*v)));
                }
            }
        }
        Ok(BasisMax { max, dims, levels })
    }

    /// Depth and type bits of Mallat index `i`, or `None` for the
    /// approximation.
    pub fn band(&self, i: usize) -> Option<(u32, [bool; 3])> {
        let d = self.dims;
        let pos = [i % d[0], i / d[0] % d[1], i / (d[0] * d[1])];
        if pos.iter().zip(self.approximation()).all(|(p, s)| *p < s) {
            return None;
        }
        // Per axis: the depth whose detail band holds the position (the
        // coarsest for the approximation range).
        let depth_of = |x: usize, n: usize| {
            let mut j = 1;
            while j < self.levels && x < n >> j {
                j += 1;
            }
            j
        };
        let depth = (0..3).map(|a| depth_of(pos[a], d[a])).min().unwrap_or(1);
        let bits: [bool; 3] = core::array::from_fn(|a| pos[a] >= d[a] >> depth);
        Some((depth, bits))
    }

    /// The approximation's block of the Mallat layout, `[0, side)` along
    /// each axis (every other index is a detail coefficient).
    pub fn approximation(&self) -> [usize; 3] {
        self.dims.map(|x| x >> self.levels)
    }

    /// `k_max` of the coefficient at Mallat index `i` (0 for the
    /// approximation, which is never dropped).
    pub fn k_max(&self, i: usize) -> f64 {
        match self.band(i) {
            None => 0.0,
            Some((depth, bits)) => (0..3)
                .map(|a| self.max[a][depth as usize][bits[a] as usize])
                .product(),
        }
    }
}

/// Zeroes every detail coefficient with `|c| < t`.
///
/// ```
/// use hisplat_core::compress::{threshold, BasisMax};
/// use hisplat_core::wavelet::{decompose, scratch_len, Wavelet};
/// let dims = [8, 8, 8];
/// let mut c: Vec<f64> = (0..512).map(|i| ((i % 8) as f64 * 0.7).sin()).collect();
/// let mut scratch = vec![0.0; scratch_len(dims)];
/// decompose(Wavelet::Haar, &mut c, dims, 2, &mut scratch, &mut 0)?;
/// let basis = BasisMax::new(Wavelet::Haar, dims, 2, &mut vec![0.0; 16])?;
/// let kept = threshold(&mut c, &basis, 0.05)?;
/// assert!(kept.kept < kept.total && kept.retained() < 1.0);
/// assert!(kept.linf_bound >= 0.0); // what the dropped coefficients can change
/// # Ok::<(), hisplat_core::Error>(())
/// ```
pub fn threshold<N: Num>(coeffs: &mut [N], basis: &BasisMax, t: f64) -> Result<Compression, Error> {
    let n = basis.dims.iter().product::<usize>();
    check_len(Buffer::Samples, n, coeffs.len())?;
    if !(t >= 0.0) {
        return Err(Error::OutOfRange(Parameter::Threshold));
    }
    let mut c = Compression {
        kept: 0,
        total: n,
        linf_bound: 0.0,
    };
    for (i, v) in coeffs[..n].iter_mut().enumerate() {
        let mag = libm::fabs(v.to_f32() as f64);
        let detail = basis.band(i).is_some();
        if detail && mag < t {
            if mag > 0.0 {
                c.linf_bound += basis.k_max(i) * mag;
            }
            *v = N::ZERO;
        } else if !detail || mag > 0.0 {
            c.kept += 1;
        }
    }
    Ok(c)
}

/// The smallest threshold that keeps at most `fraction` of all coefficients
/// (the approximation always stays), found by bisection on the magnitudes;
/// then applies it.
pub fn keep_fraction<N: Num>(
    coeffs: &mut [N],
    basis: &BasisMax,
    fraction: f64,
) -> Result<Compression, Error> {
    let n = basis.dims.iter().product::<usize>();
    check_len(Buffer::Samples, n, coeffs.len())?;
    if !(0.0..=1.0).contains(&fraction) {
        return Err(Error::OutOfRange(Parameter::Fraction));
    }
    let target = libm::floor(fraction * n as f64) as usize;
    let mag = |v: &N| libm::fabs(v.to_f32() as f64);
    // Kept at `t`: the magnitudes at or above it, and the approximation's
    // below it (which always stays) — its block read directly, not by
    // locating every index's band on every step.
    let d = basis.dims;
    let side = basis.approximation();
    let kept_at = |t: f64| {
        let above = coeffs[..n].iter().filter(|v| mag(v) >= t).count();
        let mut approx_below = 0;
        for z in 0..side[2] {
            for y in 0..side[1] {
                let row = &coeffs[d[0] * (y + d[1] * z)..][..side[0]];
                approx_below += row.iter().filter(|v| mag(v) < t).count();
            }
        }
        above + approx_below
    };
    let top = coeffs[..n].iter().fold(0.0f64, |m, v| m.max(mag(v)));
    let (mut lo, mut hi) = (0.0, top * 2.0 + f64::MIN_POSITIVE);
    if kept_at(lo) <= target {
        hi = lo;
    }
    for _ in 0..64 {
        let mid = 0.5 * (lo + hi);
        if kept_at(mid) <= target {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    threshold(coeffs, basis, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wavelet::{decompose, recompose};

    fn volume(n: usize) -> [f64; 512] {
        core::array::from_fn(|i| {
            let (x, y, z) = ((i % n) as f64, (i / n % n) as f64, (i / (n * n)) as f64);
            libm::sin(x * 0.7) * libm::cos(y * 0.3) + 0.1 * z
        })
    }

    #[test]
    fn bands_follow_the_mallat_layout() {
        let mut s = [0.0; 16];
        let b = BasisMax::new(Wavelet::Haar, [8; 3], 2, &mut s).unwrap();
        let at = |x: usize, y: usize, z: usize| b.band(x + 8 * (y + 8 * z));
        assert_eq!(at(0, 0, 0), None);
        assert_eq!(at(1, 1, 1), None);
        assert_eq!(at(2, 0, 0), Some((2, [true, false, false])));
        assert_eq!(at(3, 3, 1), Some((2, [true, true, false])));
        assert_eq!(at(4, 0, 0), Some((1, [true, false, false])));
        assert_eq!(at(0, 0, 7), Some((1, [false, false, true])));
        assert_eq!(at(2, 5, 0), Some((1, [false, true, false])));
    }

    #[test]
    fn the_linf_bound_holds_and_threshold_zero_is_exact() {
        for w in [
            Wavelet::Haar,
            Wavelet::Daub4,
            Wavelet::BSpline2,
            Wavelet::BSpline4,
        ] {
            let orig = volume(8);
            let mut s = [0.0; 16];
            let basis = BasisMax::new(w, [8; 3], 2, &mut s).unwrap();
            for t in [0.0, 0.01, 0.1, 1.0, 1e9] {
                let mut c = orig;
                let mut sc = [0.0; 16];
                decompose(w, &mut c, [8; 3], 2, &mut sc, &mut 0).unwrap();
                let stats = threshold(&mut c, &basis, t).unwrap();
                recompose(w, &mut c, [8; 3], 2, &mut sc, &mut 0).unwrap();
                let err = c
                    .iter()
                    .zip(&orig)
                    .map(|(a, b)| libm::fabs(a - b))
                    .fold(0.0, f64::max);
                assert!(
                    err <= stats.linf_bound + 1e-12,
                    "{w:?} t {t}: {err} > {}",
                    stats.linf_bound
                );
                if t == 0.0 {
                    assert_eq!(stats.linf_bound, 0.0);
                    assert!(err < 1e-12);
                }
                if t == 1e9 {
                    assert_eq!(stats.kept, 8, "only the approximation remains");
                }
            }
        }
    }

    #[test]
    fn keep_fraction_keeps_at_most_that_many() {
        let mut c = volume(8);
        let mut s = [0.0; 16];
        decompose(Wavelet::Daub4, &mut c, [8; 3], 2, &mut s, &mut 0).unwrap();
        let basis = BasisMax::new(Wavelet::Daub4, [8; 3], 2, &mut s).unwrap();
        let stats = keep_fraction(&mut c, &basis, 0.05).unwrap();
        assert!(stats.kept <= 25 && stats.kept >= 8, "{stats:?}");
        assert!(keep_fraction(&mut c, &basis, 1.5).is_err());
    }

    /// The threshold keeps as many as the fraction allows: at most the
    /// target, and keeping the largest dropped detail coefficient too
    /// would pass it — counted by each index's band, as `threshold`
    /// reads them (not the block `keep_fraction` counts by).
    #[test]
    fn keep_fraction_keeps_as_many_as_allowed() {
        for (case, fraction) in [0.01, 0.05, 0.2, 0.5, 0.9].into_iter().enumerate() {
            let mut c = volume(8);
            for (i, v) in c.iter_mut().enumerate() {
                *v += libm::sin(i as f64 * (1.7 + case as f64)) * 0.01;
            }
            let mut s = [0.0; 16];
            decompose(Wavelet::BSpline2, &mut c, [8; 3], 2, &mut s, &mut 0).unwrap();
            let basis = BasisMax::new(Wavelet::BSpline2, [8; 3], 2, &mut s).unwrap();
            let original = c;
            let stats = keep_fraction(&mut c, &basis, fraction).unwrap();
            let target = libm::floor(fraction * 512.0) as usize;
            let detail = |i: usize| basis.band(i).is_some();
            let dropped = (0..512)
                .filter(|&i| detail(i) && c[i] == 0.0)
                .map(|i| libm::fabs(original[i]))
                .fold(0.0, f64::max);
            let would = (0..512)
                .filter(|&i| !detail(i) || libm::fabs(original[i]) >= dropped)
                .count();
            // (The 2³ approximation coefficients stay whatever the target.)
            assert!(stats.kept <= target.max(8), "{fraction}: {stats:?}");
            assert!(would > target, "{fraction}: {would} at {dropped}");
        }
    }
}
