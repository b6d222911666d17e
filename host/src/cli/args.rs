//! The command line's arguments: what each subcommand takes, and the
//! parsing of the values clap hands over as text.

use std::path::PathBuf;

use clap::ValueEnum;

use crate::error::{Error, Result};
use crate::wavelets::LevelCount;
use crate::{files, npy, phantom, Numeric};

/// Where a volume comes from.
#[derive(clap::Args)]
pub(crate) struct Source {
    /// Built-in phantom (its side must be divisible by 2^levels).
    #[arg(long, default_value = "ripples:32")]
    pub(crate) phantom: String,
    /// A volume file instead of the phantom, any supported format (wavelet:
    /// its values as stored; compress: normalised densities through
    /// --window).
    #[arg(long)]
    pub(crate) input: Option<PathBuf>,
    /// Density window LO,HI in the file's units (compress; default: u8 its
    /// type range, other types their data range), as for `render --window`.
    #[arg(long)]
    pub(crate) window: Option<String>,
}

impl Source {
    /// The files this source reads, named by their flags.
    pub(crate) fn inputs(&self) -> Vec<(&'static str, &std::path::Path)> {
        self.input
            .iter()
            .map(|p| ("--input", p.as_path()))
            .collect()
    }

    /// Normalised densities (through --window or the file's default
    /// window) of a volume file of any supported format,
    /// or the phantom's.
    pub(crate) fn densities(&self) -> Result<([usize; 3], [f64; 3], Vec<f64>)> {
        match &self.input {
            Some(p) => {
                let mut l = files::load(p, None)?;
                l.to_ras()?;
                let d = l.densities(parse_window(self.window.as_deref())?)?;
                Ok((l.dims, l.spacing, d))
            }
            None => self.load().map(|(dims, v)| (dims, [1.0; 3], v)),
        }
    }

    /// The values as stored (for transforms to compare with pywt): a
    /// `.npy` array as it is, any other volume file in RAS order.
    pub(crate) fn load(&self) -> Result<([usize; 3], Vec<f64>)> {
        match &self.input {
            Some(p) if p.extension().is_some_and(|e| e.eq_ignore_ascii_case("npy")) => {
                npy::read_f64(p)
            }
            Some(p) => {
                let mut l = files::load(p, None)?;
                l.to_ras()?;
                let v = match &l.data {
                    files::Data::U8(v) => v.iter().map(|&x| x as f64).collect(),
                    files::Data::U16(v) => v.iter().map(|&x| x as f64).collect(),
                    files::Data::F32(v) => v.iter().map(|&x| x as f64).collect(),
                };
                Ok((l.dims, v))
            }
            None => {
                let ph = phantom::by_name(&self.phantom)?;
                Ok((ph.dims, ph.data.iter().map(|&v| v as f64).collect()))
            }
        }
    }
}

/// The wavelet family compression uses unless told.
pub(crate) const DEFAULT_WAVELET: &str = "bspline2";
/// The decomposition levels compression uses unless told.
pub(crate) const DEFAULT_LEVELS: LevelCount = LevelCount::Exactly(3);

/// Which transform: family and depth.
#[derive(clap::Args)]
pub(crate) struct Transform {
    /// haar, daub4, bspline2, bspline3 or bspline4 (B-spline order m).
    #[arg(long, default_value = DEFAULT_WAVELET)]
    pub(crate) wavelet: String,
    /// Decomposition levels, or auto: the deepest whose coarsest band keeps
    /// 8 samples along every axis.
    #[arg(long, default_value_t = DEFAULT_LEVELS)]
    pub(crate) levels: LevelCount,
}

#[derive(clap::Args)]
pub(crate) struct WaveletArgs {
    #[command(flatten)]
    pub(crate) source: Source,
    #[command(flatten)]
    pub(crate) transform: Transform,
    /// Treat the input as coefficients and reconstruct the volume.
    #[arg(long)]
    pub(crate) inverse: bool,
    /// Output .npy.
    #[arg(long, short)]
    pub(crate) output: PathBuf,
}

#[derive(clap::Args)]
pub(crate) struct CompressArgs {
    #[command(flatten)]
    pub(crate) source: Source,
    #[command(flatten)]
    pub(crate) transform: Transform,
    /// Drop detail coefficients below this magnitude (default 0: keep
    /// every one).
    #[arg(long, conflicts_with = "keep")]
    pub(crate) threshold: Option<f64>,
    /// Keep at most this fraction of the coefficients (greedy by magnitude).
    #[arg(long)]
    pub(crate) keep: Option<f64>,
    /// Output .hwv.
    #[arg(long, short)]
    pub(crate) output: PathBuf,
    /// Write the compression statistics as JSON here.
    #[arg(long)]
    pub(crate) stats: Option<PathBuf>,
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub(crate) enum MethodArg {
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
pub(crate) enum SplatArg {
    /// Separable passes for the high-resolution methods, per-voxel for
    /// standard splatting.
    Auto,
    PerVoxel,
    Separable,
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum ClassifyArg {
    /// Interpolate densities to the pixel, then classify and shade.
    Pixel,
    /// Classify every sheet sample, interpolate colours (the thesis).
    Sheet,
}

#[derive(Clone, Copy, ValueEnum)]
pub(crate) enum BoundaryArg {
    Zero,
    Periodic,
}

/// What a pixel shows of its ray.
#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub(crate) enum ModeArg {
    /// Emission–absorption: colours and opacities composited (default).
    Ea,
    /// Maximum intensity projection: the colour at the largest density.
    Mip,
    /// Minimum intensity projection: the colour at the smallest density.
    Minip,
}

#[derive(Clone, Copy, ValueEnum, PartialEq)]
pub(crate) enum WarpArg {
    /// Every plane into the image (the thesis).
    PerPlane,
    /// Composite in sheet space, warp once.
    Once,
}

/// How to place a file's voxels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum OrientationArg {
    /// In patient space (RAS) by the file's orientation matrix.
    Ras,
    /// As stored (x, y, z = the file's first, second, third axis).
    Stored,
}

/// On or off.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum OnOff {
    On,
    Off,
}

#[derive(clap::Args)]
pub(crate) struct RenderArgs {
    /// Built-in phantom when no --input: ripples[:N] (Marschner–Lobb, N³,
    /// default 41), sphere[:N], shepp-logan[:N] or shells[:N].
    #[arg(help_heading = "Input", long, default_value = "ripples:41")]
    pub(crate) phantom: String,
    /// A volume file instead of the phantom: .nii, .nii.gz, .hdr/.img,
    /// .nrrd, .nhdr, .mhd/.mha, .npy, or raw with --dims and --type; with
    /// --method wavelet also a compressed .hwv (rendered in place).
    #[arg(help_heading = "Input", long)]
    pub(crate) input: Option<PathBuf>,
    /// Density window LO,HI in the file's units (after any rescale slope):
    /// values map linearly to densities 0…1, clamped (default: u8 0,255,
    /// every other type its data range).
    #[arg(help_heading = "Input", long, allow_hyphen_values = true)]
    pub(crate) window: Option<String>,
    /// Raw files: dimensions X,Y,Z.
    #[arg(help_heading = "Input", long)]
    pub(crate) dims: Option<String>,
    /// Raw files: sample type (u8, i8, u16, i16, u32, i32, f32, f64).
    #[arg(help_heading = "Input", long = "type")]
    pub(crate) sample_type: Option<String>,
    /// Raw files: big-endian samples.
    #[arg(help_heading = "Input", long)]
    pub(crate) big_endian: bool,
    /// Spacing X,Y,Z: for raw files, and for any other file it replaces the
    /// file's own (saying so).
    #[arg(help_heading = "Input", long)]
    pub(crate) spacing: Option<String>,
    /// .npy files: the array's index order, a permutation of xyz (zyx:
    /// a[z, y, x], NumPy's image convention; xyz: a[x, y, z], as nibabel's
    /// get_fdata() returns a NIfTI volume). C and Fortran order alike.
    #[arg(help_heading = "Input", long, default_value = "zyx")]
    pub(crate) axes: String,
    /// 4D NIfTI files: the frame (time point or component) to render.
    #[arg(help_heading = "Input", long, default_value_t = 0)]
    pub(crate) frame: usize,
    /// A DICOM folder with several series: the SeriesInstanceUID to render
    /// (the error for a mixed folder lists them).
    #[arg(help_heading = "Input", long)]
    pub(crate) series: Option<String>,
    /// Place the voxels in patient space (ras: by the file's orientation
    /// matrix — NIfTI sform/qform, NRRD space directions, MetaImage
    /// TransformMatrix, DICOM — reordering any axis-aligned storage; an
    /// oblique one is refused) or as stored. Files without a matrix are
    /// rendered as stored and taken as RAS.
    #[arg(help_heading = "Input", long, value_enum, default_value = "ras")]
    pub(crate) orientation: OrientationArg,
    /// Rendering method (default fast: as accurate as complete on the heads,
    /// phantoms and views measured, and 1.3-1.7x faster).
    #[arg(
        help_heading = "Method and quality",
        long,
        value_enum,
        default_value = "fast"
    )]
    pub(crate) method: MethodArg,
    /// Reconstruction kernel: box, tent, quadratic, cubic, gaussian[:R:SIGMA],
    /// catmull-rom (default: tent; for wavelet splatting the family's own
    /// scaling function — haar: box, bspline2/3/4: the B-spline of that
    /// order, daub4: tent).
    #[arg(help_heading = "Method and quality", long)]
    pub(crate) kernel: Option<String>,
    /// Numeric type of the pipeline (f64 is a host-only reference).
    #[arg(
        help_heading = "Method and quality",
        long,
        value_enum,
        default_value = "f32"
    )]
    pub(crate) numeric: Numeric,
    /// Ray-casting step in voxel units.
    #[arg(help_heading = "Method and quality", long, default_value_t = 0.5)]
    pub(crate) step: f64,
    /// Intermediate planes per slice spacing (method intermediate).
    #[arg(help_heading = "Method and quality", long, default_value_t = 4)]
    pub(crate) slices: u32,
    /// Sheet samples per voxel (0: about one per pixel).
    #[arg(help_heading = "Method and quality", long, default_value_t = 0)]
    pub(crate) sheet_res: u32,
    /// Per-voxel or separable splatting.
    #[arg(
        help_heading = "Method and quality",
        long,
        value_enum,
        default_value = "auto"
    )]
    pub(crate) splat: SplatArg,
    /// Where the high-resolution methods classify and shade.
    #[arg(
        help_heading = "Method and quality",
        long,
        value_enum,
        default_value = "pixel"
    )]
    pub(crate) classify: ClassifyArg,
    /// Pre-integrate the segments between planes with a SIDE×SIDE table
    /// (fast, complete, intermediate; 0: one sample per slab, as the
    /// thesis). `auto`: a 64² table for an unshaded scene whose transfer
    /// function is a band (transparent above its visible densities as
    /// below, so a layer can fall between two planes), none otherwise.
    #[arg(help_heading = "Method and quality", long, default_value = "auto", value_parser = parse_preintegration)]
    pub(crate) preintegration: Preintegration,
    /// Rows of the transfer-function table.
    #[arg(help_heading = "Method and quality", long, default_value_t = 1024)]
    pub(crate) lut_len: u32,
    /// Slices per plane (fast and complete, 1..=8): 2 puts a plane at every
    /// other slice, each slab two slices thick — about half the planes'
    /// work, for a coarser sampling along the view (a layer thinner than a
    /// slab is sampled once per slab, or averaged over it).
    #[arg(help_heading = "Method and quality", long, default_value_t = 1)]
    pub(crate) stride: u32,
    /// Standard splatting: footprint-table samples per voxel.
    #[arg(help_heading = "Method and quality", long, default_value_t = 8)]
    pub(crate) footprint_res: u32,
    /// Stop a ray once its transmittance is below this (0: never). The
    /// default, 2^-10, moves no pixel by more than 2^-10 of the brightest
    /// colour (0.25 grey levels unshaded).
    #[arg(help_heading = "Method and quality", long, default_value_t = crate::scene::DEFAULT_EARLY_TERMINATION)]
    pub(crate) early_termination: f32,
    /// Skip the bricks of 8³ voxels the transfer function makes transparent
    /// (a summary built once per volume; the same image either way).
    #[arg(
        help_heading = "Method and quality",
        long,
        value_enum,
        default_value = "on"
    )]
    pub(crate) skip_empty: OnOff,
    /// High-resolution methods: warp every plane into the image, or
    /// composite in sheet space at the sheet's resolution and warp once
    /// (shear-warp; faster, blurrier when the image is finer than the sheet).
    #[arg(
        help_heading = "Method and quality",
        long,
        value_enum,
        default_value = "per-plane"
    )]
    pub(crate) warp: WarpArg,
    /// What a pixel shows: ea (emission–absorption), mip or minip (the
    /// transfer function's colour at the largest or smallest density along
    /// the ray, opacity and shading ignored, the background where the ray
    /// misses the volume; ray casting and the high-resolution methods).
    #[arg(
        help_heading = "Method and quality",
        long,
        value_enum,
        default_value = "ea"
    )]
    pub(crate) mode: ModeArg,
    /// What kernels see outside the volume.
    #[arg(
        help_heading = "Method and quality",
        long,
        value_enum,
        default_value = "zero"
    )]
    pub(crate) boundary: BoundaryArg,
    /// Transfer function: a preset (ripples-surface, mri-head, xray over
    /// the window; ct-bone, ct-skin in Hounsfield units), auto (fitted to
    /// the volume's histogram), a JSON file of [d, r, g, b, a] points or a
    /// ParaView colour map (RGBPoints, spanning the window), a 3D Slicer
    /// volume property (.vp, data units), or the inline form
    /// "d,r,g,b,a;d,r,g,b,a;…" over density (alpha per world unit).
    #[arg(help_heading = "Transfer function and shading", long)]
    pub(crate) tf: Option<String>,
    /// Colour the transfer function with a colour map over the window
    /// (grey, viridis, magma, inferno, hot, coolwarm), its opacities kept.
    #[arg(help_heading = "Transfer function and shading", long)]
    pub(crate) colormap: Option<String>,
    /// Transfer function: "d,r,g,b,a;…" over density, alpha per unit
    /// length (default: for a file --tf auto, for the phantom its
    /// iso-surface band).
    #[arg(
        help_heading = "Transfer function and shading",
        long,
        conflicts_with = "tf"
    )]
    pub(crate) tf_points: Option<String>,
    /// Headlight shading.
    #[arg(
        help_heading = "Transfer function and shading",
        long,
        value_enum,
        default_value = "on"
    )]
    pub(crate) shading: OnOff,
    /// Central-difference offset for gradients, in voxels.
    #[arg(
        help_heading = "Transfer function and shading",
        long,
        default_value_t = 1.0
    )]
    pub(crate) gradient_offset: f32,
    /// X-ray mode: absorption only, image = 1 - transmittance.
    #[arg(help_heading = "Transfer function and shading", long)]
    pub(crate) absorption_only: bool,
    /// Background colour R,G,B in [0, 1].
    #[arg(
        help_heading = "Transfer function and shading",
        long,
        default_value = "0,0,0"
    )]
    pub(crate) background: String,
    /// A named view: the viewer stands on that side of the patient (RAS
    /// world; superior up for left/right/anterior/posterior, anterior up
    /// for superior/inferior). Instead of --azimuth and --elevation.
    #[arg(help_heading = "View", long, value_enum, conflicts_with_all = ["azimuth", "elevation"])]
    pub(crate) view: Option<super::view::View>,
    /// A world direction X,Y,Z to show upwards (projected onto the image;
    /// with --view or --azimuth/--elevation).
    #[arg(help_heading = "View", long, allow_hyphen_values = true)]
    pub(crate) up: Option<String>,
    /// Turns the view about its direction, degrees (the image's up towards
    /// its right), after --view or --up.
    #[arg(
        help_heading = "View",
        long,
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub(crate) roll: f64,
    /// Camera azimuth in degrees (about +y).
    #[arg(
        help_heading = "View",
        long,
        default_value_t = 20.0,
        allow_negative_numbers = true
    )]
    pub(crate) azimuth: f64,
    /// Camera elevation in degrees.
    #[arg(
        help_heading = "View",
        long,
        default_value_t = 35.0,
        allow_negative_numbers = true
    )]
    pub(crate) elevation: f64,
    /// Zoom (1 fits the volume diagonal to the image).
    #[arg(help_heading = "View", long, default_value_t = 1.3)]
    pub(crate) zoom: f64,
    /// Image size WxH.
    #[arg(help_heading = "View", long, default_value = "256x256")]
    pub(crate) size: String,
    /// Render at WxH and magnify bilinearly to --size (pixel centres
    /// aligned, 8-bit integer arithmetic, as the firmware's magnified
    /// frame): for a volume coarser than the image, most of the frame's
    /// cost for a little blur. --pan stays in the output's pixels.
    #[arg(help_heading = "View", long)]
    pub(crate) render_size: Option<String>,
    /// Pan X,Y: where the volume's centre appears, in pixels from the
    /// image's centre (right, down).
    #[arg(
        help_heading = "View",
        long,
        default_value = "0,0",
        allow_hyphen_values = true
    )]
    pub(crate) pan: String,
    /// --method wavelet on a volume: compress it on the fly with this
    /// family (haar, daub4, bspline2, bspline3, bspline4).
    #[arg(
        help_heading = "Wavelet splatting (--method wavelet)",
        long,
        default_value = DEFAULT_WAVELET
    )]
    pub(crate) wavelet: String,
    /// --method wavelet on a volume: decomposition levels, or auto (the
    /// deepest whose coarsest band keeps 8 samples along every axis).
    #[arg(
        help_heading = "Wavelet splatting (--method wavelet)",
        long,
        default_value_t = DEFAULT_LEVELS
    )]
    pub(crate) levels: LevelCount,
    /// --method wavelet on a volume: drop details below this magnitude.
    #[arg(
        help_heading = "Wavelet splatting (--method wavelet)",
        long,
        default_value_t = 0.0
    )]
    pub(crate) threshold: f64,
    /// --method wavelet on a volume: keep at most this fraction instead.
    #[arg(help_heading = "Wavelet splatting (--method wavelet)", long)]
    pub(crate) keep: Option<f64>,
    /// --method wavelet: leave out the finest L detail levels.
    #[arg(
        help_heading = "Wavelet splatting (--method wavelet)",
        long,
        default_value_t = 0
    )]
    pub(crate) lod_drop: u32,
    /// --method wavelet: render only this detail level (0 = coarsest). Its
    /// values are signed: they are windowed (--band-window) onto the
    /// transfer function, by default the `diverging` preset.
    #[arg(help_heading = "Wavelet splatting (--method wavelet)", long)]
    pub(crate) band: Option<u32>,
    /// --band's window LO,HI: the band's values LO..HI map onto densities
    /// 0..1 (default: ± the largest value one of its coefficients adds, so
    /// 0.5 is zero).
    #[arg(
        help_heading = "Wavelet splatting (--method wavelet)",
        long,
        allow_hyphen_values = true
    )]
    pub(crate) band_window: Option<String>,
    /// --method wavelet: the finest N kept levels are splatted from their
    /// coefficients on every plane; the coarser ones are synthesised once
    /// into a grid of 4 bytes per voxel / 8^N (0: the whole volume, the
    /// fastest; 1: an eighth; more: less memory, slower), or auto: the
    /// fewest whose grid takes at most a quarter of --max-memory.
    #[arg(
        help_heading = "Wavelet splatting (--method wavelet)",
        long,
        default_value_t = LevelCount::Auto
    )]
    pub(crate) sparse_levels: LevelCount,
    /// Output: the PNG of `render` (default out.png), the folder of
    /// `tradeoff` (default ./tradeoff).
    #[arg(help_heading = "Output", long, short)]
    pub(crate) output: Option<PathBuf>,
    /// Write an RGBA PNG: the opacity as alpha, straight colour without the
    /// background (so the image can be laid over anything).
    #[arg(help_heading = "Output", long)]
    pub(crate) alpha: bool,
    /// Bits per PNG channel: 8, or 16 (quantised from the linear colour).
    #[arg(help_heading = "Output", long, default_value_t = 8, value_parser = clap::value_parser!(u8).range(8..=16))]
    pub(crate) bits: u8,
    /// Turntable: N frames around the vertical axis (azimuth + 360° k/N),
    /// written as OUTPUT-000.png … and OUTPUT as an animated PNG.
    #[arg(help_heading = "Output", long, default_value_t = 0)]
    pub(crate) orbit: u32,
    /// Write statistics as JSON here.
    #[arg(help_heading = "Output", long)]
    pub(crate) stats: Option<PathBuf>,
    /// Compare the output against this PNG (error in the statistics).
    #[arg(help_heading = "Output", long)]
    pub(crate) reference: Option<PathBuf>,
    /// Read options from a JSON scene file ({"flag": value, …}, as written by
    /// --write-json); flags given on the command line win.
    #[arg(help_heading = "Output", long)]
    pub(crate) json: Option<PathBuf>,
    /// Write every effective option of this render as a JSON scene file.
    #[arg(help_heading = "Output", long)]
    pub(crate) write_json: Option<PathBuf>,
    /// Threads (0: all cores). The image does not depend on it.
    #[arg(help_heading = "Performance", long, default_value_t = 0)]
    pub(crate) threads: usize,
    /// Rows per tile (0: the thinnest band from 32 rows that reconstructs at
    /// most twice the sheet samples of the cheapest). Every tile
    /// reconstructs the sheet region it sees: small tiles repeat work at
    /// oblique views, large ones fall out of the cache.
    #[arg(help_heading = "Performance", long, default_value_t = 0)]
    pub(crate) tile_rows: u32,
    /// Columns per tile (0: with early termination and both 0, square
    /// tiles from 32 pixels spanning at least 32 sheet samples — a tile
    /// stops where its pixels have finished; otherwise the image's width).
    #[arg(help_heading = "Performance", long, default_value_t = 0)]
    pub(crate) tile_cols: u32,
    /// Render this many times and report the median time.
    #[arg(help_heading = "Performance", long, default_value_t = 1)]
    pub(crate) repeat: u32,
    /// Render across the ranks of an MPI job (`mpirun -np N hisplat render
    /// --distributed …`; a build with the `mpi` feature): each rank renders
    /// one slab of the volume across z, the partial images composite in
    /// visibility order, rank 0 writes the outputs. Without mpirun: one rank.
    #[arg(help_heading = "Performance", long)]
    pub(crate) distributed: bool,
}

/// Parses `N` comma-separated values.
pub(crate) fn parse_list<T: std::str::FromStr>(s: &str, n: usize, flag: &str) -> Result<Vec<T>> {
    let v: Vec<T> = s
        .split(',')
        .map(|x| x.trim().parse::<T>())
        .collect::<std::result::Result<_, _>>()
        .map_err(|_| {
            Error::usage(format!(
                "{flag} `{s}`: expected {n} comma-separated numbers"
            ))
        })?;
    if v.len() != n {
        return Err(Error::usage(format!(
            "{flag} `{s}`: expected {n} comma-separated numbers"
        )));
    }
    Ok(v)
}

pub(crate) fn method_name(m: MethodArg) -> String {
    m.to_possible_value()
        .map_or_else(String::new, |v| v.get_name().to_owned())
}

/// `--window LO,HI`, if given: finite, `LO < HI` (a reversed, empty or
/// NaN window is refused, not replaced).
pub(crate) fn parse_window(w: Option<&str>) -> Result<Option<(f32, f32)>> {
    let Some(text) = w else {
        return Ok(None);
    };
    let v = parse_list::<f32>(text, 2, "--window")?;
    if !(v[0].is_finite() && v[1].is_finite() && v[0] < v[1]) {
        return Err(Error::usage(format!(
            "--window `{text}`: needs finite LO < HI"
        )));
    }
    Ok(Some((v[0], v[1])))
}

pub(crate) fn parse_size(s: &str) -> Result<(u32, u32)> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| Error::usage(format!("size `{s}` is not WxH")))?;
    let p = |v: &str| match v.parse::<u32>() {
        Ok(0) => Err(Error::usage(format!(
            "size `{s}`: an image has at least one pixel a side"
        ))),
        Ok(n) => Ok(n),
        Err(_) => Err(Error::usage(format!("size `{s}` is not WxH"))),
    };
    Ok((p(w)?, p(h)?))
}

/// `--preintegration`: a table side (0: none), or `auto`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Preintegration {
    Auto,
    Side(u32),
}

fn parse_preintegration(text: &str) -> std::result::Result<Preintegration, String> {
    match text {
        "auto" => Ok(Preintegration::Auto),
        n => n
            .parse()
            .map(Preintegration::Side)
            .map_err(|_| format!("{n}: a table side (0: none) or auto")),
    }
}
