//! `hisplat tradeoff`: every method and knob timed and measured.

use hisplat_core::sparse::Sparse;
use hisplat_core::{Kernel, Scene};

use std::path::Path;

use super::args::RenderArgs;
use super::job::Job;
use crate::error::{Error, Result};
use crate::output::{distinct, Outputs};
use crate::progress::Progress;
use crate::scene::{kernel_name, reference_of};
use crate::{compare, wavelets, Image, Numeric};

pub(crate) fn run_tradeoff(a: &RenderArgs) -> Result<()> {
    ignored_flags(a)?;
    use crate::image::labelled_sheet;
    use crate::plot::{png, svg};
    use crate::tradeoff::{csv, pareto, variants, Row};
    let dir = &folder(a.output.as_deref());
    const FILES: [&str; 6] = [
        "reference.png",
        "analytic.png",
        "tradeoff.csv",
        "tradeoff.svg",
        "tradeoff.png",
        "contact.png",
    ];
    let paths = FILES.map(|f| dir.join(f));
    let outputs: Vec<(&str, &Path)> = paths.iter().map(|p| ("--output", p.as_path())).collect();
    let mut inputs: Vec<(&str, &Path)> = Vec::new();
    inputs.extend(a.input.as_deref().map(|p| ("--input", p)));
    inputs.extend(a.json.as_deref().map(|p| ("--json", p)));
    distinct(&inputs, &outputs)?;
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let job = Job::new(a)?;
    if let Some(l) = &job.loaded {
        let read: Vec<(&str, &Path)> = l.files.iter().map(|p| ("--input", p.as_path())).collect();
        distinct(&read, &outputs)?;
    }
    // Everything is written together at the end.
    let mut out = Outputs::new();
    let mut stage = |i: usize, bytes: &[u8]| out.stage(&paths[i], bytes);
    // One f64 reference per kernel (docs/DESIGN.md: the same kernel).
    let mut references: Vec<(Kernel, Image)> = Vec::new();
    let mut reference_for = |scene: &Scene| -> Result<Image> {
        if let Some((_, image)) = references.iter().find(|(k, _)| *k == scene.kernel) {
            return Ok(image.clone());
        }
        eprintln!(
            "reference: ray casting in f64, step 0.05, {} kernel …",
            kernel_name(scene.kernel)
        );
        let (r, _, _) = job.render(&reference_of(scene), Numeric::F64, 1, Some("reference"))?;
        references.push((scene.kernel, r.image.clone()));
        Ok(r.image)
    };
    let reference = reference_for(&job.scene)?;
    stage(0, &reference.png(&paths[0])?)?;
    let analytic = job.render_analytic(&job.scene)?;
    if let Some(r) = &analytic {
        stage(1, &r.image.png(&paths[1])?)?;
        let e = compare(&reference, &r.image)?;
        eprintln!(
            "analytic reference (ray cast through the closed form): the sampled reference is {:.3} from it",
            e.mean_abs
        );
    }
    let dims = job.loaded.as_ref().map_or([0; 3], |l| l.dims);
    let vs = variants(&job.scene, dims);
    let (mut rows, mut images) = (Vec::new(), Vec::new());
    let progress = Progress::new(vs.len() as u64, "tradeoff");
    let mut coded = Vec::new(); // compressed volumes, one per coding
    for (i, v) in vs.iter().enumerate() {
        let repeat = a.repeat.max(3);
        let (r, times, _) = match v.coding {
            None => job.render(&v.scene, v.numeric, repeat, None)?,
            Some(c) => {
                if !coded.iter().any(|(k, _)| *k == c) {
                    let how = wavelets::Drop::Keep(c.keep);
                    coded.push((c, job.compress_with(c.wavelet, c.levels, how)?));
                }
                let bytes = &coded.iter().find(|(k, _)| *k == c).expect("just added").1;
                let coeffs = Sparse::parse(bytes)?;
                job.render_input(&v.scene, coeffs.into(), v.numeric, repeat, None)?
            }
        };
        // A variant rendered smaller is compared as shown: magnified.
        let image = match v.display {
            Some(size) => r.image.magnified(size, job.threads)?,
            None => r.image,
        };
        // (A magnified variant's reference is the scene's, at the image's
        // size: it keeps the scene's kernel.)
        let reference = reference_for(if v.display.is_some() {
            &job.scene
        } else {
            &v.scene
        })?;
        let e = compare(&image, &reference)?;
        let t = times[times.len() / 2];
        let analytic_mean_abs = match &analytic {
            Some(ar) => Some(compare(&image, &ar.image)?.mean_abs),
            None => None,
        };
        progress.inc();
        progress.println(format!(
            "[{:>2}/{}] {:<34} {:>9.1} ms   mean error {:.3}{}",
            i + 1,
            vs.len(),
            v.label,
            t,
            e.mean_abs,
            analytic_mean_abs.map_or(String::new(), |a| format!("   vs analytic {a:.3}"))
        ));
        rows.push(Row {
            label: v.label.clone(),
            time_ms: t,
            mean_abs: e.mean_abs,
            max_abs: e.max_abs,
            rmse: e.rmse,
            analytic_mean_abs,
        });
        images.push(image);
    }
    progress.finish();
    let front = pareto(&rows);
    stage(2, csv(&rows, &front).as_bytes())?;
    let title = format!(
        "{} {}x{}, az {} el {}, {} threads",
        a.input
            .as_ref()
            .map_or(a.phantom.clone(), |p| p.display().to_string()),
        job.scene.width,
        job.scene.height,
        a.azimuth,
        a.elevation,
        job.threads
    );
    stage(3, svg(&rows, &front, &title).as_bytes())?;
    stage(4, &png(&rows, &front, &title).png(&paths[4])?)?;
    let labels: Vec<String> = rows.iter().map(|r| r.label.clone()).collect();
    stage(5, &labelled_sheet(&images, &labels, 4).png(&paths[5])?)?;
    out.commit()?;
    eprintln!("Pareto front (fastest first):");
    let mut best: Vec<&Row> = rows
        .iter()
        .zip(&front)
        .filter(|(_, f)| **f)
        .map(|(r, _)| r)
        .collect();
    best.sort_by(|x, y| x.time_ms.total_cmp(&y.time_ms));
    for r in best {
        eprintln!(
            "  {:<34} {:>9.1} ms   mean error {:.3}",
            r.label, r.time_ms, r.mean_abs
        );
    }
    eprintln!(
        "wrote {}/tradeoff.csv, tradeoff.svg, tradeoff.png, contact.png (row-major in CSV order), reference.png",
        dir.display()
    );
    Ok(())
}

/// Refuses the render flags that tradeoff has no use for (it writes its own
/// files, times every variant itself and renders one view), instead of
/// ignoring them silently.
fn ignored_flags(a: &RenderArgs) -> Result<()> {
    let given = [
        ("--stats", a.stats.is_some()),
        ("--reference", a.reference.is_some()),
        ("--write-json", a.write_json.is_some()),
        ("--orbit", a.orbit > 0),
        ("--bits", a.bits != 8),
        ("--alpha", a.alpha),
        ("--render-size", a.render_size.is_some()),
    ];
    match given.iter().find(|(_, on)| *on) {
        Some((flag, _)) => Err(Error::usage(format!(
            "tradeoff does not use {flag} (it writes tradeoff.csv, .svg, .png, contact.png and \
             reference.png into its folder)"
        ))),
        None => Ok(()),
    }
}

/// The folder `tradeoff` writes into: `-o DIR`, else `./tradeoff`.
fn folder(output: Option<&Path>) -> std::path::PathBuf {
    output.map_or_else(|| "tradeoff".into(), Path::to_path_buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_folder_is_not_named_like_an_image() {
        assert_eq!(folder(None), Path::new("tradeoff"));
        assert_eq!(folder(Some(Path::new("runs/a"))), Path::new("runs/a"));
        // Without -o, tradeoff gets no file name to turn into a folder.
        use clap::Parser;
        let cli = super::super::Cli::try_parse_from(["hisplat", "tradeoff"]).unwrap();
        let super::super::Command::Tradeoff(a) = cli.command else {
            unreachable!()
        };
        assert_eq!(a.output, None);
    }

    #[test]
    fn render_only_flags_are_refused() {
        use clap::Parser;
        let parse = |extra: &[&str]| {
            let args = [&["hisplat", "tradeoff"][..], extra].concat();
            match super::super::Cli::try_parse_from(args).unwrap().command {
                super::super::Command::Tradeoff(a) => ignored_flags(&a),
                _ => unreachable!(),
            }
        };
        assert!(parse(&[]).is_ok());
        for flag in [
            &["--stats", "s.json"][..],
            &["--orbit", "3"],
            &["--alpha"],
            &["--bits", "16"],
        ] {
            let e = parse(flag).unwrap_err().to_string();
            assert!(e.contains(flag[0]), "{e}");
        }
    }
}
