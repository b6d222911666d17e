//! Volume files: NumPy `.npy`, NIfTI-1 (`.nii`, `.nii.gz`, `.hdr`/`.img`),
//! NRRD (`.nrrd`, `.nhdr`; raw or gzip), MetaImage (`.mhd`/`.mha`), DICOM
//! (a folder of one series, or a multi-frame file) and raw samples with
//! explicit dimensions.
//!
//! u8 and u16 samples stay as they are; every other type becomes f32
//! (after NIfTI's `scl_slope`/`scl_inter`). Densities come through the
//! window `--window LO,HI` or [`Loaded::default_window`] (u8: the type's
//! range, everything else: the data range). NaN and
//! ±Inf samples are counted and reported; the core maps NaN and -Inf to
//! density 0 and +Inf to 1. Every rejection names the file and the reason;
//! sizes are checked before anything is allocated.

mod dicom;
mod header;
mod metaimage;
mod nifti;
mod nrrd;
mod orientation;
mod store;
mod write;

pub use orientation::{Orientation, OBLIQUE_DEGREES};

pub use write::{encode, save};

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};

use hisplat_core::{Samples, Volume};

use crate::budget;
use crate::error::Error;
use crate::npy;

pub use store::Store;

/// Most samples a volume read into memory may have (4 GiB of f32).
pub const MAX_SAMPLES: usize = 1 << 30;

/// Most samples a volume mapped from its file may have (64 GiB of u8;
/// the core's own limit is far above).
pub const MAX_MAPPED_SAMPLES: usize = 1 << 36;

/// Loaded samples.
#[derive(Clone, Debug, PartialEq)]
pub enum Data {
    /// 8-bit unsigned.
    U8(Store<u8>),
    /// 16-bit unsigned.
    U16(Store<u16>),
    /// Everything else, converted.
    F32(Store<f32>),
}

impl Data {
    /// The core's view of the samples.
    pub fn samples(&self) -> Samples<'_> {
        match self {
            Data::U8(v) => Samples::U8(v),
            Data::U16(v) => Samples::U16(v),
            Data::F32(v) => Samples::F32(v),
        }
    }

    /// Whether the samples are mapped from their file (not read).
    pub fn is_mapped(&self) -> bool {
        match self {
            Data::U8(s) => s.is_mapped(),
            Data::U16(s) => s.is_mapped(),
            Data::F32(s) => s.is_mapped(),
        }
    }
}

/// A volume read from a file.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// Samples along x, y, z.
    pub dims: [usize; 3],
    /// Spacing along x, y, z.
    pub spacing: [f64; 3],
    /// The samples, x fastest.
    pub data: Data,
    /// Smallest and largest finite value the data hold ([`Loaded::range`]):
    /// found on first use for integer samples, so a mapped volume is not
    /// read for it unless something asks (a window from the data, `info`).
    pub(crate) range: std::sync::OnceLock<(f32, f32)>,
    /// NaN and infinite samples found.
    pub non_finite: usize,
    /// The files the volume was read from (a header and its data file).
    pub files: Vec<PathBuf>,
    /// Where the voxels lie in the patient, when the file says
    /// ([`Loaded::to_ras`] puts them in RAS order).
    pub orientation: Option<Orientation>,
}

impl PartialEq for Loaded {
    fn eq(&self, o: &Loaded) -> bool {
        (self.dims, self.spacing, &self.data, self.non_finite)
            == (o.dims, o.spacing, &o.data, o.non_finite)
            && (&self.files, &self.orientation) == (&o.files, &o.orientation)
            && self.range() == o.range()
    }
}

impl Loaded {
    /// Smallest and largest finite value the data hold (`(0, 0)` for no
    /// samples; `(0, 1)` when none is finite).
    pub fn range(&self) -> (f32, f32) {
        *self.range.get_or_init(|| match &self.data {
            // Integer samples: the range the data use (what `info`
            // reports), not the type's.
            Data::U8(v) => int_range(v.iter().map(|&x| x as f32)),
            Data::U16(v) => int_range(v.iter().map(|&x| x as f32)),
            Data::F32(v) => float_range(v).0,
        })
    }

    /// The window samples are read through when no `--window` is given:
    /// none for u8 (density `v / 255`, the type's range: 8-bit scans and
    /// phantoms use it whole), the finite data range for every other type
    /// (what napari and VTK show: a 12-bit scan in u16 or an int16 CT would
    /// otherwise use a sliver of the type's range and render nearly black).
    /// A constant volume gets `(v, v + 1)`.
    pub fn default_window(&self) -> Option<(f32, f32)> {
        match self.data {
            Data::U8(_) => None,
            _ => {
                let (lo, hi) = self.range();
                Some(if hi > lo { (lo, hi) } else { (lo, lo + 1.0) })
            }
        }
    }

    /// The core's view of the samples through `window` (`--window LO,HI`
    /// in stored units, after any rescale slope; default:
    /// [`Loaded::default_window`]).
    pub fn volume(&self, window: Option<(f32, f32)>) -> Res<Volume<'_>> {
        let mut vol = Volume::new(self.data.samples(), self.dims)
            .and_then(|v| v.with_spacing(self.spacing))?;
        if let Some((lo, hi)) = window.or(self.default_window()) {
            vol = vol
                .with_window(lo, hi)
                .map_err(|e| Error::usage(format!("--window: {e}")))?;
        }
        Ok(vol)
    }

    /// Every sample's normalised density (see [`Loaded::volume`]), x fastest.
    pub fn densities(&self, window: Option<(f32, f32)>) -> Res<Vec<f64>> {
        let vol = self.volume(window)?;
        Ok((0..self.dims.iter().product())
            .map(|i| vol.density_f64(i))
            .collect())
    }
}

/// Sample types of raw and header-described data.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// u8
    U8,
    /// i8
    I8,
    /// u16
    U16,
    /// i16
    I16,
    /// u32
    U32,
    /// i32
    I32,
    /// f32
    F32,
    /// f64
    F64,
}

impl Kind {
    /// Bytes per sample.
    pub fn size(self) -> usize {
        match self {
            Kind::U8 | Kind::I8 => 1,
            Kind::U16 | Kind::I16 => 2,
            Kind::U32 | Kind::I32 | Kind::F32 => 4,
            Kind::F64 => 8,
        }
    }

    /// From a CLI name (`u8`, `i16`, `f32`, …).
    pub fn parse(s: &str) -> Res<Kind> {
        Ok(match s {
            "u8" | "uint8" => Kind::U8,
            "i8" | "int8" => Kind::I8,
            "u16" | "uint16" => Kind::U16,
            "i16" | "int16" => Kind::I16,
            "u32" | "uint32" => Kind::U32,
            "i32" | "int32" => Kind::I32,
            "f32" | "float32" | "float" => Kind::F32,
            "f64" | "float64" | "double" => Kind::F64,
            _ => {
                return Err(Error::usage(format!(
                    "unknown sample type `{s}` (u8, i8, u16, i16, u32, i32, f32, f64)"
                )))
            }
        })
    }
}

/// How to read a raw file.
#[derive(Clone, Copy, Debug)]
pub struct RawSpec {
    /// Samples along x, y, z.
    pub dims: [usize; 3],
    /// Sample type.
    pub kind: Kind,
    /// Big-endian samples.
    pub big_endian: bool,
    /// Spacing.
    pub spacing: [f64; 3],
}

type Res<T> = crate::error::Result<T>;

fn fail<T>(path: &Path, why: impl std::fmt::Display) -> Res<T> {
    Err(Error::format(path, why))
}

/// Checked sample count within [`MAX_SAMPLES`].
fn count(path: &Path, dims: [usize; 3]) -> Res<usize> {
    count_within(path, dims, MAX_SAMPLES)
}

/// Checked sample count within `limit`.
fn count_within(path: &Path, dims: [usize; 3], limit: usize) -> Res<usize> {
    if dims.contains(&0) {
        return fail(path, format!("dimension of zero in {dims:?}"));
    }
    match dims.iter().try_fold(1usize, |a, &d| a.checked_mul(d)) {
        Some(n) if n <= limit => Ok(n),
        _ => fail(
            path,
            format!("dimensions {dims:?} exceed the limit of {limit} samples"),
        ),
    }
}

/// How to read a volume file beyond what it says itself.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Headerless files: their layout.
    pub raw: Option<RawSpec>,
    /// `.npy`: the volume axis each array index names.
    pub axes: npy::Axes,
    /// 4D NIfTI: the frame (time point, component) to read.
    pub frame: usize,
    /// A DICOM folder: the series (`SeriesInstanceUID`) to read.
    pub series: Option<String>,
}

/// Reads a volume; `raw` describes headerless files. [`Loaded::files`]
/// names every file read, the given one first.
pub fn load(path: &Path, raw: Option<RawSpec>) -> Res<Loaded> {
    load_with(
        path,
        &Options {
            raw,
            ..Options::default()
        },
    )
}

/// Reads a volume as [`load`] does, with every [`Options`] field.
pub fn load_with(path: &Path, opts: &Options) -> Res<Loaded> {
    let mut loaded = read_any(path, opts)?;
    loaded.files.retain(|p| p != path);
    loaded.files.insert(0, path.to_path_buf());
    Ok(loaded)
}

fn read_any(path: &Path, opts: &Options) -> Res<Loaded> {
    let name = path.to_string_lossy().to_lowercase();
    if let Some(spec) = opts.raw {
        if let Some(l) = map_exact(path, 0, spec)? {
            return Ok(l);
        }
        let n = count(path, spec.dims)?;
        let bytes = read_limited(path, n * spec.kind.size())?;
        return decode(
            path,
            spec.dims,
            spec.spacing,
            spec.kind,
            spec.big_endian,
            &bytes,
            1.0,
            0.0,
        );
    }
    if path.is_dir() || name.ends_with(".dcm") || dicom::is_dicom(path) {
        return dicom::read(path, opts.series.as_deref());
    }
    if name.ends_with(".npy") {
        let (dims, v) = npy::read(path, opts.axes)?;
        count(path, dims)?;
        let data = match v {
            npy::Values::U8(v) => Data::U8(v.into()),
            npy::Values::U16(v) => Data::U16(v.into()),
            npy::Values::F64(v) => {
                Data::F32(v.iter().map(|&x| x as f32).collect::<Vec<_>>().into())
            }
        };
        return Ok(finish(dims, [1.0; 3], data));
    }
    if name.ends_with(".nii") || name.ends_with(".nii.gz") || name.ends_with(".hdr") {
        return nifti::read(path, opts.frame);
    }
    if name.ends_with(".img") {
        // An Analyze/NIfTI pair named by its data file: read the header.
        let mut loaded = nifti::read(&path.with_extension("hdr"), opts.frame)?;
        loaded.files.push(path.with_extension("hdr"));
        return Ok(loaded);
    }
    if name.ends_with(".nrrd") || name.ends_with(".nhdr") {
        return nrrd::read(path);
    }
    if name.ends_with(".mhd") || name.ends_with(".mha") {
        return metaimage::read(path);
    }
    fail(
        path,
        "unknown format (known: .npy, .nii, .nii.gz, .hdr/.img, .nrrd, .nhdr, .mhd, .mha, DICOM files or a folder of one DICOM series; raw files need --dims and --type)",
    )
}

/// Reads exactly `len` bytes of a file (refusing a shorter or longer one).
pub(crate) fn read_limited(path: &Path, len: usize) -> Res<Vec<u8>> {
    exact_size(path, len as u64)?;
    budget::check(path.display(), Some(len as u64))?;
    fs::read(path).map_err(|e| Error::io(path, e))
}

/// Refuses a file that is not a regular one of exactly `len` bytes.
fn exact_size(path: &Path, len: u64) -> Res<()> {
    let meta = regular(path)?;
    if meta.len() != len {
        return fail(
            path,
            format!(
                "{} bytes, but the dimensions and type need {len}",
                meta.len()
            ),
        );
    }
    Ok(())
}

/// [`mapped`] for a data file that must hold exactly `offset` bytes and the
/// samples (refused otherwise, naming both sizes).
pub(super) fn map_exact(path: &Path, offset: u64, spec: RawSpec) -> Res<Option<Loaded>> {
    let n = count_within(path, spec.dims, MAX_MAPPED_SAMPLES)? as u64;
    let len = n
        .checked_mul(spec.kind.size() as u64)
        .and_then(|b| b.checked_add(offset));
    let len = len.ok_or_else(|| Error::format(path, "size overflows"))?;
    exact_size(path, len)?;
    mapped(path, offset, spec)
}

/// [`map_exact`] for a header's raw data `file` (named relative to the
/// header at `header`), the samples from byte `offset`.
pub(super) fn map_beside(
    header: &Path,
    file: &str,
    offset: u64,
    (dims, kind, big_endian, spacing): ([usize; 3], Kind, bool, [f64; 3]),
) -> Res<Option<Loaded>> {
    let p = header.parent().unwrap_or(Path::new(".")).join(file);
    let spec = RawSpec {
        dims,
        kind,
        big_endian,
        spacing,
    };
    map_exact(&p, offset, spec)
}

/// Whether samples of `kind` stored in this byte order (`big`) are what
/// [`Data`] holds, as they are: u8, or u16 in the host's byte order.
pub(super) fn mappable(kind: Kind, big: bool) -> bool {
    let native = big == cfg!(target_endian = "big");
    kind == Kind::U8 || (kind == Kind::U16 && native)
}

/// The samples of `dims` stored from byte `offset` of `path`, mapped in
/// place when they can be used as stored — u8, or u16 in the host's byte
/// order, neither rescaled — or `None` (the caller reads and converts
/// them). A mapped volume is not read into memory: only the pages a render
/// touches are, by the kernel, and they stay droppable (out-of-core).
fn mapped(path: &Path, offset: u64, spec: RawSpec) -> Res<Option<Loaded>> {
    let RawSpec {
        dims,
        kind,
        big_endian: big,
        spacing,
    } = spec;
    let n = count_within(path, dims, MAX_MAPPED_SAMPLES)?;
    let data = match kind {
        _ if !mappable(kind, big) => None,
        Kind::U8 => Store::map(path, offset, n)?.map(Data::U8),
        _ => Store::map(path, offset, n)?.map(Data::U16),
    };
    let Some(data) = data else { return Ok(None) };
    if spacing.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
        return fail(path, format!("spacing {spacing:?} is not positive"));
    }
    let mut loaded = finish(dims, spacing, data);
    loaded.files.push(path.to_path_buf());
    Ok(Some(loaded))
}

/// A regular file's metadata: a device, FIFO or folder named as a volume
/// or its data file is refused (`/dev/zero` would never end, a FIFO might
/// never answer).
fn regular(path: &Path) -> Res<fs::Metadata> {
    let meta = fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if !meta.is_file() {
        return fail(path, "not a regular file");
    }
    Ok(meta)
}

/// Reads a whole regular file within the memory budget.
pub(crate) fn read_file(path: &Path) -> Res<Vec<u8>> {
    let meta = regular(path)?;
    budget::check(path.display(), Some(meta.len()))?;
    fs::read(path).map_err(|e| Error::io(path, e))
}

/// Reads `len` bytes from `r` (a decompressor), refusing more or fewer.
/// The need is checked against the memory budget first, and the buffer
/// grows only as data arrives: a tiny stream claiming gigabytes ends early
/// without allocating them.
fn read_exact_stream(path: &Path, r: impl Read, len: usize) -> Res<Vec<u8>> {
    budget::check(path.display(), Some(len as u64))?;
    let mut out = Vec::with_capacity(len.min(1 << 24));
    r.take(len as u64 + 1)
        .read_to_end(&mut out)
        .or_else(|e| fail(path, format!("damaged compressed data ({e})")))?;
    match out.len().cmp(&len) {
        std::cmp::Ordering::Less => fail(
            path,
            format!(
                "compressed data ended early: {} of the {len} bytes the header describes",
                out.len()
            ),
        ),
        std::cmp::Ordering::Greater => fail(path, "more data than the header describes"),
        std::cmp::Ordering::Equal => Ok(out),
    }
}

/// The smallest and largest of `v` ((0, 0) when empty).
fn int_range(v: impl Iterator<Item = f32>) -> (f32, f32) {
    v.fold(None, |r: Option<(f32, f32)>, x| {
        Some(r.map_or((x, x), |(lo, hi)| (lo.min(x), hi.max(x))))
    })
    .unwrap_or((0.0, 0.0))
}

/// The finite range of `v` (`(0, 1)` when none is finite) and how many
/// samples are NaN or infinite.
fn float_range(v: &[f32]) -> ((f32, f32), usize) {
    let (mut lo, mut hi, mut bad) = (f32::INFINITY, f32::NEG_INFINITY, 0);
    for &x in v {
        if x.is_finite() {
            lo = lo.min(x);
            hi = hi.max(x);
        } else {
            bad += 1;
        }
    }
    if lo > hi {
        (lo, hi) = (0.0, 1.0);
    }
    ((lo, hi), bad)
}

fn finish(dims: [usize; 3], spacing: [f64; 3], data: Data) -> Loaded {
    // Float samples are counted for non-finite values at once (the load
    // says how many); integer ones are scanned for their range on use.
    let range = std::sync::OnceLock::new();
    let mut non_finite = 0;
    if let Data::F32(v) = &data {
        let (r, bad) = float_range(v);
        let _ = range.set(r);
        non_finite = bad;
    }
    Loaded {
        dims,
        spacing,
        data,
        range,
        non_finite,
        files: Vec::new(),
        orientation: None,
    }
}

#[allow(clippy::too_many_arguments)]
fn decode(
    path: &Path,
    dims: [usize; 3],
    spacing: [f64; 3],
    kind: Kind,
    big: bool,
    bytes: &[u8],
    slope: f64,
    inter: f64,
) -> Res<Loaded> {
    let n = count(path, dims)?;
    // Every format's data must be exactly what its header describes.
    if bytes.len() != n * kind.size() {
        return fail(
            path,
            format!(
                "{} data bytes, but {dims:?} samples of {kind:?} need {}",
                bytes.len(),
                n * kind.size()
            ),
        );
    }
    if spacing.iter().any(|s| !(s.is_finite() && *s > 0.0)) {
        return fail(path, format!("spacing {spacing:?} is not positive"));
    }
    budget::check(path.display(), budget::bytes(n, 4))?;
    let word = |c: &[u8]| -> u64 {
        let mut v = 0u64;
        if big {
            for &x in c {
                v = v << 8 | x as u64;
            }
        } else {
            for &x in c.iter().rev() {
                v = v << 8 | x as u64;
            }
        }
        v
    };
    let scaled = slope != 1.0 || inter != 0.0;
    let data = match kind {
        Kind::U8 if !scaled => Data::U8(bytes.to_vec().into()),
        Kind::U16 if !scaled => Data::U16(
            bytes
                .chunks_exact(2)
                .map(|c| word(c) as u16)
                .collect::<Vec<_>>()
                .into(),
        ),
        _ => Data::F32(Store::Owned(
            bytes
                .chunks_exact(kind.size())
                .map(|c| {
                    let w = word(c);
                    let v = match kind {
                        Kind::U8 => w as f64,
                        Kind::I8 => w as u8 as i8 as f64,
                        Kind::U16 => w as f64,
                        Kind::I16 => w as u16 as i16 as f64,
                        Kind::U32 => w as f64,
                        Kind::I32 => w as u32 as i32 as f64,
                        Kind::F32 => f32::from_bits(w as u32) as f64,
                        Kind::F64 => f64::from_bits(w),
                    };
                    (v * slope + inter) as f32
                })
                .collect(),
        )),
    };
    let mut loaded = finish(dims, spacing, data);
    loaded.files.push(path.to_path_buf());
    Ok(loaded)
}
