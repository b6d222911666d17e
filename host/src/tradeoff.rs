//! Speed against accuracy: the variants of a scene that `hisplat tradeoff`
//! renders, their Pareto front, and the CSV, SVG plot and contact sheet it
//! writes.

use std::fmt::Write as _;

use hisplat_core::{Classify, Method, Scene, Splat};

use crate::frame::Numeric;
use crate::image::Image;

/// One way to render the scene.
#[derive(Clone, Debug)]
pub struct Variant {
    /// A short name (`complete k=1`, `raycast L=0.5`, …).
    pub label: String,
    /// The scene.
    pub scene: Scene,
    /// The numeric type.
    pub numeric: Numeric,
}

/// The variants of `base` measured: each method and its knobs (ray step,
/// intermediate planes, sheet resolution, per-voxel splatting, per-sheet
/// classification, pre-integration, fixed point, early termination). The
/// kernel stays the base's, so one reference serves all.
pub fn variants(base: &Scene) -> Vec<Variant> {
    let mut v = Vec::new();
    let mut add = |label: String, f: &dyn Fn(&mut Scene), numeric: Numeric| {
        let mut s = base.clone();
        f(&mut s);
        v.push(Variant {
            label,
            scene: s,
            numeric,
        });
    };
    for l in [1.0, 0.5, 0.25] {
        add(
            format!("raycast L={l}"),
            &|s| {
                s.method = Method::Raycast;
                s.step = l;
            },
            Numeric::F32,
        );
    }
    add(
        "raycast L=0.5 early-termination".into(),
        &|s| {
            s.method = Method::Raycast;
            s.step = 0.5;
            s.early_termination = 0.01;
        },
        Numeric::F32,
    );
    add(
        "standard".into(),
        &|s| {
            s.method = Method::Standard;
            s.splat = Splat::PerVoxel;
        },
        Numeric::F32,
    );
    add("fast".into(), &|s| s.method = Method::Fast, Numeric::F32);
    for k in [0, 2, 4] {
        add(
            format!(
                "complete k={}",
                if k == 0 { "auto".into() } else { k.to_string() }
            ),
            &|s| {
                s.method = Method::Complete;
                s.sheet_res = k;
            },
            Numeric::F32,
        );
    }
    add(
        "complete per-voxel".into(),
        &|s| {
            s.method = Method::Complete;
            s.splat = Splat::PerVoxel;
        },
        Numeric::F32,
    );
    add(
        "complete classify-sheet".into(),
        &|s| {
            s.method = Method::Complete;
            s.classify = Classify::Sheet;
        },
        Numeric::F32,
    );
    add(
        "complete pre-integrated".into(),
        &|s| {
            s.method = Method::Complete;
            s.preintegration = Some(128);
        },
        Numeric::F32,
    );
    add(
        "complete fixed".into(),
        &|s| s.method = Method::Complete,
        Numeric::Fixed,
    );
    for m in [2, 4, 8] {
        add(
            format!("intermediate M={m}"),
            &|s| {
                s.method = Method::Intermediate;
                s.slices = m;
            },
            Numeric::F32,
        );
    }
    v
}

/// A measured variant.
#[derive(Clone, Debug)]
pub struct Row {
    /// The variant's label.
    pub label: String,
    /// Median time (ms).
    pub time_ms: f64,
    /// Mean absolute error against the reference (0–255).
    pub mean_abs: f64,
    /// Largest absolute error.
    pub max_abs: f64,
    /// Root mean square error.
    pub rmse: f64,
}

/// Which rows are on the Pareto front (no other row is both faster and at
/// least as accurate, or as fast and more accurate).
pub fn pareto(rows: &[Row]) -> Vec<bool> {
    rows.iter()
        .map(|r| {
            !rows.iter().any(|o| {
                (o.time_ms < r.time_ms && o.mean_abs <= r.mean_abs)
                    || (o.time_ms <= r.time_ms && o.mean_abs < r.mean_abs)
            })
        })
        .collect()
}

/// The rows as CSV.
pub fn csv(rows: &[Row], front: &[bool]) -> String {
    let mut s = String::from("variant,time_ms,mean_abs,max_abs,rmse,pareto\n");
    for (r, f) in rows.iter().zip(front) {
        writeln!(
            s,
            "{},{:.3},{:.4},{:.1},{:.4},{}",
            r.label, r.time_ms, r.mean_abs, r.max_abs, r.rmse, f
        )
        .unwrap();
    }
    s
}

/// Error against time (log–log), the Pareto front joined and labelled.
pub fn svg(rows: &[Row], front: &[bool], title: &str) -> String {
    let (w, h, m) = (760.0, 480.0, 70.0);
    let pos = |v: f64| v.max(1e-3).log10();
    let (t0, t1) = bounds(rows.iter().map(|r| pos(r.time_ms)));
    let (e0, e1) = bounds(rows.iter().map(|r| pos(r.mean_abs)));
    let x = |t: f64| m + (pos(t) - t0) / (t1 - t0) * (w - 2.0 * m);
    let y = |e: f64| h - m - (pos(e) - e0) / (e1 - e0) * (h - 2.0 * m);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"11\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <text x=\"{}\" y=\"24\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n\
         <line x1=\"{m}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/>\n\
         <line x1=\"{m}\" y1=\"{m}\" x2=\"{m}\" y2=\"{}\" stroke=\"black\"/>\n\
         <text x=\"{}\" y=\"{}\" text-anchor=\"middle\">time per frame (ms, log)</text>\n\
         <text x=\"18\" y=\"{}\" transform=\"rotate(-90 18 {})\" text-anchor=\"middle\">mean abs error vs f64 reference (log)</text>\n",
        w / 2.0,
        escape(title),
        h - m,
        w - m,
        h - m,
        h - m,
        w / 2.0,
        h - 20.0,
        h / 2.0,
        h / 2.0
    );
    for d in decades(t0, t1) {
        let px = m + (d - t0) / (t1 - t0) * (w - 2.0 * m);
        writeln!(
            s,
            "<text x=\"{px:.1}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
            h - m + 16.0,
            10f64.powf(d)
        )
        .unwrap();
    }
    for d in decades(e0, e1) {
        let py = h - m - (d - e0) / (e1 - e0) * (h - 2.0 * m);
        writeln!(
            s,
            "<text x=\"{}\" y=\"{py:.1}\" text-anchor=\"end\">{}</text>",
            m - 6.0,
            10f64.powf(d)
        )
        .unwrap();
    }
    let mut line: Vec<(f64, f64)> = rows
        .iter()
        .zip(front)
        .filter(|(_, f)| **f)
        .map(|(r, _)| (x(r.time_ms), y(r.mean_abs)))
        .collect();
    line.sort_by(|a, b| a.0.total_cmp(&b.0));
    let pts: Vec<String> = line.iter().map(|(a, b)| format!("{a:.1},{b:.1}")).collect();
    writeln!(
        s,
        "<polyline points=\"{}\" fill=\"none\" stroke=\"#d33\" stroke-width=\"1.5\"/>",
        pts.join(" ")
    )
    .unwrap();
    for (r, f) in rows.iter().zip(front) {
        let (px, py) = (x(r.time_ms), y(r.mean_abs));
        let colour = if *f { "#d33" } else { "#357" };
        writeln!(
            s,
            "<circle cx=\"{px:.1}\" cy=\"{py:.1}\" r=\"4\" fill=\"{colour}\"/><text x=\"{:.1}\" y=\"{:.1}\" fill=\"{colour}\">{}</text>",
            px + 6.0,
            py - 4.0,
            escape(&r.label)
        )
        .unwrap();
    }
    s + "</svg>\n"
}

fn bounds(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v {
        lo = lo.min(x);
        hi = hi.max(x);
    }
    if lo >= hi || lo.is_nan() || hi.is_nan() {
        (lo - 0.5, lo + 0.5)
    } else {
        let pad = (hi - lo) * 0.08;
        (lo - pad, hi + pad)
    }
}

fn decades(lo: f64, hi: f64) -> impl Iterator<Item = f64> {
    (lo.ceil() as i32..=hi.floor() as i32).map(|d| d as f64)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The images side by side, `cols` to a row, in the order given.
pub fn contact_sheet(images: &[Image], cols: usize) -> Image {
    let cols = cols.max(1);
    let (w, h) = images.first().map_or((1, 1), |i| (i.width, i.height));
    let rows = images.len().div_ceil(cols).max(1);
    let mut out = Image::new(w * cols as u32, h * rows as u32);
    for (k, img) in images.iter().enumerate() {
        let (ox, oy) = ((k % cols) as u32 * w, (k / cols) as u32 * h);
        for y in 0..img.height.min(h) {
            for x in 0..img.width.min(w) {
                let src = 3 * (y * img.width + x) as usize;
                let dst = 3 * ((oy + y) * out.width + ox + x) as usize;
                out.rgb[dst..dst + 3].copy_from_slice(&img.rgb[src..src + 3]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(label: &str, t: f64, e: f64) -> Row {
        Row {
            label: label.into(),
            time_ms: t,
            mean_abs: e,
            max_abs: 0.0,
            rmse: 0.0,
        }
    }

    #[test]
    fn the_pareto_front_keeps_only_undominated_points() {
        let rows = [
            row("a", 1.0, 5.0),
            row("b", 2.0, 1.0),
            row("c", 3.0, 2.0),
            row("d", 1.0, 6.0),
            row("e", 10.0, 0.1),
        ];
        assert_eq!(pareto(&rows), vec![true, true, false, false, true]);
        let svg = svg(&rows, &pareto(&rows), "t <x>");
        assert!(svg.contains("<polyline") && svg.contains("t &lt;x&gt;"));
        assert!(csv(&rows, &pareto(&rows)).lines().count() == 6);
    }

    #[test]
    fn contact_sheet_tiles_in_order() {
        let mut a = Image::new(2, 1);
        a.rgb = vec![1, 1, 1, 2, 2, 2];
        let mut b = Image::new(2, 1);
        b.rgb = vec![3, 3, 3, 4, 4, 4];
        let s = contact_sheet(&[a.clone(), b, a], 2);
        assert_eq!((s.width, s.height), (4, 2));
        assert_eq!(&s.rgb[..12], &[1, 1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4]);
        assert_eq!(&s.rgb[12..18], &[1, 1, 1, 2, 2, 2]);
    }
}
