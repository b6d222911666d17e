//! `hisplat compare` and `hisplat montage`.

use std::path::{Path, PathBuf};

use crate::error::Result;
use crate::output::{self, distinct};
use crate::{compare, Image};

pub(crate) fn run_compare(a: &Path, b: &Path, diff: Option<&Path>) -> Result<()> {
    let outputs: Vec<(&str, &Path)> = diff.map(|p| ("--diff", p)).into_iter().collect();
    distinct(&[("image", a), ("image", b)], &outputs)?;
    let (ia, ib) = (Image::read_png(a)?, Image::read_png(b)?);
    let e = compare(&ia, &ib)?;
    if let Some(p) = diff {
        let (img, gain) = crate::metrics::difference(&ia, &ib)?;
        img.write_png(p)?;
        eprintln!("{}: differences × {gain:.1}", p.display());
    }
    say!(
        "mean_abs {:.4} max_abs {:.0} rmse {:.4}",
        e.mean_abs,
        e.max_abs,
        e.rmse
    );
    Ok(())
}

pub(crate) fn run_montage(images: &[PathBuf], cols: usize, out: &Path) -> Result<()> {
    let inputs: Vec<(&str, &Path)> = images.iter().map(|p| ("image", p.as_path())).collect();
    distinct(&inputs, &[("--output", out)])?;
    let all = images
        .iter()
        .map(|p| Image::read_png(p))
        .collect::<Result<Vec<_>>>()?;
    if let Some(first) = all.first() {
        for (p, img) in images.iter().zip(&all) {
            if (img.width, img.height) != (first.width, first.height) {
                eprintln!(
                    "{}: {}x{}, shown in a {}x{} cell (the first image's size): {}",
                    p.display(),
                    img.width,
                    img.height,
                    first.width,
                    first.height,
                    if img.width > first.width || img.height > first.height {
                        "cropped"
                    } else {
                        "padded with black"
                    }
                );
            }
        }
    }
    let sheet = crate::image::contact_sheet(&all, cols);
    output::write(out, &sheet.png(out)?)
}
