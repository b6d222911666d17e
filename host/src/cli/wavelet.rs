//! `hisplat wavelet` and `hisplat compress`.

use super::args::{CompressArgs, WaveletArgs};
use super::job::levels_said;
use crate::error::{Error, Result};
use crate::output::{distinct, Outputs};
use crate::progress::Progress;
use crate::{npy, wavelets};

pub(crate) fn run_wavelet(a: &WaveletArgs) -> Result<()> {
    distinct(&a.source.inputs(), &[("--output", &a.output)])?;
    let (dims, data) = a.source.load()?;
    let w = wavelets::parse_wavelet(&a.transform.wavelet)?;
    let levels = levels_said(a.transform.levels, dims, false);
    let out = wavelets::transform(dims, &data, w, levels, a.inverse)?;
    npy::write_f64(&a.output, dims, &out)?;
    eprintln!(
        "{}: {}x{}x{} {}",
        a.output.display(),
        dims[0],
        dims[1],
        dims[2],
        if a.inverse { "volume" } else { "coefficients" }
    );
    Ok(())
}

pub(crate) fn run_compress(a: &CompressArgs) -> Result<()> {
    let mut outputs = vec![("--output", a.output.as_path())];
    outputs.extend(a.stats.as_deref().map(|p| ("--stats", p)));
    distinct(&a.source.inputs(), &outputs)?;
    let (dims, spacing, data) = a.source.densities()?;
    let w = wavelets::parse_wavelet(&a.transform.wavelet)?;
    // Without either, every coefficient is kept (threshold 0), as render's
    // on-the-fly compression does.
    let how = match (a.threshold, a.keep) {
        (Some(t), None) => wavelets::Drop::Threshold(t),
        (None, Some(f)) => wavelets::Drop::Keep(f),
        (None, None) => wavelets::Drop::Threshold(0.0),
        _ => {
            return Err(Error::usage(
                "give --threshold T or --keep FRACTION, not both",
            ))
        }
    };
    let progress = Progress::new(wavelets::STAGES.len() as u64, "compress");
    let (mut bytes, mut r) = wavelets::compress_with(
        dims,
        &data,
        w,
        levels_said(a.transform.levels, dims, true),
        how,
        &|_| progress.inc(),
    )?;
    progress.finish();
    // The spacing renders the .hwv in the volume's own proportions.
    wavelets::with_spacing(&mut bytes, spacing);
    // The summary of what it reconstructs: renders skip empty space from
    // their first frame.
    wavelets::with_bricks(&mut bytes)?;
    r.bytes = bytes.len();
    let mut out = Outputs::new();
    out.stage(&a.output, &bytes)?;
    if let Some(p) = &a.stats {
        let text = serde_json::to_string_pretty(&r).map_err(Error::usage)?;
        out.stage(p, (text + "\n").as_bytes())?;
    }
    out.commit()?;
    eprintln!(
        "{}: kept {} of {} ({:.2} %), {} bytes, L-inf bound {:.4}, error mean {:.2e} max {:.2e}",
        a.output.display(),
        r.kept,
        r.total,
        100.0 * r.retained,
        r.bytes,
        r.linf_bound,
        r.mean_abs_error,
        r.max_abs_error
    );
    Ok(())
}
