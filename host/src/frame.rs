//! Rendering whole frames on the host: the core's tiles on every core.

use std::time::Instant;

use rayon::prelude::*;

pub use hisplat_core::Input;
use hisplat_core::{to_rgb8, Frame, Num, Plan, Rect, Stats};

use crate::budget;
use crate::error::{Error, Result};

use crate::image::Image;
use crate::wavelets::{Caches, LevelCount};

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
    /// 32-bit float with `micromath`'s approximate `exp` and `sqrt` (the
    /// math backend a microcontroller may prefer to `libm`).
    #[value(name = "f32-micromath")]
    #[serde(rename = "f32-micromath")]
    Micromath,
}

impl Numeric {
    /// The name used in statistics.
    pub fn name(self) -> &'static str {
        match self {
            Numeric::F32 => "f32",
            Numeric::Fixed => "fixed",
            Numeric::F64 => "f64",
            Numeric::Micromath => "f32-micromath",
        }
    }
}

/// A rendered frame.
#[derive(Clone, Debug)]
pub struct Rendered {
    /// 8-bit image.
    pub image: Image,
    /// Linear colour per pixel (before quantisation, background
    /// composited), row-major.
    pub linear: Vec<[f32; 3]>,
    /// Opacity per pixel, `1 - T` (the X-ray image itself in absorption-only
    /// mode), row-major.
    pub alpha: Vec<f32>,
    /// Counters summed over tiles.
    pub stats: Stats,
    /// Wall-clock time of the frame, ms: its tables, tiles and 8-bit image.
    pub time_ms: f64,
}

/// Horizontal bands of at most `rows` rows covering the image.
pub fn bands(width: u32, height: u32, rows: u32) -> Vec<Rect> {
    Rect::new(0, 0, width, height).tiles(width, rows).collect()
}

/// Renders `tiles` (which must cover the image without overlap) on
/// `threads` threads; the result does not depend on the thread count.
pub fn render<'a, N: Num>(
    plan: &Plan,
    input: impl Into<Input<'a>>,
    tiles: &[Rect],
    threads: usize,
) -> Result<Rendered> {
    render_with::<N>(plan, input, tiles, threads, &|_| {})
}

/// [`render`], calling `on_step(n)` as each tile takes `n` more of its
/// steps — a plane, or a row for ray casting ([`Plan::progress_steps`]);
/// a tile whose pixels have all finished takes its remaining planes at
/// once — from the thread that rendered it, e.g. to advance a progress bar.
pub fn render_with<'a, N: Num>(
    plan: &Plan,
    input: impl Into<Input<'a>>,
    tiles: &[Rect],
    threads: usize,
    on_step: &(dyn Fn(u32) + Sync),
) -> Result<Rendered> {
    let start = Instant::now();
    let (w, h) = (plan.scene().width, plan.scene().height);
    let max_w = tiles.iter().map(|t| t.w).max().unwrap_or(1);
    let max_h = tiles.iter().map(|t| t.h).max().unwrap_or(1);
    let mem = plan.memory(max_w, max_h)?;
    let workers = threads.clamp(1, tiles.len().max(1));
    // The tables, a work buffer per worker, and per pixel the linear colour
    // and opacity (16 bytes) and the 8-bit image (3).
    let n = std::mem::size_of::<N>();
    let need = budget::bytes(mem.work(), n)
        .and_then(|w| w.checked_mul(workers as u64))
        .zip(budget::bytes(mem.tables(), n))
        .and_then(|(w, t)| w.checked_add(t))
        .zip(budget::bytes(w as usize * h as usize, 19))
        .and_then(|(a, b)| a.checked_add(b));
    budget::check(format!("a {w}x{h} render"), need)?;
    let mut tables = vec![N::ZERO; mem.tables()];
    // Unless the caller attached its own caches ([`Caches::attach`]: a
    // coarse grid and a brick summary trade memory for speed, the grid to
    // rounding), only the sorted order, which changes no byte.
    let mut caches = Caches::default();
    let all_sparse = LevelCount::Exactly(u32::MAX);
    let frame = Frame::from_input(
        plan,
        caches.attach(plan, input.into(), false, all_sparse)?,
        &mut tables,
    )?;
    let pool = pool(workers)?;
    // Each worker keeps one work buffer for all the tiles it renders; the
    // results come back in tile order whatever thread rendered them.
    type TileOut = std::result::Result<(Vec<[f32; 4]>, Stats), hisplat_core::Error>;
    let results: Vec<TileOut> = pool.install(|| {
        tiles
            .par_iter()
            .map_init(
                || vec![N::ZERO; mem.work()],
                |work, &tile| {
                    let mut px = Vec::with_capacity(tile.area());
                    let stats =
                        frame.render_tile_observed(tile, work, |_, _, c| px.push(c), on_step)?;
                    Ok((px, stats))
                },
            )
            .collect()
    });
    let mut linear = vec![[0f32; 3]; w as usize * h as usize];
    let mut alpha = vec![0f32; w as usize * h as usize];
    let mut stats = Stats {
        saturations: frame.setup_saturations() as u64,
        ..Stats::default()
    };
    for (tile, r) in tiles.iter().zip(results) {
        let (px, s) = r?;
        stats += s;
        // Row by row (a division per pixel was half of this frame's time
        // outside its tiles: 2 % of a lateral frame of the MNI head).
        for (y, row) in (tile.y..).zip(px.chunks(tile.w.max(1) as usize)) {
            let at = (y * w + tile.x) as usize;
            let dst = linear[at..].iter_mut().zip(&mut alpha[at..]);
            for ((l, a), c) in dst.zip(row) {
                (*l, *a) = ([c[0], c[1], c[2]], c[3]);
            }
        }
    }
    // The 8-bit image inside the frame's time: a frame is what a viewer
    // shows, as VolPack's and VTK's frames are (2-5 % of a 256² frame of the
    // MNI head at a stride of 3).
    let mut frame = Rendered::new((w, h), linear, alpha, stats, 0.0);
    frame.time_ms = start.elapsed().as_secs_f64() * 1e3;
    Ok(frame)
}

/// The render threads for `workers` workers: started once per process and
/// kept for every frame after (a frame that started its own took 1.05–1.11×
/// as long at two threads on the MNI head). One pool per thread count a
/// process asks for.
fn pool(workers: usize) -> Result<std::sync::Arc<rayon::ThreadPool>> {
    use std::collections::HashMap;
    use std::sync::{Arc, Mutex, OnceLock};
    static POOLS: OnceLock<Mutex<HashMap<usize, Arc<rayon::ThreadPool>>>> = OnceLock::new();
    let pools = POOLS.get_or_init(Default::default);
    // A panic elsewhere cannot leave the map half-written: take it anyway.
    let mut pools = pools.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(p) = pools.get(&workers) {
        return Ok(p.clone());
    }
    let p = rayon::ThreadPoolBuilder::new()
        .num_threads(workers)
        .build()
        .map_err(|e| Error::System(format!("cannot start the render threads: {e}")))?;
    let p = Arc::new(p);
    pools.insert(workers, p.clone());
    Ok(p)
}

impl Rendered {
    /// A frame of `w × h` linear colours and opacities (row-major), its
    /// 8-bit image quantised from them.
    pub fn new(
        (w, h): (u32, u32),
        linear: Vec<[f32; 3]>,
        alpha: Vec<f32>,
        stats: Stats,
        time_ms: f64,
    ) -> Rendered {
        let mut image = Image::new(w, h);
        for (dst, c) in image.rgb.chunks_exact_mut(3).zip(&linear) {
            dst.copy_from_slice(&to_rgb8(*c));
        }
        Rendered {
            image,
            linear,
            alpha,
            stats,
            time_ms,
        }
    }
}

/// [`render`] in the numeric type chosen at run time.
pub fn render_as<'a>(
    numeric: Numeric,
    plan: &Plan,
    vol: impl Into<Input<'a>>,
    tiles: &[Rect],
    threads: usize,
) -> Result<Rendered> {
    render_as_with(numeric, plan, vol, tiles, threads, &|_| {})
}

/// [`render_with`] in the numeric type chosen at run time.
pub fn render_as_with<'a>(
    numeric: Numeric,
    plan: &Plan,
    vol: impl Into<Input<'a>>,
    tiles: &[Rect],
    threads: usize,
    on_step: &(dyn Fn(u32) + Sync),
) -> Result<Rendered> {
    let vol = vol.into();
    match numeric {
        Numeric::F32 => render_with::<f32>(plan, vol, tiles, threads, on_step),
        Numeric::Fixed => render_with::<hisplat_core::Q16>(plan, vol, tiles, threads, on_step),
        Numeric::F64 => render_with::<f64>(plan, vol, tiles, threads, on_step),
        Numeric::Micromath => {
            render_with::<hisplat_core::Fast32>(plan, vol, tiles, threads, on_step)
        }
    }
}
