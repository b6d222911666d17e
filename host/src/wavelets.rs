//! Whole-volume wavelet work on the host: transforms and compression with
//! the measured reconstruction error.

use crate::budget;
use crate::error::{Error, Result};
use hisplat_core::compress::{keep_fraction, threshold, BasisMax, Compression};
use hisplat_core::sparse::{encode, encoded_len, Sparse};
use hisplat_core::wavelet::{decompose, recompose, scratch_len, Wavelet};
use serde::Serialize;

/// A wavelet family by its CLI name.
pub fn parse_wavelet(s: &str) -> Result<Wavelet> {
    Ok(match s {
        "haar" => Wavelet::Haar,
        "daub4" => Wavelet::Daub4,
        "bspline2" => Wavelet::BSpline2,
        "bspline3" => Wavelet::BSpline3,
        "bspline4" => Wavelet::BSpline4,
        _ => {
            return Err(Error::usage(format!(
                "unknown wavelet `{s}` (haar, daub4, bspline2, bspline3, bspline4)"
            )))
        }
    })
}

/// The name [`parse_wavelet`] reads.
pub fn wavelet_name(w: Wavelet) -> &'static str {
    match w {
        Wavelet::Haar => "haar",
        Wavelet::Daub4 => "daub4",
        Wavelet::BSpline2 => "bspline2",
        Wavelet::BSpline3 => "bspline3",
        Wavelet::BSpline4 => "bspline4",
    }
}

/// The kernel whose splats reconstruct what a family's scaling
/// coefficients describe: its scaling function — the box for Haar, the
/// centred B-spline of order m for the B-spline wavelets (tent, quadratic,
/// cubic). Daubechies' D4 scaling function has no closed form and is not
/// symmetric; the tent (the same support width, 2 samples, centred) stands
/// in for it.
pub fn matched_kernel(w: Wavelet) -> hisplat_core::Kernel {
    use hisplat_core::Kernel;
    match w {
        Wavelet::Haar => Kernel::Box,
        Wavelet::Daub4 | Wavelet::BSpline2 => Kernel::Tent,
        Wavelet::BSpline3 => Kernel::Quadratic,
        Wavelet::BSpline4 => Kernel::Cubic,
    }
}

/// Forward (`inverse = false`) or inverse transform of a whole volume.
pub fn transform(
    dims: [usize; 3],
    data: &[f64],
    w: Wavelet,
    levels: u32,
    inverse: bool,
) -> Result<Vec<f64>> {
    let need = budget::bytes(data.len(), 8).zip(budget::bytes(scratch_len(dims), 8));
    budget::check(
        format!("a transform of {}x{}x{}", dims[0], dims[1], dims[2]),
        need.and_then(|(a, b)| a.checked_add(b)),
    )?;
    let mut out = data.to_vec();
    let mut scratch = vec![0.0; scratch_len(dims)];
    let r = if inverse {
        recompose(w, &mut out, dims, levels, &mut scratch, &mut 0)
    } else {
        decompose(w, &mut out, dims, levels, &mut scratch, &mut 0)
    };
    r.map_err(|e| {
        Error::usage(format!(
            "wavelet transform of a {}x{}x{} volume: {e}",
            dims[0], dims[1], dims[2]
        ))
    })?;
    Ok(out)
}

/// How to drop coefficients.
#[derive(Clone, Copy, Debug)]
pub enum Drop {
    /// Drop details with `|d| < t`.
    Threshold(f64),
    /// Keep at most this fraction of all coefficients.
    Keep(f64),
}

/// What a compression did.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Report {
    /// Coefficients kept (approximation included).
    pub kept: usize,
    /// All coefficients.
    pub total: usize,
    /// `kept / total`.
    pub retained: f64,
    /// L∞ bound of the dropped part.
    pub linf_bound: f64,
    /// Measured mean absolute reconstruction error (density units).
    pub mean_abs_error: f64,
    /// Measured largest absolute reconstruction error.
    pub max_abs_error: f64,
    /// Size of the compressed file in bytes.
    pub bytes: usize,
}

/// Compresses a volume: transform, drop, encode (`.hwv` bytes), and measure
/// the reconstruction from exactly what was encoded.
pub fn compress(
    dims: [usize; 3],
    data: &[f64],
    w: Wavelet,
    levels: u32,
    how: Drop,
) -> Result<(Vec<u8>, Report)> {
    compress_with(dims, data, w, levels, how, &|_| {})
}

/// The stages of [`compress_with`], in order.
pub const STAGES: [&str; 4] = ["transform", "drop", "encode", "measure"];

/// [`compress`], calling `done(stage)` after each of [`STAGES`] (for a
/// progress bar: large volumes take seconds).
pub fn compress_with(
    dims: [usize; 3],
    data: &[f64],
    w: Wavelet,
    levels: u32,
    how: Drop,
    done: &dyn Fn(&str),
) -> Result<(Vec<u8>, Report)> {
    let mut c = transform(dims, data, w, levels, false)?;
    done(STAGES[0]);
    let mut scratch = vec![0.0; 2 * dims.iter().copied().max().unwrap_or(0)];
    let basis = BasisMax::new(w, dims, levels, &mut scratch)?;
    let stats: Compression = match how {
        Drop::Threshold(t) => threshold(&mut c, &basis, t),
        Drop::Keep(f) => keep_fraction(&mut c, &basis, f),
    }?;
    done(STAGES[1]);
    // What is stored is f32.
    let stored: Vec<f32> = c.iter().map(|&v| v as f32).collect();
    let mut bytes = vec![0u8; encoded_len(&stored)];
    let n = encode(&stored, dims, w, levels, &mut bytes)?;
    bytes.truncate(n);
    done(STAGES[2]);
    let back = decode(&bytes)?.1;
    let (mut sum, mut max) = (0.0, 0.0f64);
    for (a, b) in back.iter().zip(data) {
        let e = (a - b).abs();
        sum += e;
        max = max.max(e);
    }
    let report = Report {
        kept: stats.kept,
        total: stats.total,
        retained: stats.retained(),
        linf_bound: stats.linf_bound,
        mean_abs_error: sum / data.len().max(1) as f64,
        max_abs_error: max,
        bytes: n,
    };
    done(STAGES[3]);
    Ok((bytes, report))
}

/// Reconstructs the volume a `.hwv` byte image holds.
pub fn decode(bytes: &[u8]) -> Result<([usize; 3], Vec<f64>)> {
    let s = Sparse::parse(bytes)?;
    let dims = s.dims();
    let n = dims.iter().try_fold(1usize, |a, &d| a.checked_mul(d));
    // The coefficients, their synthesis and its scratch.
    let need = n.and_then(|n| budget::bytes(n, 16));
    budget::check(
        format!("a {}x{}x{} wavelet volume", dims[0], dims[1], dims[2]),
        need,
    )?;
    let mut c = vec![0.0f64; n.unwrap_or(0)];
    s.decode_into(&mut c, &mut 0)?;
    Ok((dims, transform(dims, &c, s.wavelet(), s.levels(), true)?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::phantom;

    #[test]
    fn compression_reports_its_stages_in_order() {
        let p = phantom::ripples(8);
        let data: Vec<f64> = p.data.iter().map(|&v| v as f64).collect();
        let seen = std::cell::RefCell::new(Vec::new());
        let done = |s: &str| seen.borrow_mut().push(s.to_string());
        compress_with(p.dims, &data, Wavelet::Haar, 1, Drop::Keep(0.5), &done).unwrap();
        assert_eq!(*seen.borrow(), STAGES.map(String::from).to_vec());
    }

    #[test]
    fn compression_error_stays_within_its_bound() {
        let p = phantom::ripples(32);
        let data: Vec<f64> = p.data.iter().map(|&v| v as f64).collect();
        for w in [Wavelet::Haar, Wavelet::BSpline2, Wavelet::BSpline4] {
            let (_, exact) = compress(p.dims, &data, w, 3, Drop::Threshold(0.0)).unwrap();
            // Only the f32 storage separates it from the original.
            assert!(exact.max_abs_error < 1e-6, "{w:?}: {exact:?}");
            for how in [Drop::Threshold(0.01), Drop::Keep(0.05)] {
                let (bytes, r) = compress(p.dims, &data, w, 3, how).unwrap();
                assert!(
                    r.max_abs_error <= r.linf_bound + 1e-6,
                    "{w:?} {how:?}: {r:?}"
                );
                assert_eq!(bytes.len(), r.bytes);
                if let Drop::Keep(f) = how {
                    assert!(r.retained <= f, "{r:?}");
                }
            }
        }
        assert!(compress(
            [41; 3],
            &vec![0.0; 41 * 41 * 41],
            Wavelet::Haar,
            2,
            Drop::Keep(0.1)
        )
        .is_err());
    }
}
