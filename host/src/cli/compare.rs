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
            if let Some(note) = fit_note(img, first) {
                eprintln!("{}: {note}", p.display());
            }
        }
    }
    let sheet = crate::image::contact_sheet(&all, cols);
    output::write(out, &sheet.png(out)?)
}

/// What happens to `img` in a cell the size of `first`, when it does not
/// fit exactly.
fn fit_note(img: &Image, first: &Image) -> Option<String> {
    let (w, h) = (first.width, first.height);
    if (img.width, img.height) == (w, h) {
        return None;
    }
    let what = if img.width > w || img.height > h {
        "cropped"
    } else {
        "padded with black"
    };
    Some(format!(
        "{}x{}, shown in a {w}x{h} cell (the first image's size): {what}",
        img.width, img.height
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn images_that_do_not_fit_their_cell_are_reported() {
        let first = Image::new(8, 8);
        assert_eq!(fit_note(&Image::new(8, 8), &first), None);
        assert!(fit_note(&Image::new(9, 8), &first)
            .unwrap()
            .contains("cropped"));
        assert!(fit_note(&Image::new(4, 4), &first)
            .unwrap()
            .contains("padded"));
    }
}
