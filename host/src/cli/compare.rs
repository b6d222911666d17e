//! `hisplat compare`.

use crate::error::Result;
use crate::{compare, Image};

pub(crate) fn run_compare(
    a: &std::path::Path,
    b: &std::path::Path,
    diff: Option<&std::path::Path>,
) -> Result<()> {
    let (ia, ib) = (Image::read_png(a)?, Image::read_png(b)?);
    let e = compare(&ia, &ib)?;
    say!(
        "mean_abs {:.4} max_abs {:.0} rmse {:.4}",
        e.mean_abs,
        e.max_abs,
        e.rmse
    );
    if let Some(p) = diff {
        let (img, gain) = crate::metrics::difference(&ia, &ib)?;
        img.write_png(p)?;
        eprintln!("{}: differences × {gain:.1}", p.display());
    }
    Ok(())
}
