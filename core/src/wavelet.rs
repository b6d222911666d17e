//! Orthogonal wavelet transforms with periodic boundaries (thesis §3.3.5,
//! signal repetition), in one dimension and as the 3D non-standard
//! decomposition (Alg 4) in the Mallat (octree) layout of DESIGN.md §5.
//!
//! Conventions are pywt's `mode="periodization"`: one analysis level maps a
//! signal `x` of even length `n` to
//! `a[k] = Σ_j lo[j] x[(2k + L/2 - j) mod n]` and
//! `d[k] = Σ_j hi[j] x[(2k + L/2 - j) mod n]` (`L` the filter length),
//! stored as `[a, d]`; sums run over `j` ascending. Synthesis is the
//! transpose (the filters are orthonormal), so it reconstructs to rounding.
//! A 3D level transforms every line of the current approximation block along
//! x, then y, then z, leaving the approximation in the low corner — exactly
//! `pywt.coeffs_to_array(pywt.wavedecn(v, w, "periodization", level))` with
//! array axes (x, y, z). Every dimension must be divisible by `2^levels`.
//!
//! The semi-orthogonal B-spline families of §3.4.2 follow in their own
//! issue; this module is the orthogonal half.

use crate::error::{check_len, Buffer, Error};
use crate::num::Num;

/// Orthogonal wavelet families.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Wavelet {
    /// Haar (pywt `haar`).
    Haar,
    /// Daubechies with four taps (pywt `db2`).
    Daub4,
}

const SQRT_HALF: f64 = core::f64::consts::FRAC_1_SQRT_2;

impl Wavelet {
    /// The low-pass analysis filter, pywt's `dec_lo`.
    pub fn dec_lo(&self) -> &'static [f64] {
        match self {
            Wavelet::Haar => &[SQRT_HALF, SQRT_HALF],
            // (1 ∓ √3, 3 ∓ √3, 3 ± √3, 1 ± √3) / (4√2), pywt's order.
            Wavelet::Daub4 => &[
                -0.129_409_522_551_260_37,
                0.224_143_868_042_013_4,
                0.836_516_303_737_807_9,
                0.482_962_913_144_534_16,
            ],
        }
    }

    /// The high-pass analysis filter: `hi[j] = (-1)^(j+1) lo[L-1-j]`,
    /// pywt's `dec_hi`.
    pub fn dec_hi(&self) -> [f64; MAX_TAPS] {
        let lo = self.dec_lo();
        let l = lo.len();
        let mut hi = [0.0; MAX_TAPS];
        for (j, h) in hi.iter_mut().enumerate().take(l) {
            let v = lo[l - 1 - j];
            *h = if j % 2 == 0 { -v } else { v };
        }
        hi
    }

    fn taps(&self) -> usize {
        self.dec_lo().len()
    }
}

/// Longest filter.
pub const MAX_TAPS: usize = 4;

/// The filters converted once to the numeric type.
struct Filters<N> {
    lo: [N; MAX_TAPS],
    hi: [N; MAX_TAPS],
    len: usize,
}

impl<N: Num> Filters<N> {
    fn new(w: Wavelet, sat: &mut u32) -> Self {
        let (lo, hi) = (w.dec_lo(), w.dec_hi());
        let mut f = Filters {
            lo: [N::ZERO; MAX_TAPS],
            hi: [N::ZERO; MAX_TAPS],
            len: w.taps(),
        };
        for j in 0..f.len {
            f.lo[j] = N::from_f64(lo[j], sat);
            f.hi[j] = N::from_f64(hi[j], sat);
        }
        f
    }
}

/// The signal index that tap `j` of output `k` reads.
#[inline(always)]
fn at(k: usize, j: usize, half_len: usize, n: usize) -> usize {
    // 2k + L/2 - j (mod n), kept non-negative.
    (2 * k + half_len + n * MAX_TAPS - j) % n
}

fn check_line(len: usize, out: usize) -> Result<(), Error> {
    if len == 0 {
        return Err(Error::ZeroSize);
    }
    if !len.is_multiple_of(2) {
        return Err(Error::BadParameter("wavelet signal length must be even"));
    }
    check_len(Buffer::Work, len, out)
}

/// One analysis level of `x` (even length) into `out[..n]`: approximation
/// `out[..n/2]`, detail `out[n/2..n]`.
pub fn analyze<N: Num>(w: Wavelet, x: &[N], out: &mut [N], sat: &mut u32) -> Result<(), Error> {
    check_line(x.len(), out.len())?;
    analyze_line(&Filters::new(w, sat), x, out, sat);
    Ok(())
}

fn analyze_line<N: Num>(f: &Filters<N>, x: &[N], out: &mut [N], sat: &mut u32) {
    let n = x.len();
    let h = n / 2;
    for k in 0..h {
        let (mut a, mut d) = (N::ZERO, N::ZERO);
        for j in 0..f.len {
            let v = x[at(k, j, f.len / 2, n)];
            a = a.mul_add(f.lo[j], v, sat);
            d = d.mul_add(f.hi[j], v, sat);
        }
        out[k] = a;
        out[h + k] = d;
    }
}

/// One synthesis level: `c = [a, d]` (even length) back to the signal in
/// `out[..n]`.
pub fn synthesize<N: Num>(w: Wavelet, c: &[N], out: &mut [N], sat: &mut u32) -> Result<(), Error> {
    check_line(c.len(), out.len())?;
    synthesize_line(&Filters::new(w, sat), c, out, sat);
    Ok(())
}

fn synthesize_line<N: Num>(f: &Filters<N>, c: &[N], out: &mut [N], sat: &mut u32) {
    let n = c.len();
    let h = n / 2;
    out[..n].fill(N::ZERO);
    // The transpose of analysis: every coefficient adds back along the
    // samples its taps read, in k then j order.
    for k in 0..h {
        for j in 0..f.len {
            let i = at(k, j, f.len / 2, n);
            out[i] = out[i]
                .mul_add(f.lo[j], c[k], sat)
                .mul_add(f.hi[j], c[h + k], sat);
        }
    }
}

/// Scratch elements [`decompose`] and [`recompose`] need: two lines of the
/// longest dimension.
pub fn scratch_len(dims: [usize; 3]) -> usize {
    2 * dims.iter().copied().max().unwrap_or(0)
}

fn check_volume(dims: [usize; 3], levels: u32, data: usize, scratch: usize) -> Result<(), Error> {
    if dims.contains(&0) {
        return Err(Error::ZeroSize);
    }
    if levels == 0 || levels >= usize::BITS {
        return Err(Error::BadParameter("wavelet levels"));
    }
    let block = 1usize << levels;
    if dims.iter().any(|&d| d % block != 0) {
        return Err(Error::BadParameter(
            "every dimension must be divisible by 2^levels",
        ));
    }
    let n = dims[0]
        .checked_mul(dims[1])
        .and_then(|v| v.checked_mul(dims[2]))
        .ok_or(Error::TooLarge)?;
    check_len(Buffer::Samples, n, data)?;
    check_len(Buffer::Work, scratch_len(dims), scratch)
}

/// Applies `op` (analysis or synthesis of one line) to every line along
/// `axis` of the block `[0, b)` of a volume of `dims` (memory order x
/// fastest).
fn each_line<N: Num>(
    data: &mut [N],
    dims: [usize; 3],
    b: [usize; 3],
    axis: usize,
    scratch: &mut [N],
    mut op: impl FnMut(&[N], &mut [N]),
) {
    let stride = [1, dims[0], dims[0] * dims[1]];
    let (u, v) = match axis {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    };
    let n = b[axis];
    let (line, out) = scratch.split_at_mut(n);
    for j in 0..b[v] {
        for i in 0..b[u] {
            let base = i * stride[u] + j * stride[v];
            for (t, l) in line.iter_mut().enumerate() {
                *l = data[base + t * stride[axis]];
            }
            op(line, &mut out[..n]);
            for (t, o) in out[..n].iter().enumerate() {
                data[base + t * stride[axis]] = *o;
            }
        }
    }
}

/// The 3D non-standard decomposition of `data` (`dims`, memory order x
/// fastest) over `levels` levels, in place, in the Mallat layout.
/// `scratch` holds [`scratch_len`] elements.
pub fn decompose<N: Num>(
    w: Wavelet,
    data: &mut [N],
    dims: [usize; 3],
    levels: u32,
    scratch: &mut [N],
    sat: &mut u32,
) -> Result<(), Error> {
    check_volume(dims, levels, data.len(), scratch.len())?;
    let f = Filters::new(w, sat);
    let mut b = dims;
    for _ in 0..levels {
        for axis in 0..3 {
            each_line(data, dims, b, axis, scratch, |x, out| {
                analyze_line(&f, x, out, sat)
            });
        }
        b = b.map(|v| v / 2);
    }
    Ok(())
}

/// Inverts [`decompose`] in place.
pub fn recompose<N: Num>(
    w: Wavelet,
    data: &mut [N],
    dims: [usize; 3],
    levels: u32,
    scratch: &mut [N],
    sat: &mut u32,
) -> Result<(), Error> {
    check_volume(dims, levels, data.len(), scratch.len())?;
    let f = Filters::new(w, sat);
    for level in (0..levels).rev() {
        let b = dims.map(|v| v >> level);
        for axis in (0..3).rev() {
            each_line(data, dims, b, axis, scratch, |c, out| {
                synthesize_line(&f, c, out, sat)
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filters_are_orthonormal_and_match_the_closed_form() {
        for w in [Wavelet::Haar, Wavelet::Daub4] {
            let (lo, hi) = (w.dec_lo(), w.dec_hi());
            let dot = |a: &[f64], b: &[f64], s: usize| {
                a.iter().skip(s).zip(b).map(|(x, y)| x * y).sum::<f64>()
            };
            assert!((dot(lo, lo, 0) - 1.0).abs() < 1e-15);
            assert!(dot(lo, &hi[..lo.len()], 0).abs() < 1e-15);
            if lo.len() == 4 {
                assert!(
                    dot(lo, lo, 2).abs() < 1e-15,
                    "orthogonal to its double shift"
                );
            }
        }
        let s3 = libm::sqrt(3.0);
        let c = 4.0 * libm::sqrt(2.0);
        let closed = [
            (1.0 - s3) / c,
            (3.0 - s3) / c,
            (3.0 + s3) / c,
            (1.0 + s3) / c,
        ];
        for (a, b) in Wavelet::Daub4.dec_lo().iter().zip(closed) {
            assert!((a - b).abs() < 1e-15);
        }
    }

    #[test]
    fn bad_shapes_are_refused() {
        let mut d = [0f64; 64];
        let mut s = [0f64; 8];
        assert!(decompose(Wavelet::Haar, &mut d, [4, 4, 4], 3, &mut s, &mut 0).is_err());
        assert!(decompose(Wavelet::Haar, &mut d, [4, 4, 4], 0, &mut s, &mut 0).is_err());
        assert!(decompose(Wavelet::Haar, &mut d, [4, 4, 4], 1, &mut s[..7], &mut 0).is_err());
        assert!(decompose(Wavelet::Haar, &mut d[..63], [4, 4, 4], 1, &mut s, &mut 0).is_err());
        assert!(analyze(Wavelet::Haar, &[1.0f64; 3], &mut [0.0; 3], &mut 0).is_err());
        assert!(decompose(Wavelet::Daub4, &mut d, [4, 4, 4], 2, &mut s, &mut 0).is_ok());
    }
}
