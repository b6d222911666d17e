//! The `hisplat` command line: argument parsing, scene files (`--json`)
//! and the subcommands. `src/main.rs` only calls [`main`].

use std::path::PathBuf;
use std::process::ExitCode;

use crate::frame::{render_as_with, Input};
use crate::progress::Progress;
use crate::scene::{kernel_name, load_tf, parse_kernel, parse_tf, reference_of, RIPPLES_TF};
use crate::{bands, compare, files, npy, phantom, wavelets, Image, Numeric, Rendered};
use clap::{Parser, Subcommand, ValueEnum};
use hisplat_core::sparse::Sparse;
use hisplat_core::wavelet::Wavelet;
use hisplat_core::{
    Boundary, Camera, Classify, Kernel, Levels, Method, Plan, Scene, Shading, Splat, Volume,
};

/// `println!` that stops quietly when standard output is closed (`hisplat
/// info f | head`) instead of panicking.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

#[derive(Parser)]
#[command(
    name = "hisplat",
    version,
    about = "High-resolution splatting volume renderer"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a volume to a PNG (the built-in ripples phantom by default).
    Render(Box<RenderArgs>),
    /// Speed against accuracy: render the scene with every method and knob,
    /// time each (median of --repeat, at least 3), measure the error against
    /// the f64 reference, and write tradeoff.csv, tradeoff.svg (Pareto front
    /// marked) and contact.png into the --output directory.
    Tradeoff(Box<RenderArgs>),
    /// Wavelet-transform a volume into Mallat-layout coefficients (.npy,
    /// float64, shape (nz, ny, nx)), or back with --inverse.
    Wavelet(WaveletArgs),
    /// Compress a volume's wavelet coefficients into a .hwv file.
    Compress(CompressArgs),
    /// Compare two PNG images: mean/max absolute error and RMSE (0–255).
    Compare {
        /// First image.
        a: PathBuf,
        /// Second image.
        b: PathBuf,
        /// Write a contrast-enhanced difference image here (largest
        /// difference = white).
        #[arg(long)]
        diff: Option<PathBuf>,
    },
    /// Write a built-in phantom to a volume file (.npy, .nrrd, .mhd, .nii).
    Phantom {
        /// ripples[:N], sphere[:N], shepp-logan[:N] or shells[:N].
        name: String,
        /// Output file; the extension picks the format.
        #[arg(long, short)]
        output: PathBuf,
    },
    /// Describe a volume file: dimensions, type, spacing, range, histogram,
    /// and the buffers a render would need.
    Info {
        /// The volume file.
        file: PathBuf,
        /// Image size the buffer sizes are computed for.
        #[arg(long, default_value = "512x512")]
        size: String,
    },
    /// Put PNG images side by side (a contact sheet), in the order given;
    /// each cell is the size of the first image.
    Montage {
        /// The images.
        #[arg(required = true)]
        images: Vec<PathBuf>,
        /// Images per row.
        #[arg(long, default_value_t = 4)]
        cols: usize,
        /// Output PNG.
        #[arg(long, short)]
        output: PathBuf,
    },
}

/// Where a volume comes from.
#[derive(clap::Args)]
struct Source {
    /// Built-in phantom (its side must be divisible by 2^levels).
    #[arg(long, default_value = "ripples:32")]
    phantom: String,
    /// A volume file instead of the phantom (wavelet: a .npy; compress: any
    /// supported format, as normalised densities).
    #[arg(long)]
    input: Option<PathBuf>,
    /// Density window LO,HI for float data (compress; default: the finite
    /// data range), as for `render --window`.
    #[arg(long)]
    window: Option<String>,
}

impl Source {
    /// Normalised densities (u8 / 255, u16 / 65535, floats through
    /// --window or their range) of a volume file of any supported format,
    /// or the phantom's.
    fn densities(&self) -> Result<([usize; 3], Vec<f64>), String> {
        match &self.input {
            Some(p) => {
                let l = files::load(p, None)?;
                Ok((l.dims, l.densities(parse_window(self.window.as_deref())?)?))
            }
            None => self.load(),
        }
    }

    /// The values as stored (for transforms to compare with pywt).
    fn load(&self) -> Result<([usize; 3], Vec<f64>), String> {
        match &self.input {
            Some(p) => npy::read_f64(p),
            None => {
                let ph = phantom::by_name(&self.phantom)?;
                Ok((ph.dims, ph.data.iter().map(|&v| v as f64).collect()))
            }
        }
    }
}

/// Which transform: family and depth.
#[derive(clap::Args)]
struct Transform {
    /// haar, daub4, bspline2, bspline3 or bspline4 (B-spline order m).
    #[arg(long, default_value = "bspline2")]
    wavelet: String,
    /// Decomposition levels.
    #[arg(long, default_value_t = 3)]
    levels: u32,
}

#[derive(clap::Args)]
struct WaveletArgs {
    #[command(flatten)]
    source: Source,
    #[command(flatten)]
    transform: Transform,
    /// Treat the input as coefficients and reconstruct the volume.
    #[arg(long)]
    inverse: bool,
    /// Output .npy.
    #[arg(long, short)]
    output: PathBuf,
}

#[derive(clap::Args)]
struct CompressArgs {
    #[command(flatten)]
    source: Source,
    #[command(flatten)]
    transform: Transform,
    /// Drop detail coefficients below this magnitude.
    #[arg(long, conflicts_with = "keep")]
    threshold: Option<f64>,
    /// Keep at most this fraction of the coefficients (greedy by magnitude).
    #[arg(long)]
    keep: Option<f64>,
    /// Output .hwv.
    #[arg(long, short)]
    output: PathBuf,
    /// Write the compression statistics as JSON here.
    #[arg(long)]
    stats: Option<PathBuf>,
}

fn run_wavelet(a: &WaveletArgs) -> Result<(), String> {
    let (dims, data) = a.source.load()?;
    let w = wavelets::parse_wavelet(&a.transform.wavelet)?;
    let out = wavelets::transform(dims, &data, w, a.transform.levels, a.inverse)?;
    npy::write_f64(&a.output, dims, &out)?;
    eprintln!(
        "{}: {}x{}x{} {}",
        a.output.display(),
        dims[0],
        dims[1],
        dims[2],
        if a.inverse { "volume" } else { "coefficients" }
    );
    Ok(())
}

fn run_compress(a: &CompressArgs) -> Result<(), String> {
    let (dims, data) = a.source.densities()?;
    let w = wavelets::parse_wavelet(&a.transform.wavelet)?;
    let how = match (a.threshold, a.keep) {
        (Some(t), None) => wavelets::Drop::Threshold(t),
        (None, Some(f)) => wavelets::Drop::Keep(f),
        _ => return Err("give --threshold T or --keep FRACTION".into()),
    };
    let progress = Progress::new(wavelets::STAGES.len() as u64, "compress");
    let (bytes, r) =
        wavelets::compress_with(dims, &data, w, a.transform.levels, how, &|_| progress.inc())?;
    progress.finish();
    std::fs::write(&a.output, &bytes).map_err(|e| format!("{}: {e}", a.output.display()))?;
    eprintln!(
        "{}: kept {} of {} ({:.2} %), {} bytes, L-inf bound {:.4}, error mean {:.2e} max {:.2e}",
        a.output.display(),
        r.kept,
        r.total,
        100.0 * r.retained,
        r.bytes,
        r.linf_bound,
        r.mean_abs_error,
        r.max_abs_error
    );
    if let Some(p) = &a.stats {
        let text = serde_json::to_string_pretty(&r).map_err(|e| e.to_string())?;
        std::fs::write(p, text + "\n").map_err(|e| format!("{}: {e}", p.display()))?;
    }
    Ok(())
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
enum MethodArg {
    Raycast,
    Standard,
    Fast,
    Complete,
    Intermediate,
    /// Wavelet splatting of a .hwv file (--input) or of the volume
    /// compressed on the fly (--wavelet, --levels, --threshold/--keep).
    Wavelet,
}

#[derive(Clone, Copy, ValueEnum)]
enum SplatArg {
    /// Separable passes for the high-resolution methods, per-voxel for
    /// standard splatting.
    Auto,
    PerVoxel,
    Separable,
}

#[derive(Clone, Copy, ValueEnum)]
enum ClassifyArg {
    /// Interpolate densities to the pixel, then classify and shade.
    Pixel,
    /// Classify every sheet sample, interpolate colours (the thesis).
    Sheet,
}

#[derive(Clone, Copy, ValueEnum)]
enum BoundaryArg {
    Zero,
    Periodic,
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
enum OnOff {
    On,
    Off,
}

#[derive(clap::Args)]
struct RenderArgs {
    /// Built-in phantom: ripples[:N] (Marschner–Lobb, N³, default 41) or sphere[:N].
    #[arg(long, default_value = "ripples:41")]
    phantom: String,
    /// A volume file instead of the phantom: .nii, .nii.gz, .hdr/.img,
    /// .nrrd, .nhdr, .mhd/.mha, .npy, or raw with --dims and --type; with
    /// --method wavelet also a compressed .hwv (rendered in place).
    #[arg(long)]
    input: Option<PathBuf>,
    /// --method wavelet on a volume: compress it on the fly with this
    /// family (haar, daub4, bspline2, bspline3, bspline4).
    #[arg(long, default_value = "bspline2")]
    wavelet: String,
    /// --method wavelet on a volume: decomposition levels.
    #[arg(long, default_value_t = 3)]
    levels: u32,
    /// --method wavelet on a volume: drop details below this magnitude.
    #[arg(long, default_value_t = 0.0)]
    threshold: f64,
    /// --method wavelet on a volume: keep at most this fraction instead.
    #[arg(long)]
    keep: Option<f64>,
    /// --method wavelet: leave out the finest L detail levels.
    #[arg(long, default_value_t = 0)]
    lod_drop: u32,
    /// --method wavelet: render only this detail level (0 = coarsest).
    #[arg(long)]
    band: Option<u32>,
    /// Raw files: dimensions X,Y,Z.
    #[arg(long)]
    dims: Option<String>,
    /// Raw files: sample type (u8, i8, u16, i16, u32, i32, f32, f64).
    #[arg(long = "type")]
    sample_type: Option<String>,
    /// Raw files: big-endian samples.
    #[arg(long)]
    big_endian: bool,
    /// Raw files: spacing X,Y,Z (other formats carry their own).
    #[arg(long)]
    spacing: Option<String>,
    /// Density window LO,HI for non-8/16-bit data (default: the data range).
    #[arg(long, allow_hyphen_values = true)]
    window: Option<String>,
    /// Rendering method.
    #[arg(long, value_enum, default_value = "complete")]
    method: MethodArg,
    /// Reconstruction kernel: box, tent, quadratic, cubic, gaussian[:R:SIGMA], catmull-rom.
    #[arg(long, default_value = "tent")]
    kernel: String,
    /// Numeric type of the pipeline (f64 is a host-only reference).
    #[arg(long, value_enum, default_value = "f32")]
    numeric: Numeric,
    /// Ray-casting step in voxel units.
    #[arg(long, default_value_t = 0.5)]
    step: f64,
    /// Intermediate planes per slice spacing (method intermediate).
    #[arg(long, default_value_t = 4)]
    slices: u32,
    /// Transfer function: "d,r,g,b,a;…" with alpha per unit length.
    #[arg(long, default_value = RIPPLES_TF, conflicts_with = "tf")]
    tf_points: String,
    /// Transfer function by preset (ripples-surface, ct-bone, ct-skin,
    /// mri-head, xray) or a JSON file of [d, r, g, b, a] points.
    #[arg(long)]
    tf: Option<String>,
    /// Background colour R,G,B in [0, 1].
    #[arg(long, default_value = "0,0,0")]
    background: String,
    /// Camera azimuth in degrees (about +y).
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    azimuth: f64,
    /// Camera elevation in degrees.
    #[arg(long, default_value_t = 35.0, allow_negative_numbers = true)]
    elevation: f64,
    /// Zoom (1 fits the volume diagonal to the image).
    #[arg(long, default_value_t = 1.3)]
    zoom: f64,
    /// Image size WxH.
    #[arg(long, default_value = "256x256")]
    size: String,
    /// Sheet samples per voxel (0: about one per pixel).
    #[arg(long, default_value_t = 0)]
    sheet_res: u32,
    /// What kernels see outside the volume.
    #[arg(long, value_enum, default_value = "zero")]
    boundary: BoundaryArg,
    /// Headlight shading.
    #[arg(long, value_enum, default_value = "on")]
    shading: OnOff,
    /// Central-difference offset for gradients, in voxels.
    #[arg(long, default_value_t = 1.0)]
    gradient_offset: f32,
    /// X-ray mode: absorption only, image = 1 - transmittance.
    #[arg(long)]
    absorption_only: bool,
    /// Per-voxel or separable splatting.
    #[arg(long, value_enum, default_value = "auto")]
    splat: SplatArg,
    /// Where the high-resolution methods classify and shade.
    #[arg(long, value_enum, default_value = "pixel")]
    classify: ClassifyArg,
    /// Pre-integrate the segments between planes with a SIDE×SIDE table
    /// (fast, complete, intermediate; 0: one sample per slab, as the thesis).
    #[arg(long, default_value_t = 0)]
    preintegration: u32,
    /// Rows of the transfer-function table.
    #[arg(long, default_value_t = 1024)]
    lut_len: u32,
    /// Standard splatting: footprint-table samples per voxel.
    #[arg(long, default_value_t = 8)]
    footprint_res: u32,
    /// Stop a ray once its transmittance is below this (0: never).
    #[arg(long, default_value_t = 0.0)]
    early_termination: f32,
    /// Render this many times and report the median time.
    #[arg(long, default_value_t = 1)]
    repeat: u32,
    /// Threads (0: all cores). The image does not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Rows per tile (0: one band per thread). Every tile reconstructs the
    /// sheet region it sees, so small tiles repeat work at oblique views.
    #[arg(long, default_value_t = 0)]
    tile_rows: u32,
    /// Output PNG.
    #[arg(long, short, default_value = "out.png")]
    output: PathBuf,
    /// Write statistics as JSON here.
    #[arg(long)]
    stats: Option<PathBuf>,
    /// Read options from a JSON scene file ({"flag": value, …}, as written by
    /// --write-json); flags given on the command line win.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write every effective option of this render as a JSON scene file.
    #[arg(long)]
    write_json: Option<PathBuf>,
    /// Compare the output against this PNG (error in the statistics).
    #[arg(long)]
    reference: Option<PathBuf>,
}

/// Parses `N` comma-separated values.
fn parse_list<T: std::str::FromStr>(s: &str, n: usize, flag: &str) -> Result<Vec<T>, String> {
    let v: Vec<T> = s
        .split(',')
        .map(|x| x.trim().parse::<T>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{flag} `{s}`: expected {n} comma-separated numbers"))?;
    if v.len() != n {
        return Err(format!(
            "{flag} `{s}`: expected {n} comma-separated numbers"
        ));
    }
    Ok(v)
}

/// The volume to render: a file (`--input`) or the phantom.
fn load_input(a: &RenderArgs) -> Result<files::Loaded, String> {
    let Some(path) = &a.input else {
        let ph = phantom::by_name(&a.phantom)?;
        return Ok(files::Loaded {
            dims: ph.dims,
            spacing: [1.0; 3],
            data: files::Data::F32(ph.data),
            range: (0.0, 1.0),
            non_finite: 0,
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
        _ => return Err("raw files need both --dims and --type".into()),
    };
    let v = files::load(path, raw)?;
    if v.non_finite > 0 {
        eprintln!(
            "{}: {} NaN or infinite samples: NaN and -Inf render as density 0, +Inf as 1",
            path.display(),
            v.non_finite
        );
    }
    Ok(v)
}

fn method_name(m: MethodArg) -> String {
    m.to_possible_value()
        .map_or_else(String::new, |v| v.get_name().to_owned())
}

/// `--window LO,HI`, if given.
fn parse_window(w: Option<&str>) -> Result<Option<(f32, f32)>, String> {
    w.map(|w| parse_list::<f32>(w, 2, "--window").map(|v| (v[0], v[1])))
        .transpose()
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("size `{s}` is not WxH"))?;
    let p = |v: &str| match v.parse::<u32>() {
        Ok(0) => Err(format!(
            "size `{s}`: an image has at least one pixel a side"
        )),
        Ok(n) => Ok(n),
        Err(_) => Err(format!("size `{s}` is not WxH")),
    };
    Ok((p(w)?, p(h)?))
}

/// A render request parsed once: the scene, the loaded volume and how to
/// run it. `render` and `tradeoff` both start from one.
struct Job {
    scene: Scene,
    loaded: Option<files::Loaded>,
    /// The wavelet volume (`--method wavelet`): `.hwv` bytes.
    coded: Option<Vec<u8>>,
    window: Option<(f32, f32)>,
    boundary: Boundary,
    threads: usize,
    tile_rows: u32,
    /// The phantom's closed form, if it has one (ripples).
    analytic: Option<phantom::RipplesField>,
}

impl Job {
    fn new(a: &RenderArgs) -> Result<Job, String> {
        let hwv = a
            .input
            .as_ref()
            .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("hwv")));
        let loaded = match hwv {
            Some(_) => None,
            None => Some(load_input(a)?),
        };
        let scene = scene_of(a)?;
        let window = parse_window(a.window.as_deref())?;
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
            analytic: a
                .input
                .is_none()
                .then(|| phantom::field_by_name(&a.phantom))
                .flatten(),
        };
        if let Some(path) = hwv {
            if a.method != MethodArg::Wavelet {
                return Err(format!(
                    "{}: a compressed volume renders with --method wavelet",
                    path.display()
                ));
            }
            let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
            Sparse::parse(&bytes).map_err(|e| format!("{}: {e}", path.display()))?;
            job.coded = Some(bytes);
        } else if a.method == MethodArg::Wavelet {
            job.coded = Some(job.compress(a)?);
        }
        if let Some(bytes) = &job.coded {
            let c = Sparse::parse(bytes).map_err(|e| e.to_string())?;
            job.scene.wavelet = Some(Levels {
                wavelet: c.wavelet(),
                levels: c.levels(),
                lod_drop: a.lod_drop,
                band: a.band,
            });
        }
        Ok(job)
    }

    /// Compresses the loaded volume's densities for `--method wavelet`.
    fn compress(&self, a: &RenderArgs) -> Result<Vec<u8>, String> {
        let w = wavelets::parse_wavelet(&a.wavelet)?;
        let how = match a.keep {
            Some(f) => wavelets::Drop::Keep(f),
            None => wavelets::Drop::Threshold(a.threshold),
        };
        self.compress_with(w, a.levels, how)
    }

    fn compress_with(
        &self,
        w: Wavelet,
        levels: u32,
        how: wavelets::Drop,
    ) -> Result<Vec<u8>, String> {
        let l = self.loaded.as_ref().ok_or("nothing to compress")?;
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

    fn volume(&self) -> Result<Volume<'_>, String> {
        let l = self
            .loaded
            .as_ref()
            .ok_or("a compressed .hwv volume renders only with --method wavelet")?;
        Ok(l.volume(self.window)?.with_boundary(self.boundary))
    }

    /// Renders `scene` `repeat` times; the last frame, the sorted times and
    /// the plan. With a `label`, a progress bar counts the tiles.
    fn render(
        &self,
        scene: &Scene,
        numeric: Numeric,
        repeat: u32,
        label: Option<&str>,
    ) -> Result<(Rendered, Vec<f64>, Plan), String> {
        let input: Input = match (&self.coded, scene.method) {
            (Some(bytes), Method::Wavelet) => {
                Sparse::parse(bytes).map_err(|e| e.to_string())?.into()
            }
            _ => self.volume()?.into(),
        };
        self.render_input(scene, input, numeric, repeat, label)
    }

    /// The f64 reference ray cast through the phantom's closed form, when it
    /// has one (`ripples`), on the sampled volume's box.
    fn render_analytic(&self, scene: &Scene) -> Result<Option<Rendered>, String> {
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

    fn render_input(
        &self,
        scene: &Scene,
        input: Input,
        numeric: Numeric,
        repeat: u32,
        label: Option<&str>,
    ) -> Result<(Rendered, Vec<f64>, Plan), String> {
        let sampled = self.loaded.as_ref().map(|l| (l.dims, l.spacing));
        let (dims, spacing) = match input {
            Input::Volume(v) => (v.dims(), v.spacing()),
            Input::Wavelet(c) => (c.dims(), sampled.map_or([1.0; 3], |s| s.1)),
            Input::Field(_) => sampled.ok_or("a field needs the box of a volume")?,
        };
        let plan = Plan::new(scene, dims, spacing).map_err(|e| format!("scene: {e}"))?;
        let rows = if self.tile_rows == 0 {
            scene.height.div_ceil(self.threads as u32)
        } else {
            self.tile_rows
        };
        let tiles = bands(scene.width, scene.height, rows);
        let mut times = Vec::new();
        let mut last = None;
        let repeat = repeat.max(1);
        let progress = label.map(|l| Progress::new(u64::from(repeat) * tiles.len() as u64, l));
        let on_tile = || {
            if let Some(p) = &progress {
                p.inc();
            }
        };
        for _ in 0..repeat {
            let r = render_as_with(numeric, &plan, input, &tiles, self.threads, &on_tile)
                .map_err(|e| format!("render: {e}"))?;
            times.push(r.time_ms);
            last = Some(r);
        }
        times.sort_by(f64::total_cmp);
        Ok((last.expect("at least one render"), times, plan))
    }
}

/// The scene the render options describe (everything but the volume).
fn scene_of(a: &RenderArgs) -> Result<Scene, String> {
    let (width, height) = parse_size(&a.size)?;
    let tf = match &a.tf {
        Some(spec) => load_tf(spec)?,
        None => parse_tf(&a.tf_points)?,
    };
    let mut scene = Scene::new(method_of(a.method), tf);
    let bg = parse_list::<f32>(&a.background, 3, "--background")?;
    scene.background = [bg[0], bg[1], bg[2]];
    scene.kernel = parse_kernel(&a.kernel)?;
    scene.camera = Camera {
        azimuth: a.azimuth,
        elevation: a.elevation,
        zoom: a.zoom,
    };
    scene.width = width;
    scene.height = height;
    scene.step = a.step;
    scene.slices = a.slices;
    scene.sheet_res = a.sheet_res;
    scene.shading = (a.shading == OnOff::On).then(|| Shading {
        offset: a.gradient_offset,
        ..Shading::default()
    });
    scene.absorption_only = a.absorption_only;
    scene.splat = match a.splat {
        SplatArg::Auto => scene.splat,
        SplatArg::PerVoxel => Splat::PerVoxel,
        SplatArg::Separable => Splat::Separable,
    };
    scene.classify = match a.classify {
        ClassifyArg::Pixel => Classify::Pixel,
        ClassifyArg::Sheet => Classify::Sheet,
    };
    scene.lut_len = a.lut_len;
    scene.preintegration = (a.preintegration > 0).then_some(a.preintegration);
    scene.footprint_res = a.footprint_res;
    scene.early_termination = a.early_termination;
    Ok(scene)
}

fn method_of(m: MethodArg) -> Method {
    match m {
        MethodArg::Raycast => Method::Raycast,
        MethodArg::Standard => Method::Standard,
        MethodArg::Fast => Method::Fast,
        MethodArg::Complete => Method::Complete,
        MethodArg::Intermediate => Method::Intermediate,
        MethodArg::Wavelet => Method::Wavelet,
    }
}

fn run_render(a: &RenderArgs) -> Result<(), String> {
    let job = Job::new(a)?;
    let (r, times, plan) = job.render(&job.scene, a.numeric, a.repeat, Some("render"))?;
    let median = times[times.len() / 2];
    r.image.write_png(&a.output)?;
    let error = match &a.reference {
        Some(p) => Some(compare(&r.image, &Image::read_png(p)?)?),
        None => None,
    };
    let (width, height) = (job.scene.width, job.scene.height);
    let kernel = job.scene.kernel;
    eprintln!(
        "{}: {}x{} {} {} {} in {:.1} ms (median of {}), {} splats, {} sheet samples{}",
        a.output.display(),
        width,
        height,
        method_name(a.method),
        kernel_name(kernel),
        a.numeric.name(),
        median,
        times.len(),
        r.stats.splats,
        r.stats.sheet_samples,
        error.map_or(String::new(), |e| format!(", mean error {:.3}", e.mean_abs)),
    );
    if let Some(path) = &a.stats {
        let json = serde_json::json!({
            "method": method_name(a.method),
            "kernel": kernel_name(kernel),
            "numeric": a.numeric.name(),
            "width": width,
            "height": height,
            "sheet_res": plan.sheet_res(),
            "planes": plan.planes(),
            "threads": job.threads,
            "time_ms": median,
            "times_ms": times,
            "splats": r.stats.splats,
            "sheet_samples": r.stats.sheet_samples,
            "ray_samples": r.stats.ray_samples,
            "saturations": r.stats.saturations,
            "error": error,
        });
        let text = serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?;
        std::fs::write(path, text + "\n").map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(())
}

fn run_tradeoff(a: &RenderArgs) -> Result<(), String> {
    use crate::tradeoff::{contact_sheet, csv, pareto, svg, variants, Row};
    let dir = &a.output;
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let job = Job::new(a)?;
    // One f64 reference per kernel (docs/DESIGN.md: the same kernel).
    let mut references: Vec<(Kernel, Image)> = Vec::new();
    let mut reference_for = |scene: &Scene| -> Result<Image, String> {
        if let Some((_, image)) = references.iter().find(|(k, _)| *k == scene.kernel) {
            return Ok(image.clone());
        }
        eprintln!(
            "reference: ray casting in f64, step 0.05, {} kernel …",
            kernel_name(scene.kernel)
        );
        let (r, _, _) = job.render(&reference_of(scene), Numeric::F64, 1, Some("reference"))?;
        references.push((scene.kernel, r.image.clone()));
        Ok(r.image)
    };
    let reference = reference_for(&job.scene)?;
    reference.write_png(&dir.join("reference.png"))?;
    let analytic = job.render_analytic(&job.scene)?;
    if let Some(r) = &analytic {
        r.image.write_png(&dir.join("analytic.png"))?;
        let e = compare(&reference, &r.image)?;
        eprintln!(
            "analytic reference (ray cast through the closed form): the sampled reference is {:.3} from it",
            e.mean_abs
        );
    }
    let dims = job.loaded.as_ref().map_or([0; 3], |l| l.dims);
    let vs = variants(&job.scene, dims);
    let (mut rows, mut images) = (Vec::new(), Vec::new());
    let progress = Progress::new(vs.len() as u64, "tradeoff");
    let mut coded = Vec::new(); // compressed volumes, one per coding
    for (i, v) in vs.iter().enumerate() {
        let repeat = a.repeat.max(3);
        let (r, times, _) = match v.coding {
            None => job.render(&v.scene, v.numeric, repeat, None)?,
            Some(c) => {
                if !coded.iter().any(|(k, _)| *k == c) {
                    let how = wavelets::Drop::Keep(c.keep);
                    coded.push((c, job.compress_with(c.wavelet, c.levels, how)?));
                }
                let bytes = &coded.iter().find(|(k, _)| *k == c).expect("just added").1;
                let coeffs = Sparse::parse(bytes).map_err(|e| e.to_string())?;
                job.render_input(&v.scene, coeffs.into(), v.numeric, repeat, None)?
            }
        };
        let reference = reference_for(&v.scene)?;
        let e = compare(&r.image, &reference)?;
        let t = times[times.len() / 2];
        let analytic_mean_abs = match &analytic {
            Some(ar) => Some(compare(&r.image, &ar.image)?.mean_abs),
            None => None,
        };
        progress.inc();
        progress.println(format!(
            "[{:>2}/{}] {:<34} {:>9.1} ms   mean error {:.3}{}",
            i + 1,
            vs.len(),
            v.label,
            t,
            e.mean_abs,
            analytic_mean_abs.map_or(String::new(), |a| format!("   vs analytic {a:.3}"))
        ));
        rows.push(Row {
            label: v.label.clone(),
            time_ms: t,
            mean_abs: e.mean_abs,
            max_abs: e.max_abs,
            rmse: e.rmse,
            analytic_mean_abs,
        });
        images.push(r.image);
    }
    progress.finish();
    let front = pareto(&rows);
    let write = |name: &str, text: String| {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))
    };
    write("tradeoff.csv", csv(&rows, &front))?;
    let title = format!(
        "{} {}x{}, az {} el {}, {} threads",
        a.input
            .as_ref()
            .map_or(a.phantom.clone(), |p| p.display().to_string()),
        job.scene.width,
        job.scene.height,
        a.azimuth,
        a.elevation,
        job.threads
    );
    write("tradeoff.svg", svg(&rows, &front, &title))?;
    crate::tradeoff::png(&rows, &front, &title).write_png(&dir.join("tradeoff.png"))?;
    contact_sheet(&images, 4).write_png(&dir.join("contact.png"))?;
    eprintln!("Pareto front (fastest first):");
    let mut best: Vec<&Row> = rows
        .iter()
        .zip(&front)
        .filter(|(_, f)| **f)
        .map(|(r, _)| r)
        .collect();
    best.sort_by(|x, y| x.time_ms.total_cmp(&y.time_ms));
    for r in best {
        eprintln!(
            "  {:<34} {:>9.1} ms   mean error {:.3}",
            r.label, r.time_ms, r.mean_abs
        );
    }
    eprintln!(
        "wrote {}/tradeoff.csv, tradeoff.svg, tradeoff.png, contact.png (row-major in CSV order), reference.png",
        dir.display()
    );
    Ok(())
}

fn run_compare(
    a: &std::path::Path,
    b: &std::path::Path,
    diff: Option<&std::path::Path>,
) -> Result<(), String> {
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

fn run_info(file: &std::path::Path, size: &str) -> Result<(), String> {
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
        v.range.0,
        v.range.1,
        v.non_finite
    );
    let values: Vec<f32> = match &v.data {
        files::Data::U8(d) => d.iter().map(|&x| x as f32).collect(),
        files::Data::U16(d) => d.iter().map(|&x| x as f32).collect(),
        files::Data::F32(d) => d.iter().copied().filter(|x| x.is_finite()).collect(),
    };
    let mut sorted = values.clone();
    sorted.sort_by(f32::total_cmp);
    let pct = |p: f64| {
        sorted
            .get(((sorted.len().max(1) - 1) as f64 * p) as usize)
            .copied()
            .unwrap_or(0.0)
    };
    say!(
        "  percentiles 1% {}  50% {}  99% {}",
        pct(0.01),
        pct(0.5),
        pct(0.99)
    );
    let (lo, hi) = v.range;
    let mut bins = [0usize; 10];
    for x in &values {
        let t = if hi > lo { (x - lo) / (hi - lo) } else { 0.0 };
        bins[((t * 10.0) as usize).min(9)] += 1;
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
    let plan = Plan::new(&s, v.dims, v.spacing).map_err(|e| e.to_string())?;
    for rows in [h, 16] {
        let m = plan.memory(w, rows.min(h)).map_err(|e| e.to_string())?;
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

/// Expands `--json FILE` into the flags it holds, before parsing; flags the
/// command line gives itself are not overridden.
fn expand_json(args: Vec<String>) -> Result<Vec<String>, String> {
    let Some(at) = args.iter().position(|a| a == "--json") else {
        return Ok(args);
    };
    let file = args.get(at + 1).ok_or("--json needs a file")?;
    let text = std::fs::read_to_string(file).map_err(|e| format!("{file}: {e}"))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| format!("{file}: {e}"))?;
    let obj = v
        .as_object()
        .ok_or_else(|| format!("{file}: expected a JSON object of options"))?;
    // Short aliases (e.g. -o) come from the CLI's own definition.
    let cmd = <Cli as clap::CommandFactory>::command();
    let short_of = |long: &str| {
        cmd.get_subcommands()
            .flat_map(|c| c.get_arguments())
            .find(|a| a.get_long() == Some(long))
            .and_then(|a| a.get_short())
            .map(|c| format!("-{c}"))
    };
    let given = |key: &str| {
        let long = format!("--{key}");
        let short = short_of(key);
        args.iter()
            .any(|a| a == &long || a.starts_with(&format!("{long}=")) || Some(a) == short.as_ref())
    };
    let extra = json_flags(obj, &given).map_err(|e| format!("{file}: {e}"))?;
    let mut out = args[..at].to_vec();
    out.extend(extra);
    out.extend_from_slice(&args[at + 2..]);
    Ok(out)
}

/// The flags a scene file's options stand for, leaving out those `given`
/// says the command line has.
fn json_flags(
    obj: &serde_json::Map<String, serde_json::Value>,
    given: &dyn Fn(&str) -> bool,
) -> Result<Vec<String>, String> {
    let mut extra = Vec::new();
    for (key, value) in obj {
        let flag = format!("--{key}");
        if given(key) || key == "json" || key == "write-json" {
            continue;
        }
        match value {
            serde_json::Value::Bool(true) => extra.push(flag),
            serde_json::Value::Bool(false) | serde_json::Value::Null => {}
            serde_json::Value::String(s) => extra.extend([flag, s.clone()]),
            serde_json::Value::Number(n) => extra.extend([flag, n.to_string()]),
            _ => {
                return Err(format!(
                    "option `{key}` must be a string, number or boolean"
                ))
            }
        }
    }
    Ok(extra)
}

/// The scene a scene file (`hisplat render --write-json`) describes, with
/// every option the file leaves out at its default. Reads no volume.
pub fn scene_from_json(text: &str) -> Result<Scene, String> {
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| e.to_string())?;
    let obj = v.as_object().ok_or("expected a JSON object of options")?;
    let mut args = vec!["hisplat".to_string(), "render".to_string()];
    args.extend(json_flags(obj, &|_| false)?);
    match Cli::try_parse_from(args)
        .map_err(|e| e.to_string())?
        .command
    {
        Command::Render(a) => scene_of(&a),
        _ => Err("not a render scene".into()),
    }
}

/// Every option of the `render` subcommand as `{flag: value}`.
fn options_json(m: &clap::ArgMatches) -> serde_json::Value {
    let mut map = serde_json::Map::new();
    for id in m.ids() {
        let key = id.as_str().replace('_', "-");
        if key == "json" || key == "write-json" {
            continue;
        }
        let Ok(Some(raw)) = m.try_get_raw(id.as_str()) else {
            continue;
        };
        let vals: Vec<String> = raw.map(|v| v.to_string_lossy().into_owned()).collect();
        let value = match vals.as_slice() {
            [one] if one == "true" => serde_json::Value::Bool(true),
            [one] if one == "false" => serde_json::Value::Bool(false),
            [one] => serde_json::Value::String(one.clone()),
            _ => continue,
        };
        map.insert(key, value);
    }
    serde_json::Value::Object(map)
}

/// Runs the command line on the process's arguments.
pub fn main() -> ExitCode {
    let args = match expand_json(std::env::args().collect()) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("hisplat: {e}");
            return ExitCode::FAILURE;
        }
    };
    let matches = <Cli as clap::CommandFactory>::command().get_matches_from(args);
    let cli = match <Cli as clap::FromArgMatches>::from_arg_matches(&matches) {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    if let (Command::Render(a), Some(("render", m))) = (&cli.command, matches.subcommand()) {
        if let Some(path) = &a.write_json {
            let text = serde_json::to_string_pretty(&options_json(m)).unwrap_or_default() + "\n";
            if let Err(e) = std::fs::write(path, text) {
                eprintln!("hisplat: {}: {e}", path.display());
                return ExitCode::FAILURE;
            }
        }
    }
    let result = match &cli.command {
        Command::Render(a) => run_render(a),
        Command::Tradeoff(a) => run_tradeoff(a),
        Command::Wavelet(a) => run_wavelet(a),
        Command::Compress(a) => run_compress(a),
        Command::Compare { a, b, diff } => run_compare(a, b, diff.as_deref()),
        Command::Info { file, size } => run_info(file, size),
        Command::Montage {
            images,
            cols,
            output,
        } => images
            .iter()
            .map(|p| Image::read_png(p))
            .collect::<Result<Vec<_>, _>>()
            .and_then(|all| crate::tradeoff::contact_sheet(&all, *cols).write_png(output)),
        Command::Phantom { name, output } => phantom::by_name(name).and_then(|p| {
            files::save(output, p.dims, [1.0; 3], &p.data)?;
            eprintln!(
                "{}: {} {}x{}x{}",
                output.display(),
                name,
                p.dims[0],
                p.dims[1],
                p.dims[2]
            );
            Ok(())
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("hisplat: {e}");
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scene_files_describe_scenes() {
        let s = scene_from_json(
            r#"{"method": "intermediate", "slices": 3, "azimuth": 12.5, "shading": "off"}"#,
        )
        .unwrap();
        assert_eq!(
            (s.method, s.slices, s.camera.azimuth),
            (Method::Intermediate, 3, 12.5)
        );
        assert!(s.shading.is_none());
        assert_eq!(scene_from_json("{}").unwrap().method, Method::Complete);
        for bad in [
            "[]",
            "{\"slices\": [1]}",
            "{\"method\": \"teapot\"}",
            "{\"size\": \"0x0\"}",
            "{",
        ] {
            assert!(scene_from_json(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn scene_files_expand_into_flags_and_explicit_flags_win() {
        let dir = std::env::temp_dir().join(format!("hisplat-json-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("s.json");
        std::fs::write(&f, r#"{"method": "fast", "azimuth": 40, "shading": "off", "absorption-only": true, "big-endian": false, "output": "a.png"}"#).unwrap();
        let args: Vec<String> = [
            "hisplat",
            "render",
            "--json",
            f.to_str().unwrap(),
            "-o",
            "b.png",
            "--azimuth",
            "7",
        ]
        .map(String::from)
        .to_vec();
        let out = expand_json(args).unwrap();
        let cli = <Cli as clap::Parser>::try_parse_from(&out).unwrap();
        let Command::Render(a) = cli.command else {
            panic!("not render")
        };
        assert!(matches!(a.method, MethodArg::Fast));
        assert_eq!(a.azimuth, 7.0, "the command line wins");
        assert_eq!(a.output, PathBuf::from("b.png"), "-o counts as --output");
        assert!(a.absorption_only && !a.big_endian);
        std::fs::write(&f, r#"{"size": [1, 2]}"#).unwrap();
        let args = ["hisplat", "render", "--json", f.to_str().unwrap()]
            .map(String::from)
            .to_vec();
        assert!(expand_json(args).unwrap_err().contains("size"));
        std::fs::remove_dir_all(&dir).ok();
    }
}
