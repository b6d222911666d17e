//! NIfTI-1 and NIfTI-2: `.nii`, `.nii.gz`, `.hdr` + `.img`; of a 4D file
//! one frame (a time point, a component) is read.

use std::io::Read;
use std::path::{Path, PathBuf};

use super::{count, decode, fail, read_file, read_limited, Kind, Loaded, Orientation, Res};
use crate::budget;
use crate::error::Error;

/// What a header says.
struct Header {
    dims: [usize; 3],
    /// Volumes in the file (the product of dim[4..]).
    frames: usize,
    kind: Kind,
    big: bool,
    spacing: [f64; 3],
    scale: (f64, f64),
    offset: usize,
    single: bool,
    orientation: Option<Orientation>,
}

/// The header's fields, read at one version's offsets.
struct Fields<'a> {
    h: &'a [u8],
    big: bool,
    two: bool,
}

impl Fields<'_> {
    fn bytes<const N: usize>(&self, o: usize) -> [u8; N] {
        let mut b: [u8; N] = self.h[o..o + N].try_into().unwrap_or([0; N]);
        if !self.big {
            b.reverse();
        }
        b
    }
    fn i16(&self, o: usize) -> i64 {
        i16::from_be_bytes(self.bytes(o)) as i64
    }
    fn i32(&self, o: usize) -> i64 {
        i32::from_be_bytes(self.bytes(o)) as i64
    }
    fn i64(&self, o: usize) -> i64 {
        i64::from_be_bytes(self.bytes(o))
    }
    fn f32(&self, o: usize) -> f64 {
        f32::from_be_bytes(self.bytes(o)) as f64
    }
    fn f64(&self, o: usize) -> f64 {
        f64::from_be_bytes(self.bytes(o))
    }
    /// A float field: f32 in NIfTI-1 at `o1`, f64 in NIfTI-2 at `o2`.
    fn float(&self, o1: usize, o2: usize) -> f64 {
        if self.two {
            self.f64(o2)
        } else {
            self.f32(o1)
        }
    }
    /// An integer field: i16 (NIfTI-1 at `o1`) or i32 (NIfTI-2 at `o2`).
    fn code(&self, o1: usize, o2: usize) -> i64 {
        if self.two {
            self.i32(o2)
        } else {
            self.i16(o1)
        }
    }
    /// dim[i]: i16 in NIfTI-1 (offset 40), i64 in NIfTI-2 (16).
    fn dim(&self, i: usize) -> i64 {
        if self.two {
            self.i64(16 + 8 * i)
        } else {
            self.i16(40 + 2 * i)
        }
    }
    /// pixdim[i]: f32 at 76 or f64 at 104.
    fn pixdim(&self, i: usize) -> f64 {
        self.float(76 + 4 * i, 104 + 8 * i)
    }
}

/// The header's length: 348 (NIfTI-1) or 540 (NIfTI-2), by `sizeof_hdr`.
fn version(path: &Path, h: &[u8]) -> Res<(usize, bool)> {
    let word = h.get(..4).and_then(|b| <[u8; 4]>::try_from(b).ok());
    let Some(w) = word else {
        return fail(path, "shorter than a NIfTI header");
    };
    for (len, big) in [(348, false), (348, true), (540, false), (540, true)] {
        let v = if big {
            i32::from_be_bytes(w)
        } else {
            i32::from_le_bytes(w)
        };
        if v == len {
            return Ok((len as usize, big));
        }
    }
    fail(path, "not a NIfTI file (sizeof_hdr is neither 348 nor 540)")
}

pub(super) fn read(path: &Path, frame: usize) -> Res<Loaded> {
    let name = path.to_string_lossy().to_lowercase();
    if !name.ends_with(".gz") {
        if let Some(loaded) = read_mapped(path, frame)? {
            return Ok(loaded);
        }
    }
    let file = read_file(path)?;
    let bytes = if name.ends_with(".gz") {
        // The header says how much to expect; read it first.
        let mut d = flate2::read::GzDecoder::new(&file[..]);
        let mut head = vec![0u8; 540];
        d.read_exact(&mut head[..348])
            .or_else(|_| fail(path, "gzip stream shorter than a NIfTI header"))?;
        let (len, _) = version(path, &head)?;
        if len == 540 {
            d.read_exact(&mut head[348..])
                .or_else(|_| fail(path, "gzip stream shorter than a NIfTI-2 header"))?;
        }
        head.truncate(len);
        let h = header(path, &head)?;
        let n = super::count_within(path, h.dims, super::MAX_MAPPED_SAMPLES)?;
        let data = h.frames.checked_mul(n * h.kind.size());
        let need = data.and_then(|n| n.checked_add(h.offset.max(len)));
        let need = need.ok_or_else(|| Error::format(path, "size overflows"))?;
        if budget::check(path.display(), Some(need as u64)).is_err() {
            if let Some(loaded) = spool(path, &h, (len, need), &mut d, frame)? {
                return Ok(loaded);
            }
        }
        let rest = super::read_exact_stream(path, d, need - len)?;
        head.extend_from_slice(&rest);
        head
    } else {
        file
    };
    let (len, _) = version(path, &bytes)?;
    if bytes.len() < len {
        return fail(path, format!("shorter than its header ({len} bytes)"));
    }
    let h = header(path, &bytes[..len])?;
    if frame >= h.frames {
        return fail(
            path,
            format!(
                "--frame {frame}: the file holds {} frame(s) (0…{})",
                h.frames,
                h.frames - 1
            ),
        );
    }
    let n = count(path, h.dims)?;
    let size = n * h.kind.size();
    let (slope, inter) = h.scale;
    let mut loaded = if h.single {
        // Exactly the frames the header describes.
        let all = bytes.get(h.offset..).unwrap_or(&[]);
        if all.len() != size * h.frames {
            return fail(
                path,
                format!(
                    "{} data bytes, but {} frame(s) of {size} are needed",
                    all.len(),
                    h.frames
                ),
            );
        }
        let data = &all[frame * size..][..size];
        decode(path, h.dims, h.spacing, h.kind, h.big, data, slope, inter)?
    } else {
        let img = PathBuf::from(path).with_extension("img");
        let all = read_limited(&img, size * h.frames)?;
        let data = &all[frame * size..][..size];
        decode(&img, h.dims, h.spacing, h.kind, h.big, data, slope, inter)?
    };
    loaded.orientation = h.orientation;
    report_frame(path, frame, h.frames);
    Ok(loaded)
}

impl Header {
    /// The samples' layout.
    fn raw(&self) -> super::RawSpec {
        super::RawSpec {
            dims: self.dims,
            kind: self.kind,
            big_endian: self.big,
            spacing: self.spacing,
        }
    }
}

/// Where frame `frame`'s samples start in a single-file NIfTI when they
/// can be used in place — unscaled and of a type [`super::mappable`] — or
/// `None`. ([`header`] has checked that every frame's bytes fit `usize`.)
fn in_place(h: &Header, frame: usize) -> Option<u64> {
    let unscaled = h.scale == (1.0, 0.0);
    if !h.single || frame >= h.frames || !unscaled || !super::mappable(h.kind, h.big) {
        return None;
    }
    let frame_bytes = h.dims.iter().product::<usize>() * h.kind.size();
    (h.offset as u64).checked_add((frame * frame_bytes) as u64)
}

/// A mapped frame as [`read`] returns it: named by `path`, oriented, said.
fn mapped_frame(mut l: Loaded, h: &Header, path: &Path, frame: usize) -> Loaded {
    l.files = vec![path.to_path_buf()];
    l.orientation = h.orientation;
    report_frame(path, frame, h.frames);
    l
}

/// An uncompressed single-file NIfTI whose samples can be used in place
/// ([`in_place`]), mapped rather than read; `None` for every other file
/// (including damaged ones: [`read`] then says what is wrong).
fn read_mapped(path: &Path, frame: usize) -> Res<Option<Loaded>> {
    // A FIFO or device is refused before it is opened (opening a FIFO
    // waits for a writer).
    let size = super::regular(path)?.len();
    let mut head = Vec::with_capacity(540);
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    file.take(540)
        .read_to_end(&mut head)
        .map_err(|e| Error::io(path, e))?;
    let Ok((len, _)) = version(path, &head) else {
        return Ok(None);
    };
    let Some(h) = head.get(..len).and_then(|b| header(path, b).ok()) else {
        return Ok(None);
    };
    let Some(at) = in_place(&h, frame) else {
        return Ok(None);
    };
    // Exactly the frames the header describes (else `read` says so).
    let frame_bytes = (h.dims.iter().product::<usize>() * h.kind.size()) as u64;
    let whole = (frame_bytes * h.frames as u64).checked_add(h.offset as u64);
    if whole != Some(size) {
        return Ok(None);
    }
    let mapped = super::mapped(path, at, h.raw())?;
    Ok(mapped.map(|l| mapped_frame(l, &h, path, frame)))
}

/// A gzipped single-file NIfTI too large for the memory budget whose
/// samples can be used in place: the rest of its stream (`len` header
/// bytes are read, `need` in all) decompressed to a temporary file and
/// mapped ([`super::store::spooled`]); `None` for any other.
fn spool(
    path: &Path,
    h: &Header,
    (len, need): (usize, usize),
    rest: impl Read,
    frame: usize,
) -> Res<Option<Loaded>> {
    let Some(at) = in_place(h, frame).and_then(|at| at.checked_sub(len as u64)) else {
        return Ok(None);
    };
    let bytes = (need - len) as u64;
    let mapped = super::store::spooled(path, rest, bytes, |tmp| super::mapped(tmp, at, h.raw()))?;
    Ok(mapped.map(|l| {
        eprintln!(
            "{}: larger than the memory budget; decompressed to a temporary file and mapped",
            path.display()
        );
        mapped_frame(l, h, path, frame)
    }))
}

/// Says which frame of a 4D file is rendered.
fn report_frame(path: &Path, frame: usize, frames: usize) {
    if frames > 1 {
        eprintln!("{}: frame {frame} of {frames} (--frame K)", path.display());
    }
}

fn header(path: &Path, h: &[u8]) -> Res<Header> {
    let (len, big) = version(path, h)?;
    let f = Fields {
        h,
        big,
        two: len == 540,
    };
    // One file (`n+…`) or a header beside its `.img` (`ni…`).
    let single = if f.two {
        match &h[4..12] {
            b"n+2\0\r\n\x1a\n" => true,
            b"ni2\0\r\n\x1a\n" => false,
            _ => return fail(path, "NIfTI-2 magic is neither n+2 nor ni2"),
        }
    } else {
        match &h[344..348] {
            b"n+1\0" => true,
            b"ni1\0" => false,
            _ => return fail(path, "NIfTI-1 magic is neither n+1 nor ni1"),
        }
    };
    let ndim = f.dim(0);
    if !(1..=7).contains(&ndim) {
        return fail(path, format!("dim[0] = {ndim} is not 1..7"));
    }
    let mut dims = [1usize; 3];
    for (a, d) in dims.iter_mut().enumerate().take((ndim as usize).min(3)) {
        let v = f.dim(a + 1);
        if !(1..=1 << 24).contains(&v) {
            return fail(path, format!("dim[{}] = {v}", a + 1));
        }
        *d = v as usize;
    }
    let mut frames = 1usize;
    for a in 3..ndim as usize {
        let v = f.dim(a + 1).max(1);
        frames = usize::try_from(v)
            .ok()
            .and_then(|v| frames.checked_mul(v))
            .ok_or_else(|| Error::format(path, "the frame count overflows"))?;
    }
    let kind = match f.i16(if f.two { 12 } else { 70 }) {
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
        let v = f.pixdim(a + 1).abs();
        if v > 0.0 && v.is_finite() {
            v
        } else {
            1.0
        }
    });
    let offset = if f.two { f.i64(168) as f64 } else { f.f32(108) };
    if !(offset >= 0.0 && offset.is_finite()) {
        return fail(path, format!("vox_offset {offset} is invalid"));
    }
    let (slope, inter) = (f.float(112, 176), f.float(116, 184));
    let scale = if slope == 0.0 || !slope.is_finite() || !inter.is_finite() {
        (1.0, 0.0)
    } else {
        (slope, inter)
    };
    // Every frame within the limits before anything is read (the budget
    // too, for the samples read into memory: `read` checks it).
    frames
        .checked_mul(super::count_within(path, dims, super::MAX_MAPPED_SAMPLES)?)
        .and_then(|n| n.checked_mul(kind.size()))
        .ok_or_else(|| Error::format(path, "size overflows"))?;
    Ok(Header {
        dims,
        frames,
        kind,
        big,
        spacing,
        scale,
        offset: offset as usize,
        single,
        orientation: orientation(&f),
    })
}

/// The voxel-to-RAS map: the sform when its code is set, else the qform
/// (quaternion, offsets, pixdim and qfac), else none (method 1 of the
/// NIfTI standard: the grid as stored).
fn orientation(f: &Fields) -> Option<Orientation> {
    let g = |o1: usize, o2: usize| f.float(o1, o2);
    let finite = |o: Orientation| {
        (o.axes.iter().flatten().chain(&o.origin))
            .all(|x| x.is_finite())
            .then_some(o)
    };
    if f.code(254, 348) > 0 {
        // srow_x, srow_y, srow_z: rows of the 3x4 matrix.
        let m: [[f64; 4]; 3] = core::array::from_fn(|r| {
            core::array::from_fn(|c| g(280 + 16 * r + 4 * c, 400 + 32 * r + 8 * c))
        });
        return finite(Orientation {
            axes: core::array::from_fn(|j| [m[0][j], m[1][j], m[2][j]]),
            origin: [m[0][3], m[1][3], m[2][3]],
            from: "sform",
        });
    }
    if f.code(252, 344) > 0 {
        let (b, c, d) = (g(256, 352), g(260, 360), g(264, 368));
        let a = (1.0 - (b * b + c * c + d * d)).max(0.0).sqrt();
        let r = [
            [
                a * a + b * b - c * c - d * d,
                2.0 * (b * c - a * d),
                2.0 * (b * d + a * c),
            ],
            [
                2.0 * (b * c + a * d),
                a * a + c * c - b * b - d * d,
                2.0 * (c * d - a * b),
            ],
            [
                2.0 * (b * d - a * c),
                2.0 * (c * d + a * b),
                a * a + d * d - c * c - b * b,
            ],
        ];
        let qfac = if f.pixdim(0) < 0.0 { -1.0 } else { 1.0 };
        let pix = [f.pixdim(1), f.pixdim(2), f.pixdim(3) * qfac];
        return finite(Orientation {
            axes: core::array::from_fn(|j| [r[0][j] * pix[j], r[1][j] * pix[j], r[2][j] * pix[j]]),
            origin: [g(268, 376), g(272, 384), g(276, 392)],
            from: "qform",
        });
    }
    None
}
