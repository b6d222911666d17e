//! The speed-against-accuracy plot of `hisplat tradeoff`: log–log, the
//! Pareto front marked, as SVG and as PNG (drawn with embedded-graphics'
//! fonts, no font files).

use std::fmt::Write as _;

use crate::image::Image;
use crate::tradeoff::Row;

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
    /// Where each row's label goes: beside its point, moved down a line
    /// at a time while it would overlap a label placed before it (labels
    /// are 6 px a character, 11 px a line, as the raster font draws them).
    fn labels(&self, rows: &[Row]) -> Vec<(f64, f64)> {
        let mut placed: Vec<(f64, f64, f64)> = Vec::new(); // x, y, width
        let mut order: Vec<usize> = (0..rows.len()).collect();
        order.sort_by(|&i, &j| self.point(&rows[i]).1.total_cmp(&self.point(&rows[j]).1));
        let mut at = vec![(0.0, 0.0); rows.len()];
        for i in order {
            let (px, py) = self.point(&rows[i]);
            let width = 6.0 * rows[i].label.chars().count() as f64;
            let (x, mut y) = (px + 6.0, py - 4.0);
            let hits = |y: f64, placed: &[(f64, f64, f64)]| {
                placed
                    .iter()
                    .any(|&(ox, oy, ow)| x < ox + ow && ox < x + width && (y - oy).abs() < 11.0)
            };
            while hits(y, &placed) {
                y += 11.0;
            }
            placed.push((x, y, width));
            at[i] = (x, y);
        }
        at
    }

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
    for ((r, f), (lx, ly)) in rows.iter().zip(front).zip(ax.labels(rows)) {
        let (px, py) = ax.point(r);
        let colour = if *f { "#d33" } else { "#357" };
        writeln!(
            s,
            "<circle cx=\"{px:.1}\" cy=\"{py:.1}\" r=\"4\" fill=\"{colour}\"/><text x=\"{lx:.1}\" y=\"{ly:.1}\" fill=\"{colour}\">{}</text>",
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
    for ((r, f), (lx, ly)) in rows.iter().zip(front).zip(ax.labels(rows)) {
        let (x, y) = ax.point(r);
        let c = if *f { red } else { blue };
        let _ = Circle::with_center(p(x, y), 8)
            .into_styled(PrimitiveStyle::with_fill(c))
            .draw(&mut img);
        text(&mut img, &r.label, p(lx, ly), small(c), Alignment::Left);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tradeoff::pareto;
    use crate::tradeoff::tests::{five_rows, row};

    #[test]
    fn the_plots_mark_the_front() {
        let rows = five_rows();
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
    }

    /// Points that crowd together get labels that do not overlap.
    #[test]
    fn crowded_labels_do_not_overlap() {
        let rows: Vec<Row> = (0..6)
            .map(|i| row(&format!("variant {i}"), 10.0 + 0.01 * i as f64, 1.0))
            .collect();
        let ax = Axes::new(&rows);
        let at = ax.labels(&rows);
        for (i, a) in at.iter().enumerate() {
            for b in &at[..i] {
                assert!(
                    (a.1 - b.1).abs() >= 11.0 || (a.0 - b.0).abs() >= 60.0,
                    "{a:?} {b:?}"
                );
            }
        }
    }
}
