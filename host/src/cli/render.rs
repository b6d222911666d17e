//! `hisplat render`.

use super::args::{method_name, RenderArgs};
use super::job::Job;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::output::{distinct, Outputs};
use crate::scene::kernel_name;
use crate::{compare, Image, Rendered};
use hisplat_core::Plan;

/// Renders; `scene_file` is the text `--write-json` writes. Outputs are
/// checked against the inputs first and written together at the end, once
/// the image, its error and its statistics exist.
pub(crate) fn run_render(a: &RenderArgs, scene_file: Option<String>) -> Result<()> {
    if a.distributed {
        return distributed(a, scene_file);
    }
    let p = Prepared::new(a)?;
    let (r, times, plan) = p
        .job
        .render(&p.job.scene, a.numeric, a.repeat, Some("render"))?;
    p.deliver(a, (&r, &times, &plan), scene_file, serde_json::Map::new())
}

#[cfg(feature = "mpi")]
fn distributed(a: &RenderArgs, scene_file: Option<String>) -> Result<()> {
    super::distributed::run(a, scene_file)
}

#[cfg(not(feature = "mpi"))]
fn distributed(_: &RenderArgs, _: Option<String>) -> Result<()> {
    Err(Error::usage(
        "--distributed: this hisplat was built without MPI (cargo build --release --features mpi, with Open MPI installed)",
    ))
}

/// A render request whose inputs and outputs were checked, and its job.
pub(crate) struct Prepared {
    pub(crate) job: Job,
    output: PathBuf,
    turntable: Vec<PathBuf>,
    reference: Option<Image>,
    /// The output's size when the scene renders at --render-size.
    display: Option<(u32, u32)>,
}

impl Prepared {
    pub(crate) fn new(a: &RenderArgs) -> Result<Prepared> {
        let mut inputs: Vec<(&str, &Path)> = Vec::new();
        inputs.extend(a.input.as_deref().map(|p| ("--input", p)));
        inputs.extend(a.reference.as_deref().map(|p| ("--reference", p)));
        inputs.extend(a.json.as_deref().map(|p| ("--json", p)));
        if a.bits != 8 && a.bits != 16 {
            return Err(Error::usage(format!("--bits {}: 8 or 16", a.bits)));
        }
        let display = a
            .render_size
            .as_ref()
            .map(|_| super::args::parse_size(&a.size))
            .transpose()?;
        if display.is_some() && (a.bits != 8 || a.alpha) {
            return Err(Error::usage(
                "--render-size magnifies the 8-bit image: no --bits 16 or --alpha",
            ));
        }
        if let Some((w, h)) = display {
            // The render's own size is the plan's to check; the magnified
            // image is this one's (3 bytes a pixel, and its PNG).
            let side = hisplat_core::MAX_IMAGE_SIDE;
            if w > side || h > side {
                return Err(Error::usage(format!(
                    "--size {w}x{h}: at most {side} pixels a side"
                )));
            }
            let bytes = crate::budget::bytes(w as usize * h as usize, 6);
            crate::budget::check(format!("a {w}x{h} magnified image"), bytes)?;
        }
        let output = a.output.clone().unwrap_or_else(|| "out.png".into());
        let turntable: Vec<PathBuf> = (0..a.orbit).map(|k| numbered(&output, k)).collect();
        let mut outputs = vec![("--output", output.as_path())];
        outputs.extend(turntable.iter().map(|p| ("--orbit", p.as_path())));
        outputs.extend(a.stats.as_deref().map(|p| ("--stats", p)));
        outputs.extend(a.write_json.as_deref().map(|p| ("--write-json", p)));
        distinct(&inputs, &outputs)?;
        // A missing or damaged reference fails before the work, not after.
        let reference = a.reference.as_deref().map(Image::read_png).transpose()?;
        let job = Job::new(a)?;
        if let Some(l) = &job.loaded {
            // The files a header led to (an .img, a raw data file) are inputs too.
            let read: Vec<(&str, &Path)> =
                l.files.iter().map(|p| ("--input", p.as_path())).collect();
            distinct(&read, &outputs)?;
        }
        Ok(Prepared {
            job,
            output,
            turntable,
            reference,
            display,
        })
    }

    /// Writes the image (and the turntable), the statistics (with `extra`
    /// entries) and the scene file of the render `r`, timed `times`.
    pub(crate) fn deliver(
        &self,
        a: &RenderArgs,
        (r, times, plan): (&Rendered, &[f64], &Plan),
        scene_file: Option<String>,
        extra: serde_json::Map<String, serde_json::Value>,
    ) -> Result<()> {
        let (job, output, turntable) = (&self.job, &self.output, &self.turntable);
        let rendered = (job.scene.width, job.scene.height);
        let (width, height) = self.display.unwrap_or(rendered);
        // The 8-bit image as shown: magnified from --render-size.
        let shown = |f: &Rendered| match self.display {
            Some(size) => f.image.magnified(size, job.threads),
            None => Ok(f.image.clone()),
        };
        let start = std::time::Instant::now();
        let image = shown(r)?;
        // A frame's time includes its magnification (timed once, the same
        // work every frame).
        let magnify_ms = match self.display {
            Some(_) => start.elapsed().as_secs_f64() * 1e3,
            None => 0.0,
        };
        let times: Vec<f64> = times.iter().map(|t| t + magnify_ms).collect();
        let median = times[times.len() / 2];
        let error = self
            .reference
            .as_ref()
            .map(|reference| compare(&image, reference))
            .transpose()?;
        let kernel = job.scene.kernel;
        let bg = job.scene.background;
        let encode = |f: &Rendered, image: &Image, path: &Path| match (a.alpha, a.bits) {
            (true, bits) => Image::png_rgba((width, height), (&f.linear, &f.alpha), bg, bits, path),
            (false, 16) => Image::png16(width, height, &f.linear, path),
            _ => image.png(path),
        };
        let mut out = Outputs::new();
        if a.orbit == 0 {
            out.stage(output, &encode(r, &image, output)?)?;
        } else {
            // Frame k at azimuth + 360° k/N; frame 0 is the render above.
            out.stage(&turntable[0], &encode(r, &image, &turntable[0])?)?;
            let mut images = vec![image];
            for (k, path) in turntable.iter().enumerate().skip(1) {
                let mut s = job.scene.clone();
                s.camera.azimuth += 360.0 * k as f64 / a.orbit as f64;
                let (f, ..) = job.render(&s, a.numeric, 1, Some("orbit"))?;
                let image = shown(&f)?;
                out.stage(path, &encode(&f, &image, path)?)?;
                images.push(image);
            }
            out.stage(output, &Image::apng(&images, 40, output)?)?;
        }
        if let Some(path) = &a.stats {
            let mut json = serde_json::json!({
                "method": method_name(a.method),
                "kernel": kernel_name(kernel),
                "numeric": a.numeric.name(),
                "width": width,
                "height": height,
                "render_width": rendered.0,
                "render_height": rendered.1,
                "sheet_res": plan.sheet_res(),
                "preintegration": job.scene.preintegration.unwrap_or(0),
                "stride": job.scene.stride,
                "planes": plan.planes(),
                "threads": job.threads,
                "time_ms": median,
                "times_ms": times,
                "magnify_ms": magnify_ms,
                "splats": r.stats.splats,
                "sheet_samples": r.stats.sheet_samples,
                "ray_samples": r.stats.ray_samples,
                "pixel_visits": r.stats.pixel_visits,
                "saturations": r.stats.saturations,
                "error": error,
            });
            if let Some(map) = json.as_object_mut() {
                map.extend(extra);
            }
            let text = serde_json::to_string_pretty(&json).map_err(Error::usage)?;
            out.stage(path, (text + "\n").as_bytes())?;
        }
        if let (Some(path), Some(text)) = (&a.write_json, scene_file) {
            out.stage(path, text.as_bytes())?;
        }
        out.commit()?;
        let magnified = self.display.map_or(String::new(), |_| {
            format!(" (rendered at {}x{}, magnified)", rendered.0, rendered.1)
        });
        eprintln!(
            "{}: {}x{}{} {}{} {} {} in {:.1} ms (median of {}), {} splats, {} sheet samples{}",
            output.display(),
            width,
            height,
            magnified,
            method_name(a.method),
            qualifiers(&job.scene),
            kernel_name(kernel),
            a.numeric.name(),
            median,
            times.len(),
            r.stats.splats,
            r.stats.sheet_samples,
            error.map_or(String::new(), |e| format!(", mean error {:.3}", e.mean_abs)),
        );
        Ok(())
    }
}

/// What the log line adds to the method's name: ", a plane every 2 slices,
/// pre-integrated 64²," (nothing for the thesis's one sample per slab at
/// every slice).
fn qualifiers(s: &hisplat_core::Scene) -> String {
    let stride = (s.stride > 1).then(|| format!("a plane every {} slices", s.stride));
    let segments = s.preintegration.map(|n| format!("pre-integrated {n}²"));
    let said: Vec<String> = [stride, segments].into_iter().flatten().collect();
    if said.is_empty() {
        String::new()
    } else {
        format!(", {},", said.join(", "))
    }
}

/// `turn.png`'s frame `k`: `turn-007.png` beside it.
fn numbered(output: &Path, k: u32) -> PathBuf {
    let stem = output.file_stem().unwrap_or_default().to_string_lossy();
    let ext = output
        .extension()
        .map_or("png".into(), |e| e.to_string_lossy());
    output.with_file_name(format!("{stem}-{k:03}.{ext}"))
}
