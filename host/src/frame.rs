//! Rendering whole frames on the host: the core's tiles on every core.

use std::time::Instant;

use hisplat_core::sparse::Sparse;
use hisplat_core::{to_rgb8, Error, Frame, Num, Plan, Rect, Stats, Volume};

use crate::image::Image;

/// The numeric type a frame is computed in.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Numeric {
    /// 32-bit float.
    F32,
    /// Q15.16 fixed point.
    Fixed,
    /// 64-bit float (reference).
    F64,
}

impl Numeric {
    /// The name used in statistics.
    pub fn name(self) -> &'static str {
        match self {
            Numeric::F32 => "f32",
            Numeric::Fixed => "fixed",
            Numeric::F64 => "f64",
        }
    }
}

/// A rendered frame.
#[derive(Clone, Debug)]
pub struct Rendered {
    /// 8-bit image.
    pub image: Image,
    /// Linear colour per pixel (before quantisation), row-major.
    pub linear: Vec<[f32; 3]>,
    /// Counters summed over tiles.
    pub stats: Stats,
    /// Wall-clock time of the tile rendering (tables included), ms.
    pub time_ms: f64,
}

/// What a frame renders: samples, or a compressed wavelet volume
/// ([`hisplat_core::Method::Wavelet`]).
#[derive(Clone, Copy, Debug)]
pub enum Input<'a> {
    /// Volume samples.
    Volume(Volume<'a>),
    /// Wavelet coefficients, read in place.
    Wavelet(Sparse<'a>),
}

impl<'a> From<Volume<'a>> for Input<'a> {
    fn from(v: Volume<'a>) -> Self {
        Input::Volume(v)
    }
}

impl<'a> From<Sparse<'a>> for Input<'a> {
    fn from(c: Sparse<'a>) -> Self {
        Input::Wavelet(c)
    }
}

/// Horizontal bands of at most `rows` rows covering the image.
pub fn bands(width: u32, height: u32, rows: u32) -> Vec<Rect> {
    let rows = rows.max(1);
    (0..height)
        .step_by(rows as usize)
        .map(|y| Rect::new(0, y, width, rows.min(height - y)))
        .collect()
}

/// Renders `tiles` (which must cover the image without overlap) on
/// `threads` threads; the result does not depend on the thread count.
pub fn render<'a, N: Num>(
    plan: &Plan,
    input: impl Into<Input<'a>>,
    tiles: &[Rect],
    threads: usize,
) -> Result<Rendered, Error> {
    let start = Instant::now();
    let (w, h) = (plan.scene().width, plan.scene().height);
    let max_w = tiles.iter().map(|t| t.w).max().unwrap_or(1);
    let max_h = tiles.iter().map(|t| t.h).max().unwrap_or(1);
    let mem = plan.memory(max_w, max_h)?;
    let mut tables = vec![N::ZERO; mem.tables()];
    let frame = match input.into() {
        Input::Volume(vol) => Frame::new(plan, vol, &mut tables)?,
        Input::Wavelet(c) => Frame::wavelet(plan, c, &mut tables)?,
    };
    let threads = threads.clamp(1, tiles.len().max(1));
    let next = std::sync::atomic::AtomicUsize::new(0);
    type TileOut = (Rect, Vec<[f32; 3]>, Stats);
    let results: Vec<Result<Vec<TileOut>, Error>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads)
            .map(|_| {
                s.spawn(|| {
                    let mut work = vec![N::ZERO; mem.work()];
                    let mut out = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(&tile) = tiles.get(i) else { break };
                        let mut px = Vec::with_capacity(tile.area());
                        let stats = frame.render_tile(tile, &mut work, |_, _, c| px.push(c))?;
                        out.push((tile, px, stats));
                    }
                    Ok(out)
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("render thread panicked"))
            .collect()
    });
    let mut linear = vec![[0f32; 3]; w as usize * h as usize];
    let mut stats = Stats {
        saturations: frame.setup_saturations() as u64,
        ..Stats::default()
    };
    for r in results {
        for (tile, px, s) in r? {
            stats += s;
            for (i, c) in px.into_iter().enumerate() {
                let (x, y) = (tile.x + i as u32 % tile.w, tile.y + i as u32 / tile.w);
                linear[(y * w + x) as usize] = c;
            }
        }
    }
    let time_ms = start.elapsed().as_secs_f64() * 1e3;
    let mut image = Image::new(w, h);
    for (dst, c) in image.rgb.chunks_exact_mut(3).zip(&linear) {
        dst.copy_from_slice(&to_rgb8(*c));
    }
    Ok(Rendered {
        image,
        linear,
        stats,
        time_ms,
    })
}

/// [`render`] in the numeric type chosen at run time.
pub fn render_as<'a>(
    numeric: Numeric,
    plan: &Plan,
    vol: impl Into<Input<'a>>,
    tiles: &[Rect],
    threads: usize,
) -> Result<Rendered, Error> {
    let vol = vol.into();
    match numeric {
        Numeric::F32 => render::<f32>(plan, vol, tiles, threads),
        Numeric::Fixed => render::<hisplat_core::Q16>(plan, vol, tiles, threads),
        Numeric::F64 => render::<f64>(plan, vol, tiles, threads),
    }
}
