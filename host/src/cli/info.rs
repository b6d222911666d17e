//! `hisplat info`.

use hisplat_core::{Method, Plan, Scene, Shading};

use super::args::parse_size;
use crate::error::Result;
use crate::files;
use crate::scene::{parse_tf, RIPPLES_TF};

pub(crate) fn run_info(file: &std::path::Path, size: &str) -> Result<()> {
    let v = files::load(file, None)?;
    let (w, h) = parse_size(size)?;
    let kind = match &v.data {
        files::Data::U8(_) => "u8",
        files::Data::U16(_) => "u16",
        files::Data::F32(_) => "f32 (converted)",
    };
    say!("{}", file.display());
    say!(
        "  dimensions {} x {} x {}   spacing {:.4} {:.4} {:.4}   samples {}",
        v.dims[0],
        v.dims[1],
        v.dims[2],
        v.spacing[0],
        v.spacing[1],
        v.spacing[2],
        kind
    );
    say!(
        "  range {} .. {}   non-finite {}",
        v.range().0,
        v.range().1,
        v.non_finite
    );
    let window = v
        .default_window()
        .map_or("0,255 (the type's range)".to_string(), |(lo, hi)| {
            format!("{lo},{hi} (the data range)")
        });
    let orient = match &v.orientation {
        Some(o) => match o.aligned() {
            Ok(_) => format!(
                "{} (from its {}; rendered in RAS)",
                o.code().unwrap_or_default(),
                o.from
            ),
            Err(why) => format!(
                "{why} (from its {}; --orientation stored to render)",
                o.from
            ),
        },
        None => "none stated (rendered as stored, taken as RAS)".to_string(),
    };
    say!("  default window {window}   orientation {orient}");
    // The sorted values as (value, count) runs: a histogram for integer
    // samples (a mapped volume larger than memory is counted, not copied),
    // a sorted copy of the finite floats.
    let runs: Vec<(f32, usize)> = match &v.data {
        files::Data::U8(d) => histogram(d.iter().map(|&x| x as usize), 1 << 8),
        files::Data::U16(d) => histogram(d.iter().map(|&x| x as usize), 1 << 16),
        files::Data::F32(d) => {
            let mut sorted: Vec<f32> = d.iter().copied().filter(|x| x.is_finite()).collect();
            sorted.sort_by(f32::total_cmp);
            sorted
                .chunk_by(|a, b| a == b)
                .map(|r| (r[0], r.len()))
                .collect()
        }
    };
    let total: usize = runs.iter().map(|r| r.1).sum();
    let pct = |p: f64| {
        let k = ((total.max(1) - 1) as f64 * p) as usize;
        let mut seen = 0;
        for &(x, c) in &runs {
            seen += c;
            if seen > k {
                return x;
            }
        }
        0.0
    };
    say!(
        "  percentiles 1% {}  50% {}  99% {}",
        pct(0.01),
        pct(0.5),
        pct(0.99)
    );
    let (lo, hi) = v.range();
    let mut bins = [0usize; 10];
    for &(x, c) in &runs {
        let t = if hi > lo { (x - lo) / (hi - lo) } else { 0.0 };
        bins[((t * 10.0) as usize).min(9)] += c;
    }
    let top = bins.iter().copied().max().unwrap_or(1).max(1);
    for (i, b) in bins.iter().enumerate() {
        let from = lo + (hi - lo) * i as f32 / 10.0;
        say!("  {:>12.4} {:>10} {}", from, b, "#".repeat(b * 40 / top));
    }
    let scene = Scene::new(Method::Complete, parse_tf(RIPPLES_TF)?);
    let mut s = scene;
    s.width = w;
    s.height = h;
    s.shading = Some(Shading::default());
    let plan = Plan::new(&s, v.dims, v.spacing)?;
    for rows in [h, 16] {
        let m = plan.memory(w, rows.min(h))?;
        say!(
            "  complete, shaded, {w}x{h}, tiles of {w}x{}: tables {} + work {} elements ({} KiB in f32)",
            rows.min(h),
            m.tables(),
            m.work(),
            (m.tables() + m.work()) * 4 / 1024
        );
    }
    Ok(())
}

/// The values that occur among `values` (each below `n`), ascending, with
/// their counts.
fn histogram(values: impl Iterator<Item = usize>, n: usize) -> Vec<(f32, usize)> {
    let mut counts = vec![0usize; n];
    for v in values {
        counts[v] += 1;
    }
    (counts.iter().enumerate())
        .filter(|(_, &c)| c > 0)
        .map(|(v, &c)| (v as f32, c))
        .collect()
}
