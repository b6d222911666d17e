//! Wavelet transforms with periodic boundaries (thesis §3.3.5, signal
//! repetition), in one dimension and as the 3D non-standard decomposition
//! (Alg 4) in the Mallat (octree) layout of docs/DESIGN.md, "Wavelets".
//!
//! Every family is a two-channel filter bank in one form. One analysis level
//! maps a signal `x` of even length `n` to
//! `c_l = Σ_i a_i x[(2l + a0 + i) mod n]`, `d_l = Σ_i b_i x[(2l + a0 + i) mod n]`,
//! stored as `[c, d]`, and synthesis is
//! `x[(2l + p0 + i) mod n] += p_i c_l + q_i d_l`; sums run over `i`
//! ascending.
//!
//! - Haar and Daubechies-4 are orthonormal: `a_i = dec_lo[L-1-i]`,
//!   `a0 = 1 - L/2`, synthesis the transpose (`p = a`, `q = b`). This is
//!   pywt's `mode="periodization"` exactly.
//! - The semi-orthogonal cardinal B-spline wavelets of order m = 2, 3, 4
//!   (§3.4.2) synthesise with the refinement and wavelet sequences `p`, `q`
//!   of eq 3.31–3.32 and analyse with their infinite duals `a`, `b` (built by
//!   `core/build.rs` from the polyphase inverse). Folding the infinite duals
//!   modulo `n` is the exact inverse for every period `n`, so reconstruction
//!   is perfect to rounding at every length — unlike the thesis's printed
//!   8-tap filters, the exact inverse of one 8×8 matrix only.
//!
//! A 3D level transforms every line of the current approximation block along
//! x, then y, then z, leaving the approximation in the low corner — exactly
//! `pywt.coeffs_to_array(pywt.wavedecn(v, w, "periodization", level))` with
//! array axes (x, y, z) for the orthogonal families. Every dimension must be
//! divisible by `2^levels` (any such size, power of two or not); other sizes
//! are refused with [`Error::Unsupported`].
//!
//! Cost: the B-spline duals are long (109, 172 and 233 taps for m = 2, 3,
//! 4, down to the rounding floor), so analysis costs that many
//! multiply-adds per coefficient; synthesis uses the short `p`, `q`.

use crate::error::sample_count;
use crate::error::{check_len, Buffer, Error, Parameter};
use crate::num::Num;

/// Wavelet families.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Wavelet {
    /// Haar (pywt `haar`).
    Haar,
    /// Daubechies with four taps (pywt `db2`).
    Daub4,
    /// Semi-orthogonal linear B-spline wavelet (order m = 2).
    BSpline2,
    /// Semi-orthogonal quadratic B-spline wavelet (order m = 3).
    BSpline3,
    /// Semi-orthogonal cubic B-spline wavelet (order m = 4).
    BSpline4,
}

const SQRT_HALF: f64 = core::f64::consts::FRAC_1_SQRT_2;
const HAAR: [f64; 2] = [SQRT_HALF, SQRT_HALF];
// (1 ∓ √3, 3 ∓ √3, 3 ± √3, 1 ± √3) / (4√2), pywt's order.
const DB2: [f64; 4] = [
    -0.129_409_522_551_260_37,
    0.224_143_868_042_013_4,
    0.836_516_303_737_807_9,
    0.482_962_913_144_534_16,
];

mod generated {
    include!(concat!(env!("OUT_DIR"), "/bspline.rs"));
}
use generated::*;

/// A filter bank in the module's general form (see the module docs).
#[derive(Clone, Copy, Debug)]
pub struct Bank {
    /// Analysis low-pass taps `a_i`, at offsets `a0 + i`.
    pub a: &'static [f64],
    /// Analysis high-pass taps `b_i`, at offsets `a0 + i`.
    pub b: &'static [f64],
    /// Offset of the first analysis tap.
    pub a0: i64,
    /// Synthesis scaling taps `p_i`, at offsets `p0 + i`.
    pub p: &'static [f64],
    /// Synthesis wavelet taps `q_i`, at offsets `p0 + i`.
    pub q: &'static [f64],
    /// Offset of the first synthesis tap.
    pub p0: i64,
}

const HAAR_A: [f64; 2] = [HAAR[1], HAAR[0]];
const HAAR_B: [f64; 2] = [SQRT_HALF, -SQRT_HALF];
const DB2_A: [f64; 4] = [DB2[3], DB2[2], DB2[1], DB2[0]];
const DB2_B: [f64; 4] = [DB2[0], -DB2[1], DB2[2], -DB2[3]];

impl Wavelet {
    /// The low-pass analysis filter of the orthogonal families, pywt's
    /// `dec_lo` (`None` for the B-splines, whose analysis is `bank().a`).
    pub fn dec_lo(&self) -> Option<&'static [f64]> {
        match self {
            Wavelet::Haar => Some(&HAAR),
            Wavelet::Daub4 => Some(&DB2),
            _ => None,
        }
    }

    /// The high-pass analysis filter of the orthogonal families:
    /// `hi[j] = (-1)^(j+1) lo[L-1-j]`, pywt's `dec_hi`.
    pub fn dec_hi(&self) -> Option<[f64; 4]> {
        let lo = self.dec_lo()?;
        let l = lo.len();
        let mut hi = [0.0; 4];
        for (j, h) in hi.iter_mut().enumerate().take(l) {
            let v = lo[l - 1 - j];
            *h = if j % 2 == 0 { -v } else { v };
        }
        Some(hi)
    }

    /// The filter bank.
    pub fn bank(&self) -> Bank {
        let ortho = |a: &'static [f64], b: &'static [f64], a0| Bank {
            a,
            b,
            a0,
            p: a,
            q: b,
            p0: a0,
        };
        let spline = |a, b, a0, p, q| Bank {
            a,
            b,
            a0,
            p,
            q,
            p0: 0,
        };
        match self {
            Wavelet::Haar => ortho(&HAAR_A, &HAAR_B, 0),
            Wavelet::Daub4 => ortho(&DB2_A, &DB2_B, -1),
            Wavelet::BSpline2 => spline(&A2, &B2, AB2_FIRST, &P2, &Q2),
            Wavelet::BSpline3 => spline(&A3, &B3, AB3_FIRST, &P3, &Q3),
            Wavelet::BSpline4 => spline(&A4, &B4, AB4_FIRST, &P4, &Q4),
        }
    }
}

/// Longest filter of any family.
pub const MAX_TAPS: usize = 256;

/// The filters converted once to the numeric type.
struct Filters<N> {
    a: [N; MAX_TAPS],
    b: [N; MAX_TAPS],
    na: usize,
    a0: i64,
    p: [N; MAX_TAPS],
    q: [N; MAX_TAPS],
    np: usize,
    nq: usize,
    p0: i64,
}

impl<N: Num> Filters<N> {
    fn new(w: Wavelet, sat: &mut u32) -> Self {
        let bank = w.bank();
        let mut f = Filters {
            a: [N::ZERO; MAX_TAPS],
            b: [N::ZERO; MAX_TAPS],
            na: bank.a.len().min(MAX_TAPS),
            a0: bank.a0,
            p: [N::ZERO; MAX_TAPS],
            q: [N::ZERO; MAX_TAPS],
            np: bank.p.len().min(MAX_TAPS),
            nq: bank.q.len().min(MAX_TAPS),
            p0: bank.p0,
        };
        let conv = |dst: &mut [N; MAX_TAPS], src: &[f64], sat: &mut u32| {
            for (d, s) in dst.iter_mut().zip(src) {
                *d = N::from_f64(*s, sat);
            }
        };
        conv(&mut f.a, bank.a, sat);
        conv(&mut f.b, bank.b, sat);
        conv(&mut f.p, bank.p, sat);
        conv(&mut f.q, bank.q, sat);
        f
    }
}

/// `(2l + offset) mod n`, for any sign of `offset`.
#[inline(always)]
fn start(l: usize, offset: i64, n: usize) -> usize {
    (2 * l as i64 + offset).rem_euclid(n as i64) as usize
}

fn check_line(len: usize, out: usize) -> Result<(), Error> {
    if len == 0 {
        return Err(Error::ZeroSize);
    }
    if !len.is_multiple_of(2) {
        return Err(Error::Unsupported(
            "odd signal lengths (periodic transforms need even lengths)",
        ));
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
    for l in 0..h {
        let (mut c, mut d) = (N::ZERO, N::ZERO);
        let mut j = start(l, f.a0, n);
        let na = f.na.min(f.a.len()).min(f.b.len());
        let (mut a, mut b) = (&f.a[..na], &f.b[..na]);
        // The taps in order, a contiguous run of the signal at a time (a
        // short signal wraps more than once).
        while !a.is_empty() {
            let k = (n - j).min(a.len());
            for ((&ta, &tb), &v) in a[..k].iter().zip(&b[..k]).zip(&x[j..j + k]) {
                c = c.mul_add(ta, v, sat);
                d = d.mul_add(tb, v, sat);
            }
            (a, b, j) = (&a[k..], &b[k..], 0);
        }
        out[l] = c;
        out[h + l] = d;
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
    // Every coefficient adds its function back, in l then i order. A zero
    // coefficient adds zeros: the outputs start at +0 and never become -0
    // (a sum that cancels rounds to +0), so skipping it changes no bit —
    // and at a few per cent kept most of them are zero.
    for l in 0..h {
        for (taps, len, coef) in [(&f.p, f.np, c[l]), (&f.q, f.nq, c[h + l])] {
            if coef == N::ZERO {
                continue;
            }
            let mut j = start(l, f.p0, n);
            let mut taps = &taps[..len.min(taps.len())];
            // A contiguous run of the line at a time (a short line wraps
            // more than once).
            while !taps.is_empty() {
                let k = (n - j).min(taps.len());
                for (o, t) in out[j..j + k].iter_mut().zip(&taps[..k]) {
                    *o = o.mul_add(*t, coef, sat);
                }
                (taps, j) = (&taps[k..], 0);
            }
        }
    }
}

/// Scratch elements [`decompose`] and [`recompose`] need: two lines of the
/// longest dimension.
pub fn scratch_len(dims: [usize; 3]) -> usize {
    dims.iter().copied().max().unwrap_or(0).saturating_mul(2)
}

fn check_volume(dims: [usize; 3], levels: u32, data: usize, scratch: usize) -> Result<(), Error> {
    let n = sample_count(dims)?;
    if levels == 0 || levels >= usize::BITS {
        return Err(Error::OutOfRange(Parameter::WaveletLevels));
    }
    let block = 1usize << levels;
    if dims.iter().any(|&d| d % block != 0) {
        return Err(Error::Unsupported("sizes not divisible by 2^levels"));
    }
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
///
/// ```
/// use hisplat_core::wavelet::{decompose, recompose, scratch_len, Wavelet};
/// let dims = [8, 4, 4];
/// let v: Vec<f64> = (0..128).map(|i| (i as f64 * 0.37).cos()).collect();
/// let mut c = v.clone();
/// let mut scratch = vec![0.0; scratch_len(dims)];
/// decompose(Wavelet::BSpline2, &mut c, dims, 2, &mut scratch, &mut 0)?;
/// recompose(Wavelet::BSpline2, &mut c, dims, 2, &mut scratch, &mut 0)?;
/// assert!(c.iter().zip(&v).all(|(a, b)| (a - b).abs() < 1e-9)); // perfect reconstruction
/// # Ok::<(), hisplat_core::Error>(())
/// ```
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
            let (lo, hi) = (w.dec_lo().unwrap(), w.dec_hi().unwrap());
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
        for (a, b) in Wavelet::Daub4.dec_lo().unwrap().iter().zip(closed) {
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
