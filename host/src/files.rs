//! Volume files: NumPy `.npy`, NIfTI-1 (`.nii`, `.nii.gz`, `.hdr`/`.img`),
//! NRRD (`.nrrd`, `.nhdr`; raw or gzip), MetaImage (`.mhd`/`.mha`) and raw
//! samples with explicit dimensions.
//!
//! u8 and u16 samples stay as they are (density `v/255`, `v/65535`); every
//! other type becomes f32 (after NIfTI's `scl_slope`/`scl_inter`), with the
//! density window taken from `--window` or the finite data range. NaN and
//! ±Inf samples are counted and reported; the core maps NaN and -Inf to
//! density 0 and +Inf to 1. Every rejection names the file and the reason;
//! sizes are checked before anything is allocated.

use std::fs;
use std::io::Read;
use std::path::{Path, PathBuf};

use hisplat_core::{Samples, Volume};

use crate::npy;

/// Most samples a volume may have (4 GiB of f32).
pub const MAX_SAMPLES: usize = 1 << 30;

/// Loaded samples.
#[derive(Clone, Debug, PartialEq)]
pub enum Data {
    /// 8-bit unsigned.
    U8(Vec<u8>),
    /// 16-bit unsigned.
    U16(Vec<u16>),
    /// Everything else, converted.
    F32(Vec<f32>),
}

/// A volume read from a file.
#[derive(Clone, Debug, PartialEq)]
pub struct Loaded {
    /// Samples along x, y, z.
    pub dims: [usize; 3],
    /// Spacing along x, y, z.
    pub spacing: [f64; 3],
    /// The samples, x fastest.
    pub data: Data,
    /// Smallest and largest finite value (f32 data) or the type's range.
    pub range: (f32, f32),
    /// NaN and infinite samples found.
    pub non_finite: usize,
}

impl Loaded {
    /// The core's view of the samples: u8 and u16 normalised by their type,
    /// f32 by `window` (default: the data range).
    pub fn volume(&self, window: Option<(f32, f32)>) -> Result<Volume<'_>, String> {
        let samples = match &self.data {
            Data::U8(v) => Samples::U8(v),
            Data::U16(v) => Samples::U16(v),
            Data::F32(v) => Samples::F32(v),
        };
        let mut vol = Volume::new(samples, self.dims)
            .and_then(|v| v.with_spacing(self.spacing))
            .map_err(|e| e.to_string())?;
        if matches!(self.data, Data::F32(_)) {
            let (lo, hi) = window.unwrap_or(self.range);
            let (lo, hi) = if hi > lo { (lo, hi) } else { (lo, lo + 1.0) };
            vol = vol
                .with_window(lo, hi)
                .map_err(|e| format!("--window: {e}"))?;
        }
        Ok(vol)
    }

    /// Every sample's normalised density (see [`Loaded::volume`]), x fastest.
    pub fn densities(&self, window: Option<(f32, f32)>) -> Result<Vec<f64>, String> {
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
    pub fn parse(s: &str) -> Result<Kind, String> {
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
                return Err(format!(
                    "unknown sample type `{s}` (u8, i8, u16, i16, u32, i32, f32, f64)"
                ))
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

type Res<T> = Result<T, String>;

fn fail<T>(path: &Path, why: impl std::fmt::Display) -> Res<T> {
    Err(format!("{}: {why}", path.display()))
}

/// Checked sample count within [`MAX_SAMPLES`].
fn count(path: &Path, dims: [usize; 3]) -> Res<usize> {
    if dims.contains(&0) {
        return fail(path, format!("dimension of zero in {dims:?}"));
    }
    match dims.iter().try_fold(1usize, |a, &d| a.checked_mul(d)) {
        Some(n) if n <= MAX_SAMPLES => Ok(n),
        _ => fail(
            path,
            format!("dimensions {dims:?} exceed the limit of {MAX_SAMPLES} samples"),
        ),
    }
}

/// Reads a volume; `raw` describes headerless files.
pub fn load(path: &Path, raw: Option<RawSpec>) -> Res<Loaded> {
    let name = path.to_string_lossy().to_lowercase();
    if let Some(spec) = raw {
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
    if name.ends_with(".npy") {
        let (dims, v) = npy::read_f64(path)?;
        count(path, dims)?;
        return Ok(finish(
            dims,
            [1.0; 3],
            Data::F32(v.iter().map(|&x| x as f32).collect()),
        ));
    }
    if name.ends_with(".nii") || name.ends_with(".nii.gz") || name.ends_with(".hdr") {
        return nifti(path);
    }
    if name.ends_with(".nrrd") || name.ends_with(".nhdr") {
        return nrrd(path);
    }
    if name.ends_with(".mhd") || name.ends_with(".mha") {
        return metaimage(path);
    }
    fail(
        path,
        "unknown format (known: .npy, .nii, .nii.gz, .hdr/.img, .nrrd, .nhdr, .mhd, .mha; raw files need --dims and --type)",
    )
}

/// Reads exactly `len` bytes of a file (refusing a shorter or longer one).
fn read_limited(path: &Path, len: usize) -> Res<Vec<u8>> {
    let meta = fs::metadata(path).or_else(|e| fail(path, e))?;
    if meta.len() != len as u64 {
        return fail(
            path,
            format!(
                "{} bytes, but the dimensions and type need {len}",
                meta.len()
            ),
        );
    }
    fs::read(path).or_else(|e| fail(path, e))
}

/// Reads `len` bytes from `r` (a decompressor), refusing more or fewer:
/// a damaged or oversized stream cannot allocate beyond `len`.
fn read_exact_stream(path: &Path, mut r: impl Read, len: usize) -> Res<Vec<u8>> {
    let mut out = vec![0u8; len];
    r.read_exact(&mut out).or_else(|e| {
        fail(
            path,
            format!("compressed data ended early or is damaged ({e})"),
        )
    })?;
    let mut probe = [0u8; 1];
    match r.read(&mut probe) {
        Ok(0) => Ok(out),
        Ok(_) => fail(path, "more data than the header describes"),
        Err(e) => fail(path, format!("damaged compressed data ({e})")),
    }
}

fn finish(dims: [usize; 3], spacing: [f64; 3], data: Data) -> Loaded {
    let (range, non_finite) = match &data {
        Data::U8(_) => ((0.0, 255.0), 0),
        Data::U16(_) => ((0.0, 65535.0), 0),
        Data::F32(v) => {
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
    };
    Loaded {
        dims,
        spacing,
        data,
        range,
        non_finite,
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
        Kind::U8 if !scaled => Data::U8(bytes.to_vec()),
        Kind::U16 if !scaled => Data::U16(bytes.chunks_exact(2).map(|c| word(c) as u16).collect()),
        _ => Data::F32(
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
        ),
    };
    Ok(finish(dims, spacing, data))
}

fn nifti(path: &Path) -> Res<Loaded> {
    let name = path.to_string_lossy().to_lowercase();
    let file = fs::read(path).or_else(|e| fail(path, e))?;
    let bytes = if name.ends_with(".gz") {
        // The header says how much to expect; read it first.
        let mut d = flate2::read::GzDecoder::new(&file[..]);
        let mut head = vec![0u8; 352];
        d.read_exact(&mut head[..348])
            .or_else(|_| fail(path, "gzip stream shorter than a NIfTI-1 header"))?;
        let (dims, kind, _, _, _, offset, _) = nifti_header(path, &head)?;
        let need = (offset.max(348)).checked_add(count(path, dims)? * kind.size());
        let need = need.ok_or_else(|| format!("{}: size overflows", path.display()))?;
        let rest = read_exact_stream(path, d, need - 348)?;
        head.truncate(348);
        head.extend_from_slice(&rest);
        head
    } else {
        file
    };
    if bytes.len() < 348 {
        return fail(path, "shorter than a NIfTI-1 header (348 bytes)");
    }
    let (dims, kind, big, spacing, (slope, inter), offset, single) = nifti_header(path, &bytes)?;
    let n = count(path, dims)?;
    if single {
        let data = bytes.get(offset..).unwrap_or(&[]);
        decode(path, dims, spacing, kind, big, data, slope, inter)
    } else {
        let img = PathBuf::from(path).with_extension("img");
        let data = read_limited(&img, n * kind.size())?;
        decode(&img, dims, spacing, kind, big, &data, slope, inter)
    }
}

type NiftiHeader = ([usize; 3], Kind, bool, [f64; 3], (f64, f64), usize, bool);

fn nifti_header(path: &Path, h: &[u8]) -> Res<NiftiHeader> {
    let le = i32::from_le_bytes(h[0..4].try_into().unwrap()) == 348;
    let be = i32::from_be_bytes(h[0..4].try_into().unwrap()) == 348;
    if !le && !be {
        return fail(path, "not a NIfTI-1 file (sizeof_hdr is not 348)");
    }
    let i16_at = |o: usize| {
        let b = [h[o], h[o + 1]];
        if le {
            i16::from_le_bytes(b)
        } else {
            i16::from_be_bytes(b)
        }
    };
    let f32_at = |o: usize| {
        let b = [h[o], h[o + 1], h[o + 2], h[o + 3]];
        if le {
            f32::from_le_bytes(b)
        } else {
            f32::from_be_bytes(b)
        }
    };
    let magic = &h[344..348];
    let single = match magic {
        b"n+1\0" => true,
        b"ni1\0" => false,
        _ => return fail(path, "NIfTI-1 magic is neither n+1 nor ni1"),
    };
    let ndim = i16_at(40);
    if !(1..=7).contains(&ndim) {
        return fail(path, format!("dim[0] = {ndim} is not 1..7"));
    }
    let mut dims = [1usize; 3];
    for (a, d) in dims.iter_mut().enumerate().take((ndim as usize).min(3)) {
        let v = i16_at(42 + 2 * a);
        if v < 1 {
            return fail(path, format!("dim[{}] = {v}", a + 1));
        }
        *d = v as usize;
    }
    for a in 3..ndim as usize {
        if i16_at(42 + 2 * a) > 1 {
            return fail(
                path,
                "4D and higher NIfTI volumes are not supported (only 3D)",
            );
        }
    }
    let kind = match i16_at(70) {
        2 => Kind::U8,
        4 => Kind::I16,
        8 => Kind::I32,
        16 => Kind::F32,
        64 => Kind::F64,
        256 => Kind::I8,
        512 => Kind::U16,
        768 => Kind::U32,
        t => return fail(path, format!("NIfTI datatype {t} is not supported")),
    };
    let spacing: [f64; 3] = core::array::from_fn(|a| {
        let v = f32_at(80 + 4 * a).abs() as f64;
        if v > 0.0 && v.is_finite() {
            v
        } else {
            1.0
        }
    });
    let offset = f32_at(108);
    if !(offset >= 0.0 && offset.is_finite()) {
        return fail(path, format!("vox_offset {offset} is invalid"));
    }
    let slope = f32_at(112) as f64;
    let inter = f32_at(116) as f64;
    let scale = if slope == 0.0 || !slope.is_finite() || !inter.is_finite() {
        (1.0, 0.0)
    } else {
        (slope, inter)
    };
    Ok((
        dims,
        kind,
        be && !le,
        spacing,
        scale,
        offset as usize,
        single,
    ))
}

/// `key: value` (NRRD) or `key = value` (MetaImage) header fields.
fn fields<'a>(text: &'a str, sep: &str) -> Vec<(String, &'a str)> {
    text.lines()
        .filter_map(|l| l.split_once(sep))
        .map(|(k, v)| (k.trim().to_lowercase(), v.trim()))
        .collect()
}

fn get<'a>(f: &[(String, &'a str)], key: &str) -> Option<&'a str> {
    f.iter().find(|(k, _)| k == key).map(|(_, v)| *v)
}

fn numbers<T: std::str::FromStr>(path: &Path, key: &str, v: &str) -> Res<Vec<T>> {
    v.split(|c: char| c.is_whitespace() || c == ',' || c == '(' || c == ')')
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<T>()
                .or_else(|_| fail(path, format!("`{key}` has a malformed number `{s}`")))
        })
        .collect()
}

fn three<T: Copy>(path: &Path, key: &str, v: Vec<T>) -> Res<[T; 3]> {
    if v.len() != 3 {
        return fail(
            path,
            format!("`{key}` needs 3 values (3D volumes only), has {}", v.len()),
        );
    }
    Ok([v[0], v[1], v[2]])
}

fn nrrd(path: &Path) -> Res<Loaded> {
    let bytes = fs::read(path).or_else(|e| fail(path, e))?;
    if !bytes.starts_with(b"NRRD000") {
        return fail(path, "not an NRRD file (magic)");
    }
    // The header ends at the first empty line.
    let end = bytes
        .windows(2)
        .position(|w| w == b"\n\n")
        .map(|p| p + 2)
        .or_else(|| {
            bytes
                .windows(4)
                .position(|w| w == b"\r\n\r\n")
                .map(|p| p + 4)
        });
    let (head_len, attached) = match end {
        Some(e) => (e, true),
        None if path.to_string_lossy().to_lowercase().ends_with(".nhdr") => (bytes.len(), false),
        None => return fail(path, "header has no blank line before the data"),
    };
    let text =
        std::str::from_utf8(&bytes[..head_len]).or_else(|_| fail(path, "header is not text"))?;
    let f = fields(text, ":");
    let kind = match get(&f, "type").unwrap_or("") {
        "uchar" | "unsigned char" | "uint8" | "uint8_t" => Kind::U8,
        "signed char" | "int8" | "int8_t" => Kind::I8,
        "ushort" | "unsigned short" | "uint16" | "uint16_t" => Kind::U16,
        "short" | "signed short" | "int16" | "int16_t" => Kind::I16,
        "uint" | "unsigned int" | "uint32" | "uint32_t" => Kind::U32,
        "int" | "signed int" | "int32" | "int32_t" => Kind::I32,
        "float" => Kind::F32,
        "double" => Kind::F64,
        t => return fail(path, format!("NRRD type `{t}` is not supported")),
    };
    if get(&f, "dimension") != Some("3") {
        return fail(path, "only 3D NRRD volumes are supported (dimension: 3)");
    }
    let dims = three(
        path,
        "sizes",
        numbers::<usize>(path, "sizes", get(&f, "sizes").unwrap_or(""))?,
    )?;
    let spacing = if let Some(s) = get(&f, "spacings") {
        three(path, "spacings", numbers::<f64>(path, "spacings", s)?)?
    } else if let Some(d) = get(&f, "space directions") {
        let v = numbers::<f64>(path, "space directions", d)?;
        if v.len() != 9 {
            return fail(path, "`space directions` needs three 3-vectors");
        }
        core::array::from_fn(|a| {
            (v[3 * a] * v[3 * a] + v[3 * a + 1] * v[3 * a + 1] + v[3 * a + 2] * v[3 * a + 2]).sqrt()
        })
    } else {
        [1.0; 3]
    };
    let big = get(&f, "endian") == Some("big");
    let n = count(path, dims)?;
    let need = n * kind.size();
    let raw_data = match get(&f, "data file").or_else(|| get(&f, "datafile")) {
        Some(file) => {
            let p = path.parent().unwrap_or(Path::new(".")).join(file);
            fs::read(&p).or_else(|e| fail(&p, e))?
        }
        None if attached => bytes[head_len..].to_vec(),
        None => return fail(path, "detached header without `data file`"),
    };
    let data = match get(&f, "encoding").unwrap_or("raw") {
        "raw" => raw_data,
        "gzip" | "gz" => {
            read_exact_stream(path, flate2::read::GzDecoder::new(&raw_data[..]), need)?
        }
        e => {
            return fail(
                path,
                format!("NRRD encoding `{e}` is not supported (raw, gzip)"),
            )
        }
    };
    decode(path, dims, spacing, kind, big, &data, 1.0, 0.0)
}

fn metaimage(path: &Path) -> Res<Loaded> {
    let bytes = fs::read(path).or_else(|e| fail(path, e))?;
    // A .mha holds the data after the ElementDataFile = LOCAL line.
    let text_end = bytes
        .windows(b"ElementDataFile".len())
        .position(|w| w == b"ElementDataFile")
        .and_then(|p| {
            bytes[p..]
                .iter()
                .position(|&b| b == b'\n')
                .map(|q| p + q + 1)
        })
        .ok_or_else(|| {
            format!(
                "{}: no ElementDataFile line (not a MetaImage header)",
                path.display()
            )
        })?;
    let text =
        std::str::from_utf8(&bytes[..text_end]).or_else(|_| fail(path, "header is not text"))?;
    let f = fields(text, "=");
    if get(&f, "ndims") != Some("3") {
        return fail(path, "only 3D MetaImage volumes are supported (NDims = 3)");
    }
    if get(&f, "compresseddata").is_some_and(|v| v.eq_ignore_ascii_case("true")) {
        return fail(path, "compressed MetaImage data is not supported");
    }
    let kind = match get(&f, "elementtype").unwrap_or("") {
        "MET_UCHAR" => Kind::U8,
        "MET_CHAR" => Kind::I8,
        "MET_USHORT" => Kind::U16,
        "MET_SHORT" => Kind::I16,
        "MET_UINT" => Kind::U32,
        "MET_INT" => Kind::I32,
        "MET_FLOAT" => Kind::F32,
        "MET_DOUBLE" => Kind::F64,
        t => {
            return fail(
                path,
                format!("MetaImage ElementType `{t}` is not supported"),
            )
        }
    };
    let dims = three(
        path,
        "DimSize",
        numbers::<usize>(path, "DimSize", get(&f, "dimsize").unwrap_or(""))?,
    )?;
    let spacing = match get(&f, "elementspacing").or_else(|| get(&f, "elementsize")) {
        Some(s) => three(
            path,
            "ElementSpacing",
            numbers::<f64>(path, "ElementSpacing", s)?,
        )?,
        None => [1.0; 3],
    };
    let big = get(&f, "binarydatabyteordermsb").or_else(|| get(&f, "elementbyteordermsb"))
        == Some("True");
    let n = count(path, dims)?;
    let file = get(&f, "elementdatafile").unwrap_or("");
    if file.eq_ignore_ascii_case("LOCAL") {
        return decode(path, dims, spacing, kind, big, &bytes[text_end..], 1.0, 0.0);
    }
    let p = path.parent().unwrap_or(Path::new(".")).join(file);
    let data = read_limited(&p, n * kind.size())?;
    decode(&p, dims, spacing, kind, big, &data, 1.0, 0.0)
}

/// Writes a float volume (x fastest) in the format its extension names:
/// `.npy`, `.nrrd` (raw, little-endian float), `.mhd` (+ `.raw` beside it)
/// or `.nii` (NIfTI-1, float32).
pub fn save(path: &Path, dims: [usize; 3], spacing: [f64; 3], data: &[f32]) -> Res<()> {
    let n = count(path, dims)?;
    if data.len() != n {
        return fail(
            path,
            format!("{} values for dimensions {dims:?}", data.len()),
        );
    }
    let name = path.to_string_lossy().to_lowercase();
    let body: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
    let write = |p: &Path, bytes: &[u8]| fs::write(p, bytes).or_else(|e| fail(p, e));
    if name.ends_with(".npy") {
        let v: Vec<f64> = data.iter().map(|&x| x as f64).collect();
        return npy::write_f64(path, dims, &v);
    }
    if name.ends_with(".nrrd") {
        let mut out = format!(
            "NRRD0004\ntype: float\ndimension: 3\nsizes: {} {} {}\nspacings: {} {} {}\nencoding: raw\nendian: little\n\n",
            dims[0], dims[1], dims[2], spacing[0], spacing[1], spacing[2]
        )
        .into_bytes();
        out.extend_from_slice(&body);
        return write(path, &out);
    }
    if name.ends_with(".mhd") {
        let raw = path.with_extension("raw");
        let raw_name = raw
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let header = format!(
            "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n\
             DimSize = {} {} {}\nElementSpacing = {} {} {}\nElementType = MET_FLOAT\nElementDataFile = {raw_name}\n",
            dims[0], dims[1], dims[2], spacing[0], spacing[1], spacing[2]
        );
        write(&raw, &body)?;
        return write(path, header.as_bytes());
    }
    if name.ends_with(".nii") {
        if dims.iter().any(|&d| d > i16::MAX as usize) {
            return fail(path, "NIfTI-1 dimensions must be below 32768");
        }
        let mut h = vec![0u8; 352];
        h[0..4].copy_from_slice(&348i32.to_le_bytes());
        let dim = [
            3i16,
            dims[0] as i16,
            dims[1] as i16,
            dims[2] as i16,
            1,
            1,
            1,
            1,
        ];
        for (i, d) in dim.iter().enumerate() {
            h[40 + 2 * i..42 + 2 * i].copy_from_slice(&d.to_le_bytes());
        }
        h[70..72].copy_from_slice(&16i16.to_le_bytes()); // float32
        h[72..74].copy_from_slice(&32i16.to_le_bytes()); // bitpix
        let pixdim = [
            1.0f32,
            spacing[0] as f32,
            spacing[1] as f32,
            spacing[2] as f32,
            1.0,
            1.0,
            1.0,
            1.0,
        ];
        for (i, p) in pixdim.iter().enumerate() {
            h[76 + 4 * i..80 + 4 * i].copy_from_slice(&p.to_le_bytes());
        }
        h[108..112].copy_from_slice(&352f32.to_le_bytes()); // vox_offset
        h[112..116].copy_from_slice(&1f32.to_le_bytes()); // scl_slope
        h[344..348].copy_from_slice(b"n+1\0");
        h.extend_from_slice(&body);
        return write(path, &h);
    }
    fail(path, "unknown output format (.npy, .nrrd, .mhd, .nii)")
}
