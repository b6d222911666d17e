//! A render request parsed once — the scene, the loaded volume and how to
//! run it — that `render` and `tradeoff` both start from.

use std::sync::atomic::{AtomicBool, Ordering};

use hisplat_core::sparse::Sparse;
use hisplat_core::wavelet::Wavelet;
use hisplat_core::{
    Boundary, Bricks, Input, Levels, Method, Plan, Rect, Scene, Volume, SPAN_LINES,
};

use super::args::{
    parse_list, parse_window, BoundaryArg, MethodArg, OnOff, RenderArgs, DEFAULT_LEVELS,
    DEFAULT_WAVELET,
};
use super::scene::{band_window_of, scene_of, scene_with, tf_of};
use crate::error::{Error, Result};
use crate::frame::render_as_with;
use crate::progress::Progress;
use crate::scene::{kernel_name, reference_of};
use crate::wavelets::LevelCount;
use crate::{files, phantom, reorder, wavelets, Numeric, Rendered};

/// Most render threads (each holds a tile's work buffer).
const MAX_THREADS: usize = 4096;

/// A render request parsed once: the scene, the loaded volume and how to
/// run it. `render` and `tradeoff` both start from one.
/// The rows of a band when `--tile-rows` is 0: the thinnest band, from
/// 32 rows (64 for wavelet splatting), whose frame reconstructs at most twice the sheet samples of the
/// cheapest choice (at most one band per thread). Thin bands keep the
/// voxels a band's sheets read in the cache across planes (MNI head,
/// lateral, one thread: 32 rows 1.6x faster than 256 at 1.7x the samples);
/// at oblique views neighbouring bands read overlapping regions and thin
/// bands repeat that work (the grey-matter view: 32 rows 0.6-0.8x at 4.3x,
/// 128 rows as fast as 256 at 2x).
fn band_rows(plan: &Plan, threads: u32) -> u32 {
    let (w, h) = (plan.scene().width, plan.scene().height);
    let widest = h.div_ceil(threads.max(1)).max(1);
    let cost = |rows: u32| {
        let bands = u64::from(h.div_ceil(rows));
        plan.memory(w, rows)
            .map_or(u64::MAX, |m| bands.saturating_mul(m.sheets as u64))
            .max(1)
    };
    // A wavelet band's coarse grids reach past its rows by the filters'
    // margins, repeated by every band (MNI head at 5 % kept, lateral,
    // two threads: 32 rows 263 ms, 64 rows 181-198 ms, 128 rows 185-205).
    let thinnest = match plan.scene().method {
        Method::Wavelet(_) => 64,
        _ => 32,
    };
    let candidates: Vec<u32> = (0..)
        .map(|k| thinnest << k)
        .take_while(|&r| r < widest)
        .chain([widest])
        .collect();
    let best = candidates.iter().map(|&r| cost(r)).min().unwrap_or(0);
    candidates
        .into_iter()
        .find(|&r| cost(r) <= best.saturating_mul(2))
        .unwrap_or(widest)
}

/// The tile when neither `--tile-cols` nor `--tile-rows` is given
/// (`band`: `band_rows`'s whole-width band), for a frame whose sheets are
/// `contiguous` in memory or not ([`Volume::slices_contiguous`] of its
/// plane axis: the view along the axis stored slowest, or a frame read
/// from the copy across x).
///
/// Contiguous, a high-resolution frame whose sheets take spans whole
/// ([`SPAN_LINES`]: its rows are still cut to what may show) takes one
/// whole-width band per thread: a tile reads its part of every sheet, and
/// small tiles cut the runs of memory a sheet line is into pieces, each
/// read by the tile's own pass over the planes (MNI head, 256², one
/// thread, `fast`, the whole frame against 32 × 32 tiles: lateral 1.53x,
/// from above 1.32x, grey matter 1.32x; at a stride of 3 pre-integrated
/// 1.33x and 1.31x; two threads, a band each: 1.13x, 1.23x, 1.11x,
/// `complete` lateral 1.19x; the head upsampled 2x from above at 512²:
/// 1.21x one thread, 1.15x two; medians of 5-7 alternating rounds). So
/// without early termination too, against `band_rows`'s thinner bands
/// (one thread: lateral 1.18x, from above 1.02x, grey matter 1.07x; two
/// threads: 1.13x, grey matter 1.13x; 7 rounds). Strided (the first frame across x, a mapped volume), small tiles keep
/// what a tile reads in the cache instead (the upsampled head lateral at
/// 512², one band against 32 × 32 tiles: 0.59x; the head's first lateral
/// frame 0.78x).
///
/// With early termination a tile stops reconstructing and visiting the
/// rows and columns whose pixels have all finished, and stops altogether
/// when every pixel has (the core's live rectangle): small square tiles
/// let the opaque middle of a head finish while its translucent rim goes
/// on (MNI head, lateral, 256², `complete`, two threads, strided: 32 × 32
/// tiles 1.48x faster than whole bands, 64 × 32 1.31x; `fast`, one
/// thread, 1.25x). A tile repeats its sheet margins, which costs where
/// pixels are finer than voxels (the 41³ phantom at 256², 0.21 sheet
/// samples a pixel: 128 × 128 tiles 0.83x): the smallest square from 32
/// pixels (64 for wavelet splatting, whose grids' filter margins repeat
/// per tile: the MNI head at 5 % kept, 64 × 64 tiles 1.43x faster than
/// bands, median of 7 alternating rounds) whose side spans at least 32
/// sheet samples (the margins then add at most about half). Without early
/// termination (nothing finishes) and for ray casting, the band.
fn tile_shape(
    plan: &Plan,
    spacing: [f64; 3],
    (band, threads): ((u32, u32), u32),
    contiguous: bool,
) -> (u32, u32) {
    let s = plan.scene();
    let first = match s.method {
        Method::Raycast { .. } => return band,
        Method::Fast | Method::Complete | Method::Intermediate { .. }
            if contiguous && plan.sheet_size().iter().all(|&n| n <= SPAN_LINES) =>
        {
            return (s.width, s.height.div_ceil(threads.max(1)).max(1))
        }
        _ if s.early_termination <= 0.0 => return band,
        Method::Wavelet(_) => 64,
        _ => 32,
    };
    let ax = plan.axes();
    let voxel = spacing[ax.b].min(spacing[ax.c]);
    let per_pixel = plan.pixel_size() / voxel * f64::from(plan.sheet_res());
    (0..)
        .map(|k| first << k)
        .take_while(|&side| side < s.width)
        .find(|&side| f64::from(side) * per_pixel >= 32.0)
        .map_or(band, |side| (side, side.min(s.height)))
}

pub(crate) struct Job {
    pub(crate) scene: Scene,
    pub(crate) loaded: Option<files::Loaded>,
    /// The wavelet volume (`--method wavelet`): `.hwv` bytes.
    pub(crate) coded: Option<Vec<u8>>,
    pub(crate) window: Option<(f32, f32)>,
    pub(crate) boundary: Boundary,
    pub(crate) threads: usize,
    pub(crate) tile_rows: u32,
    pub(crate) tile_cols: u32,
    /// `--sparse-levels`: the finest levels a wavelet frame splats from
    /// their coefficients (the rest it reads synthesised once).
    pub(crate) sparse_levels: wavelets::LevelCount,
    /// The phantom's closed form, if it has one (ripples).
    pub(crate) analytic: Option<phantom::RipplesField>,
    /// `--skip-empty`: the volume's brick summary, built on first use
    /// (`None` inside when it could not be: no skipping, never a summary
    /// that was not built).
    pub(crate) bricks: Option<std::sync::OnceLock<Option<Vec<[f32; 2]>>>>,
    /// The density of every integer sample value through the window (a
    /// load per sample instead of a division), filled on first use; empty
    /// for float samples.
    pub(crate) densities: std::sync::OnceLock<Vec<f32>>,
    /// The loaded samples stored across x ([`reorder`]), copied for the
    /// job's second frame whose sheets lie across x (`None` inside when they
    /// could not be: mapped, or beyond the memory budget).
    pub(crate) across_x: std::sync::OnceLock<Option<files::Data>>,
    /// Whether the job has rendered a frame across x (from the samples
    /// themselves: the copy is made for the next).
    pub(crate) rendered_across_x: AtomicBool,
}

impl Job {
    pub(crate) fn new(a: &RenderArgs) -> Result<Job> {
        let hwv = a
            .input
            .as_ref()
            .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("hwv")));
        let loaded = match hwv {
            Some(_) => None,
            None => Some(load_input(a)?),
        };
        let window = parse_window(a.window.as_deref())?;
        // The transfer function sees the volume: its window (for one in data
        // units) and its histogram (for `--tf auto`).
        let scene = match &loaded {
            Some(l) => {
                let units = window.or(l.default_window()).unwrap_or((0.0, 255.0));
                let vol = l.volume(window)?;
                scene_with(a, tf_of(a, Some((&vol, (units.0 as f64, units.1 as f64))))?)?
            }
            None => scene_of(a)?,
        };
        if let (Some(path), Some(l), None) = (&a.input, &loaded, window) {
            if let Some((lo, hi)) = l.default_window() {
                eprintln!(
                    "{}: window {lo},{hi} (the data range; --window LO,HI to choose)",
                    path.display()
                );
            }
        }
        if a.threads > MAX_THREADS {
            return Err(Error::usage(format!(
                "--threads {}: at most {MAX_THREADS}",
                a.threads
            )));
        }
        let threads = if a.threads == 0 {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        } else {
            a.threads
        };
        let mut job = Job {
            scene,
            loaded,
            coded: None,
            window,
            boundary: match a.boundary {
                BoundaryArg::Zero => Boundary::Zero,
                BoundaryArg::Periodic => Boundary::Periodic,
            },
            threads,
            tile_rows: a.tile_rows,
            tile_cols: a.tile_cols,
            sparse_levels: a.sparse_levels,
            bricks: (a.skip_empty == OnOff::On).then(Default::default),
            densities: Default::default(),
            across_x: Default::default(),
            rendered_across_x: AtomicBool::new(false),
            analytic: a
                .input
                .is_none()
                .then(|| phantom::field_by_name(&a.phantom))
                .flatten(),
        };
        if let Some(path) = hwv {
            if a.method != MethodArg::Wavelet {
                return Err(Error::usage(format!(
                    "{}: a compressed volume renders with --method wavelet",
                    path.display()
                )));
            }
            let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
            let c = Sparse::parse(&bytes).map_err(|e| Error::format(path, e))?;
            // The compression flags shape compressing on the fly only.
            let asked = a.wavelet != DEFAULT_WAVELET
                || a.levels != DEFAULT_LEVELS
                || a.threshold != 0.0
                || a.keep.is_some();
            if asked {
                eprintln!(
                    "{}: already compressed ({}, {} levels); --wavelet, --levels, --threshold and --keep are ignored",
                    path.display(),
                    wavelets::wavelet_name(c.wavelet()),
                    c.levels()
                );
            }
            job.coded = Some(bytes);
        } else if a.method == MethodArg::Wavelet {
            job.coded = Some(job.compress(a)?);
        }
        if let Some(bytes) = &job.coded {
            let c = Sparse::parse(bytes)?;
            if let Some(b) = a.band {
                let kept = c.levels().saturating_sub(a.lod_drop);
                if b >= kept {
                    return Err(Error::usage(format!(
                        "--band {b}: {} levels with --lod-drop {} keep detail bands 0 (coarsest) … {}",
                        c.levels(),
                        a.lod_drop,
                        kept as i64 - 1
                    )));
                }
            }
            let band_window = match (a.band, band_window_of(a)?) {
                (Some(_), Some(w)) => w,
                (Some(b), None) => wavelets::band_window(&c, b)?,
                (None, given) => {
                    if given.is_some() {
                        eprintln!("--band-window: ignored without --band (every level renders)");
                    }
                    [0.0, 1.0]
                }
            };
            job.scene.method = Method::Wavelet(Levels {
                wavelet: c.wavelet(),
                levels: c.levels(),
                lod_drop: a.lod_drop,
                band: a.band,
                band_window,
            });
            let own = wavelets::matched_kernel(c.wavelet());
            match &a.kernel {
                None => job.scene.kernel = own,
                Some(_) if job.scene.kernel != own => eprintln!(
                    "--kernel {}: not the {} family's scaling function ({}), so the splats are not its reconstruction",
                    kernel_name(job.scene.kernel),
                    wavelets::wavelet_name(c.wavelet()),
                    kernel_name(own)
                ),
                Some(_) => {}
            }
        }
        Ok(job)
    }

    /// Compresses the loaded volume's densities for `--method wavelet`.
    pub(crate) fn compress(&self, a: &RenderArgs) -> Result<Vec<u8>> {
        let w = wavelets::parse_wavelet(&a.wavelet)?;
        let how = match a.keep {
            Some(f) => wavelets::Drop::Keep(f),
            None => wavelets::Drop::Threshold(a.threshold),
        };
        let dims = self.loaded.as_ref().map_or([1; 3], |l| l.dims);
        self.compress_with(w, levels_said(a.levels, dims, true), how)
    }

    pub(crate) fn compress_with(
        &self,
        w: Wavelet,
        levels: u32,
        how: wavelets::Drop,
    ) -> Result<Vec<u8>> {
        let l = self
            .loaded
            .as_ref()
            .ok_or_else(|| Error::usage("nothing to compress"))?;
        let (dims, data) = (l.dims, l.densities(self.window)?);
        let progress = Progress::new(wavelets::STAGES.len() as u64, "compress");
        let (bytes, r) = wavelets::compress_with(dims, &data, w, levels, how, &|_| progress.inc())?;
        progress.finish();
        eprintln!(
            "compressed on the fly: kept {} of {} coefficients ({:.2} %), mean error {:.2e}",
            r.kept,
            r.total,
            100.0 * r.retained,
            r.mean_abs_error
        );
        Ok(bytes)
    }

    /// The loaded volume's samples as the core reads them (window,
    /// boundary, density table), without a brick summary.
    pub(crate) fn samples(&self) -> Result<Volume<'_>> {
        let l = self.loaded.as_ref().ok_or_else(|| {
            Error::usage("a compressed .hwv volume renders only with --method wavelet")
        })?;
        let vol = l.volume(self.window)?.with_boundary(self.boundary);
        let table = self.densities.get_or_init(|| {
            let mut t = vec![0f32; vol.densities_len()];
            vol.fill_densities(&mut t).map_or(Vec::new(), |()| t)
        });
        Ok(match table.is_empty() {
            true => vol,
            false => vol.with_densities(table)?,
        })
    }

    /// [`Job::samples`] with the brick summary (`--skip-empty`), built on
    /// first use unless one was set ([`Job::bricks`]).
    pub(crate) fn volume(&self) -> Result<Volume<'_>> {
        let vol = self.samples()?;
        let built = self.bricks.as_ref().and_then(|cache| {
            cache
                .get_or_init(|| {
                    let mut buf = vec![[0f32; 2]; Bricks::len(vol.dims())];
                    Bricks::build(&vol, &mut buf).is_ok().then_some(buf)
                })
                .as_ref()
        });
        match built {
            Some(summary) => Ok(vol.with_bricks(Bricks::view(summary, vol.dims())?)?),
            None => Ok(vol),
        }
    }

    /// Renders `scene` `repeat` times; the last frame, the sorted times and
    /// the plan. With a `label`, a progress bar counts the tiles.
    pub(crate) fn render(
        &self,
        scene: &Scene,
        numeric: Numeric,
        repeat: u32,
        label: Option<&str>,
    ) -> Result<(Rendered, Vec<f64>, Plan)> {
        self.render_input(scene, self.input(scene, true)?, numeric, repeat, label)
    }

    /// The f64 reference ray cast through the phantom's closed form, when it
    /// has one (`ripples`), on the sampled volume's box.
    pub(crate) fn render_analytic(&self, scene: &Scene) -> Result<Option<Rendered>> {
        let Some(field) = &self.analytic else {
            return Ok(None);
        };
        let (r, ..) = self.render_input(
            &reference_of(scene),
            Input::Field(field),
            Numeric::F64,
            1,
            Some("analytic reference"),
        )?;
        Ok(Some(r))
    }

    /// The plan of `scene` over this job's input.
    #[cfg_attr(not(feature = "mpi"), allow(dead_code))]
    pub(crate) fn plan(&self, scene: &Scene) -> Result<Plan> {
        let (dims, spacing) = self.geometry_of(self.input(scene, false)?)?;
        Plan::new(scene, dims, spacing).map_err(|e| Error::usage(format!("scene: {e}")))
    }

    /// The dimensions and spacing of the box the input renders.
    #[cfg_attr(not(feature = "mpi"), allow(dead_code))]
    pub(crate) fn geometry(&self) -> Result<([usize; 3], [f64; 3])> {
        self.geometry_of(self.input(&self.scene, false)?)
    }

    /// What `scene` renders: the coefficients, or the volume — with its
    /// brick summary when `bricks` (built on first use: a pass over the
    /// samples the plan alone does not need).
    fn input(&self, scene: &Scene, bricks: bool) -> Result<Input<'_>> {
        Ok(match (&self.coded, scene.method) {
            (Some(bytes), Method::Wavelet(_)) => Sparse::parse(bytes)?.into(),
            _ if bricks => self.volume()?.into(),
            _ => self.samples()?.into(),
        })
    }

    /// `input` as this frame of `plan` reads it best: from the loaded
    /// samples' copy stored across x when its sheets lie across x (ray
    /// casting reads no sheets) — made for the job's second such frame, so
    /// a single render never pays for it (on the MNI head the copy takes
    /// about 7 ms, a frame at a stride of 3 gains 1.2×) — or as it is.
    fn stored_for<'s>(&'s self, plan: &Plan, input: Input<'s>) -> Input<'s> {
        let (Input::Samples(vol), Some(l)) = (input, &self.loaded) else {
            return input;
        };
        if plan.axes().a != 0 || matches!(plan.scene().method, Method::Raycast { .. }) {
            return input;
        }
        let copy = match self.across_x.get() {
            Some(copy) => copy,
            None if !self.rendered_across_x.swap(true, Ordering::Relaxed) => return input,
            None => self
                .across_x
                .get_or_init(|| reorder::across_x(&l.data, l.dims)),
        };
        copy.as_ref()
            .and_then(|c| vol.reordered(c.samples(), reorder::ACROSS_X).ok())
            .map_or(input, Input::from)
    }

    fn geometry_of(&self, input: Input) -> Result<([usize; 3], [f64; 3])> {
        let sampled = self.loaded.as_ref().map(|l| (l.dims, l.spacing));
        Ok(match input {
            Input::Samples(v) => (v.dims(), v.spacing()),
            // The box the coefficients cover (padded) is the volume's own.
            Input::Coeffs(c) => (
                match &self.coded {
                    Some(bytes) => wavelets::volume_box(bytes)?,
                    None => c.dims(),
                },
                match (sampled, &self.coded) {
                    (Some(s), _) => s.1,
                    (None, Some(bytes)) => wavelets::volume_spacing(bytes)?,
                    (None, None) => [1.0; 3],
                },
            ),
            Input::Field(_) => {
                sampled.ok_or_else(|| Error::usage("a field needs the box of a volume"))?
            }
        })
    }

    pub(crate) fn render_input(
        &self,
        scene: &Scene,
        input: Input,
        numeric: Numeric,
        repeat: u32,
        label: Option<&str>,
    ) -> Result<(Rendered, Vec<f64>, Plan)> {
        let (dims, spacing) = self.geometry_of(input)?;
        let plan =
            Plan::new(scene, dims, spacing).map_err(|e| Error::usage(format!("scene: {e}")))?;
        let threads = self.threads as u32;
        let bands = || band_rows(&plan, threads);
        // A frame's tiles follow how its sheets lie in memory (`tile_shape`):
        // a job's first frame across x reads the samples as loaded, the
        // frames after it their copy across x.
        let tiles_for = |input: Input| {
            let contiguous =
                matches!(input, Input::Samples(v) if v.slices_contiguous(plan.axes().a));
            let (cols, rows) = match (self.tile_cols, self.tile_rows) {
                (0, 0) => tile_shape(
                    &plan,
                    spacing,
                    ((scene.width, bands()), threads),
                    contiguous,
                ),
                (0, rows) => (scene.width, rows),
                (cols, 0) => (cols, bands()),
                shape => shape,
            };
            plan.full_frame().tiles(cols, rows).collect::<Vec<_>>()
        };
        let mut times = Vec::new();
        let mut last = None;
        let repeat = repeat.max(1);
        // Progress in planes (rows for ray casting) of every tile: the first
        // frame's count for each, corrected as a frame's tiles change.
        let steps = |tiles: &[Rect]| -> u64 {
            tiles
                .iter()
                .map(|&t| u64::from(plan.progress_steps(t)))
                .sum()
        };
        let progress =
            label.map(|l| Progress::new(u64::from(repeat) * steps(&tiles_for(input)), l));
        // A wavelet volume's caches, built once for every repeat: the first
        // frame's time includes them.
        let start = std::time::Instant::now();
        let stored = match (&self.coded, self.bricks.is_some()) {
            (Some(bytes), true) => wavelets::stored_bricks(bytes)?,
            _ => None,
        };
        let input = match (input, &stored) {
            // A summary for another box is not this file's: built afresh.
            (Input::Coeffs(c), Some(s)) => match Bricks::view(s, plan.dims()) {
                Ok(b) if s.len() == Bricks::len(plan.dims()) => c.with_bricks(b).into(),
                _ => input,
            },
            _ => input,
        };
        let mut caches = wavelets::Caches::default();
        let input = caches.attach(&plan, input, self.bricks.is_some(), self.sparse_levels)?;
        let mut setup_ms = start.elapsed().as_secs_f64() * 1e3;
        let on_step = |n| {
            if let Some(p) = &progress {
                p.inc_by(n);
            }
        };
        let mut done = 0;
        for frame in 0..repeat {
            let start = std::time::Instant::now();
            let input = self.stored_for(&plan, input);
            let tiles = tiles_for(input);
            setup_ms += start.elapsed().as_secs_f64() * 1e3;
            let frame_steps = steps(&tiles);
            if let Some(p) = &progress {
                p.set_len(done + u64::from(repeat - frame) * frame_steps);
            }
            done += frame_steps;
            let mut r = render_as_with(numeric, &plan, input, &tiles, self.threads, &on_step)?;
            r.time_ms += std::mem::take(&mut setup_ms);
            times.push(r.time_ms);
            last = Some(r);
        }
        times.sort_by(f64::total_cmp);
        Ok((last.expect("at least one render"), times, plan))
    }
}

/// The volume to render: a file (`--input`) or the phantom.
pub(crate) fn load_input(a: &RenderArgs) -> Result<files::Loaded> {
    let Some(path) = &a.input else {
        let ph = phantom::by_name(&a.phantom)?;
        return Ok(files::Loaded {
            dims: ph.dims,
            spacing: [1.0; 3],
            data: files::Data::F32(ph.data.into()),
            range: (0.0f32, 1.0f32).into(),
            non_finite: 0,
            files: Vec::new(),
            orientation: None,
        });
    };
    let raw = match (&a.dims, &a.sample_type) {
        (Some(d), Some(t)) => {
            let d = parse_list::<usize>(d, 3, "--dims")?;
            let spacing = match &a.spacing {
                Some(s) => {
                    let v = parse_list::<f64>(s, 3, "--spacing")?;
                    [v[0], v[1], v[2]]
                }
                None => [1.0; 3],
            };
            Some(files::RawSpec {
                dims: [d[0], d[1], d[2]],
                kind: files::Kind::parse(t)?,
                big_endian: a.big_endian,
                spacing,
            })
        }
        (None, None) => None,
        _ => return Err(Error::usage("raw files need both --dims and --type")),
    };
    let opts = files::Options {
        raw,
        axes: crate::npy::Axes::parse(&a.axes)?,
        frame: a.frame,
        series: a.series.clone(),
    };
    let mut v = files::load_with(path, &opts)?;
    if let (Some(s), None) = (&a.spacing, &a.dims) {
        // --spacing overrides what the file says, and says so.
        let s = parse_list::<f64>(s, 3, "--spacing")?;
        eprintln!(
            "{}: spacing {:?} from the file replaced by --spacing {:?}",
            path.display(),
            v.spacing,
            s
        );
        v.spacing = [s[0], s[1], s[2]];
    }
    if a.orientation == super::args::OrientationArg::Ras {
        if let Some(code) = v.to_ras()? {
            eprintln!(
                "{}: stored {code}, reordered to RAS (x right, y anterior, z superior)",
                path.display()
            );
        }
    }
    if v.non_finite > 0 {
        eprintln!(
            "{}: {} NaN or infinite samples: NaN and -Inf render as density 0, +Inf as 1",
            path.display(),
            v.non_finite
        );
    }
    Ok(v)
}

/// The levels `--levels` names for a volume of `dims` (see
/// [`LevelCount::resolve`]), saying which `auto` chose.
pub(crate) fn levels_said(count: LevelCount, dims: [usize; 3], padded: bool) -> u32 {
    let levels = count.resolve(dims, padded);
    if count == LevelCount::Auto {
        eprintln!(
            "--levels auto: {levels} (the coarsest band keeps at least {} samples per axis)",
            wavelets::COARSEST
        );
    }
    levels
}

#[cfg(test)]
mod tests {
    use super::*;
    use hisplat_core::{ControlPoint, TransferFunction};

    /// A box of `dims` seen from the side (sheets across x), `fast` with
    /// early termination, 256².
    fn plan(dims: [usize; 3]) -> Plan {
        let point = |density, alpha| ControlPoint {
            density,
            rgb: [1.0; 3],
            alpha,
        };
        let tf = TransferFunction::new(&[point(0.0, 0.0), point(1.0, 0.5)]).unwrap();
        let mut scene = Scene::new(Method::Fast, tf);
        (scene.width, scene.height) = (256, 256);
        scene.camera.azimuth = 90.0;
        scene.early_termination = 1.0 / 1024.0;
        Plan::new(&scene, dims, [1.0; 3]).unwrap()
    }

    /// Sheets along memory take one whole-width band per thread; strided
    /// ones the small square tiles; sheets too large for spans whole, the
    /// squares too; ray casting its band either way.
    #[test]
    fn contiguous_sheets_take_one_band_per_thread() {
        let head = plan([197, 233, 189]);
        let band = (256, 32);
        for threads in [1, 2, 3] {
            let rows = 256u32.div_ceil(threads);
            assert_eq!(
                tile_shape(&head, [1.0; 3], (band, threads), true),
                (256, rows)
            );
        }
        assert_eq!(tile_shape(&head, [1.0; 3], (band, 2), false), (32, 32));
        let wide = plan([197, 700, 189]);
        assert!(wide.sheet_size().iter().any(|&n| n > SPAN_LINES));
        assert_eq!(tile_shape(&wide, [1.0; 3], (band, 2), true).0, 32);
        let mut scene = head.scene().clone();
        scene.method = Method::Raycast { step: 0.5 };
        let ray = Plan::new(&scene, [197, 233, 189], [1.0; 3]).unwrap();
        assert_eq!(tile_shape(&ray, [1.0; 3], (band, 2), true), band);
    }
}
