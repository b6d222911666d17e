//! Speed against accuracy: the variants of a scene that `hisplat tradeoff`
//! renders, their Pareto front, and the CSV, SVG plot and contact sheet it
//! writes.

use std::fmt::Write as _;

use hisplat_core::wavelet::Wavelet;
use hisplat_core::{Classify, Kernel, Levels, Method, Scene, Splat};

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
    /// For [`Method::Wavelet`]: the volume is compressed with this family
    /// and levels, keeping this fraction of the coefficients.
    pub coding: Option<Coding>,
}

/// How a wavelet variant compresses the volume.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coding {
    /// The family.
    pub wavelet: Wavelet,
    /// Decomposition levels.
    pub levels: u32,
    /// Fraction of the coefficients kept (1 = lossless).
    pub keep: f64,
}

/// The variants of `base` measured: each method and its knobs (ray step,
/// intermediate planes, sheet resolution, kernel, per-voxel splatting,
/// per-sheet classification, pre-integration, fixed point, the micromath
/// backend, early termination and, when every side of `dims` divides by
/// 2³, wavelet splatting at several retained fractions on both paths).
/// Each is measured against the f64 reference with its own kernel.
pub fn variants(base: &Scene, dims: [usize; 3]) -> Vec<Variant> {
    let mut v = Vec::new();
    let mut add = |label: String, f: &dyn Fn(&mut Scene), numeric: Numeric| {
        let mut s = base.clone();
        f(&mut s);
        v.push(Variant {
            label,
            scene: s,
            numeric,
            coding: None,
        });
    };
    for l in [1.0, 0.5, 0.25] {
        add(
            format!("raycast L={l}"),
            &|s| {
                s.method = Method::Raycast { step: l };
            },
            Numeric::F32,
        );
    }
    add(
        "raycast L=0.5 early-termination".into(),
        &|s| {
            s.method = Method::Raycast { step: 0.5 };
            s.early_termination = 0.01;
        },
        Numeric::F32,
    );
    add(
        "standard".into(),
        &|s| {
            s.method = Method::STANDARD;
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
    add(
        "complete f32-micromath".into(),
        &|s| s.method = Method::Complete,
        Numeric::Micromath,
    );
    for (name, k) in [
        ("cubic", Kernel::Cubic),
        ("catmull-rom", Kernel::CatmullRom),
    ] {
        if k != base.kernel {
            add(
                format!("complete {name}"),
                &|s| {
                    s.method = Method::Complete;
                    s.kernel = k;
                },
                Numeric::F32,
            );
        }
    }
    for m in [2, 4, 8] {
        add(
            format!("intermediate M={m}"),
            &|s| {
                s.method = Method::Intermediate { slices: m };
            },
            Numeric::F32,
        );
    }
    let levels = 3;
    if dims.iter().all(|&n| n >= 8 && n % (1 << levels) == 0) {
        for (keep, splat) in [
            (1.0, Splat::Separable),
            (0.2, Splat::Separable),
            (0.05, Splat::Separable),
            (0.05, Splat::PerVoxel),
        ] {
            let mut s = base.clone();
            s.method = Method::Wavelet(Levels::all(Wavelet::BSpline2, levels));
            s.splat = splat;
            let path = if splat == Splat::PerVoxel {
                " per-voxel"
            } else {
                ""
            };
            v.push(Variant {
                label: format!("wavelet keep={keep}{path}"),
                scene: s,
                numeric: Numeric::F32,
                coding: Some(Coding {
                    wavelet: Wavelet::BSpline2,
                    levels,
                    keep,
                }),
            });
        }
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
    /// Mean absolute error against the closed-form reference, for phantoms
    /// that have one (ripples).
    pub analytic_mean_abs: Option<f64>,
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
    let mut s = String::from("variant,time_ms,mean_abs,max_abs,rmse,pareto,analytic_mean_abs\n");
    for (r, f) in rows.iter().zip(front) {
        let analytic = r
            .analytic_mean_abs
            .map_or(String::new(), |e| format!("{e:.4}"));
        writeln!(
            s,
            "{},{:.3},{:.4},{:.1},{:.4},{},{analytic}",
            r.label, r.time_ms, r.mean_abs, r.max_abs, r.rmse, f
        )
        .unwrap();
    }
    s
}

/// The geometry of the error-against-time plot (log–log), shared by the
/// SVG and the PNG so both show the same picture.
struct Axes {
    t: (f64, f64),
    e: (f64, f64),
}

impl Axes {
    const W: f64 = 760.0;
    const H: f64 = 480.0;
    const M: f64 = 70.0;

    fn new(rows: &[Row]) -> Self {
        Axes {
            t: bounds(rows.iter().map(|r| log(r.time_ms))),
            e: bounds(rows.iter().map(|r| log(r.mean_abs))),
        }
    }

    /// Pixel x of a decade exponent of time.
    fn x_log(&self, d: f64) -> f64 {
        Self::M + (d - self.t.0) / (self.t.1 - self.t.0) * (Self::W - 2.0 * Self::M)
    }

    /// Pixel y of a decade exponent of error.
    fn y_log(&self, d: f64) -> f64 {
        Self::H - Self::M - (d - self.e.0) / (self.e.1 - self.e.0) * (Self::H - 2.0 * Self::M)
    }

    fn point(&self, r: &Row) -> (f64, f64) {
        (self.x_log(log(r.time_ms)), self.y_log(log(r.mean_abs)))
    }

    /// The Pareto front's points, left to right.
    fn front(&self, rows: &[Row], front: &[bool]) -> Vec<(f64, f64)> {
        let mut line: Vec<(f64, f64)> = rows
            .iter()
            .zip(front)
            .filter(|(_, f)| **f)
            .map(|(r, _)| self.point(r))
            .collect();
        line.sort_by(|a, b| a.0.total_cmp(&b.0));
        line
    }
}

fn log(v: f64) -> f64 {
    v.max(1e-3).log10()
}

const X_LABEL: &str = "time per frame (ms, log)";
const Y_LABEL: &str = "mean abs error vs f64 reference (log)";

/// Error against time (log–log), the Pareto front joined and labelled.
pub fn svg(rows: &[Row], front: &[bool], title: &str) -> String {
    let ax = Axes::new(rows);
    let (w, h, m) = (Axes::W, Axes::H, Axes::M);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"11\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <text x=\"{}\" y=\"24\" text-anchor=\"middle\" font-size=\"14\">{}</text>\n\
         <line x1=\"{m}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/>\n\
         <line x1=\"{m}\" y1=\"{m}\" x2=\"{m}\" y2=\"{}\" stroke=\"black\"/>\n\
         <text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{X_LABEL}</text>\n\
         <text x=\"18\" y=\"{}\" transform=\"rotate(-90 18 {})\" text-anchor=\"middle\">{Y_LABEL}</text>\n",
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
    for d in decades(ax.t.0, ax.t.1) {
        writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
            ax.x_log(d),
            h - m + 16.0,
            10f64.powf(d)
        )
        .unwrap();
    }
    for d in decades(ax.e.0, ax.e.1) {
        writeln!(
            s,
            "<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            m - 6.0,
            ax.y_log(d),
            10f64.powf(d)
        )
        .unwrap();
    }
    let pts: Vec<String> = ax
        .front(rows, front)
        .iter()
        .map(|(a, b)| format!("{a:.1},{b:.1}"))
        .collect();
    writeln!(
        s,
        "<polyline points=\"{}\" fill=\"none\" stroke=\"#d33\" stroke-width=\"1.5\"/>",
        pts.join(" ")
    )
    .unwrap();
    for (r, f) in rows.iter().zip(front) {
        let (px, py) = ax.point(r);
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

/// The same plot as [`svg`], rasterised (embedded-graphics' built-in
/// fonts, so it needs no font files).
pub fn png(rows: &[Row], front: &[bool], title: &str) -> Image {
    use embedded_graphics::mono_font::{ascii::FONT_6X10, ascii::FONT_7X13, MonoTextStyle};
    use embedded_graphics::pixelcolor::Rgb888;
    use embedded_graphics::prelude::*;
    use embedded_graphics::primitives::{Circle, Line, Polyline, PrimitiveStyle};
    use embedded_graphics::text::{Alignment, Text};

    let ax = Axes::new(rows);
    let (w, h, m) = (Axes::W, Axes::H, Axes::M);
    let mut img = Image::new(w as u32, h as u32);
    img.rgb.fill(255);
    let p = |x: f64, y: f64| Point::new(x.round() as i32, y.round() as i32);
    let black = Rgb888::BLACK;
    let (red, blue) = (Rgb888::new(0xdd, 0x33, 0x33), Rgb888::new(0x33, 0x55, 0x77));
    let small = |c| MonoTextStyle::new(&FONT_6X10, c);
    let text = |img: &mut Image, s: &str, at: Point, style, align| {
        let _ = Text::with_alignment(s, at, style, align).draw(img);
    };
    let axis = PrimitiveStyle::with_stroke(black, 1);
    let _ = Line::new(p(m, h - m), p(w - m, h - m))
        .into_styled(axis)
        .draw(&mut img);
    let _ = Line::new(p(m, m), p(m, h - m))
        .into_styled(axis)
        .draw(&mut img);
    let title_style = MonoTextStyle::new(&FONT_7X13, black);
    text(
        &mut img,
        title,
        p(w / 2.0, 24.0),
        title_style,
        Alignment::Center,
    );
    text(
        &mut img,
        X_LABEL,
        p(w / 2.0, h - 20.0),
        small(black),
        Alignment::Center,
    );
    text(
        &mut img,
        Y_LABEL,
        p(m - 40.0, m - 14.0),
        small(black),
        Alignment::Left,
    );
    let ticks = decades(ax.t.0, ax.t.1)
        .map(|d| (d, p(ax.x_log(d), h - m + 16.0), Alignment::Center))
        .chain(
            decades(ax.e.0, ax.e.1).map(|d| (d, p(m - 6.0, ax.y_log(d) + 3.0), Alignment::Right)),
        );
    for (d, at, align) in ticks {
        text(
            &mut img,
            &format!("{}", 10f64.powf(d)),
            at,
            small(black),
            align,
        );
    }
    let line: Vec<Point> = ax
        .front(rows, front)
        .iter()
        .map(|&(x, y)| p(x, y))
        .collect();
    let _ = Polyline::new(&line)
        .into_styled(PrimitiveStyle::with_stroke(red, 2))
        .draw(&mut img);
    for (r, f) in rows.iter().zip(front) {
        let (x, y) = ax.point(r);
        let c = if *f { red } else { blue };
        let _ = Circle::with_center(p(x, y), 8)
            .into_styled(PrimitiveStyle::with_fill(c))
            .draw(&mut img);
        text(
            &mut img,
            &r.label,
            p(x + 6.0, y - 4.0),
            small(c),
            Alignment::Left,
        );
    }
    img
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
            analytic_mean_abs: None,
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
        // The raster plot has the front in red where the SVG has it.
        let img = png(&rows, &pareto(&rows), "t");
        let ax = Axes::new(&rows);
        let (x, y) = ax.point(&rows[1]);
        let i = 3 * (y.round() as usize * img.width as usize + x.round() as usize);
        assert_eq!(&img.rgb[i..i + 3], &[0xdd, 0x33, 0x33]);
        let (x, y) = ax.point(&rows[2]);
        let i = 3 * (y.round() as usize * img.width as usize + x.round() as usize);
        assert_eq!(&img.rgb[i..i + 3], &[0x33, 0x55, 0x77]);
        assert!(csv(&rows, &pareto(&rows)).lines().count() == 6);
    }

    #[test]
    fn wavelet_variants_only_where_the_volume_divides() {
        let base = crate::scene::ripples_scene(Method::Complete, 8, 8);
        let with = variants(&base, [64; 3]);
        let without = variants(&base, [41; 3]);
        assert_eq!(with.len() - without.len(), 4);
        assert!(without.iter().all(|v| v.coding.is_none()));
        for v in with.iter().filter(|v| v.coding.is_some()) {
            let levels = match v.scene.method {
                Method::Wavelet(l) => Some(l.levels),
                _ => None,
            };
            assert_eq!(levels, v.coding.map(|c| c.levels), "{}", v.label);
        }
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
