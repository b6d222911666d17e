//! `hisplat render`.

use super::args::{method_name, RenderArgs};
use super::job::Job;
use crate::error::{Error, Result};
use crate::scene::kernel_name;
use crate::{compare, Image};

pub(crate) fn run_render(a: &RenderArgs) -> Result<()> {
    let job = Job::new(a)?;
    let (r, times, plan) = job.render(&job.scene, a.numeric, a.repeat, Some("render"))?;
    let median = times[times.len() / 2];
    r.image.write_png(&a.output)?;
    let error = match &a.reference {
        Some(p) => Some(compare(&r.image, &Image::read_png(p)?)?),
        None => None,
    };
    let (width, height) = (job.scene.width, job.scene.height);
    let kernel = job.scene.kernel;
    eprintln!(
        "{}: {}x{} {} {} {} in {:.1} ms (median of {}), {} splats, {} sheet samples{}",
        a.output.display(),
        width,
        height,
        method_name(a.method),
        kernel_name(kernel),
        a.numeric.name(),
        median,
        times.len(),
        r.stats.splats,
        r.stats.sheet_samples,
        error.map_or(String::new(), |e| format!(", mean error {:.3}", e.mean_abs)),
    );
    if let Some(path) = &a.stats {
        let json = serde_json::json!({
            "method": method_name(a.method),
            "kernel": kernel_name(kernel),
            "numeric": a.numeric.name(),
            "width": width,
            "height": height,
            "sheet_res": plan.sheet_res(),
            "planes": plan.planes(),
            "threads": job.threads,
            "time_ms": median,
            "times_ms": times,
            "splats": r.stats.splats,
            "sheet_samples": r.stats.sheet_samples,
            "ray_samples": r.stats.ray_samples,
            "saturations": r.stats.saturations,
            "error": error,
        });
        let text = serde_json::to_string_pretty(&json).map_err(Error::usage)?;
        std::fs::write(path, text + "\n").map_err(|e| Error::io(path, e))?;
    }
    Ok(())
}
