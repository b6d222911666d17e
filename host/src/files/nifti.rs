//! NIfTI-1: `.nii`, `.nii.gz`, `.hdr` + `.img`.

use std::io::Read;
use std::path::PathBuf;

use std::path::Path;

use super::{
    count, decode, fail, read_exact_stream, read_file, read_limited, Kind, Loaded, Orientation, Res,
};
use crate::error::Error;

pub(super) fn read(path: &Path) -> Res<Loaded> {
    let name = path.to_string_lossy().to_lowercase();
    let file = read_file(path)?;
    let bytes = if name.ends_with(".gz") {
        // The header says how much to expect; read it first.
        let mut d = flate2::read::GzDecoder::new(&file[..]);
        let mut head = vec![0u8; 352];
        d.read_exact(&mut head[..348])
            .or_else(|_| fail(path, "gzip stream shorter than a NIfTI-1 header"))?;
        let (dims, kind, _, _, _, offset, _) = nifti_header(path, &head)?;
        let need = (offset.max(348)).checked_add(count(path, dims)? * kind.size());
        let need = need.ok_or_else(|| Error::format(path, "size overflows"))?;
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
    let mut loaded = if single {
        let data = bytes.get(offset..).unwrap_or(&[]);
        decode(path, dims, spacing, kind, big, data, slope, inter)?
    } else {
        let img = PathBuf::from(path).with_extension("img");
        let data = read_limited(&img, n * kind.size())?;
        decode(&img, dims, spacing, kind, big, &data, slope, inter)?
    };
    loaded.orientation = orientation(&bytes[..348], big);
    Ok(loaded)
}

/// The voxel-to-RAS map: the sform when its code is set, else the qform
/// (quaternion, offsets, pixdim and qfac), else none (method 1 of the
/// NIfTI-1 standard: the grid as stored).
fn orientation(h: &[u8], big: bool) -> Option<Orientation> {
    let f = |o: usize| {
        let b = [h[o], h[o + 1], h[o + 2], h[o + 3]];
        (if big {
            f32::from_be_bytes(b)
        } else {
            f32::from_le_bytes(b)
        }) as f64
    };
    let code = |o: usize| {
        let b = [h[o], h[o + 1]];
        if big {
            i16::from_be_bytes(b)
        } else {
            i16::from_le_bytes(b)
        }
    };
    let finite = |o: Orientation| {
        (o.axes.iter().flatten().chain(&o.origin))
            .all(|x| x.is_finite())
            .then_some(o)
    };
    if code(254) > 0 {
        // srow_x, srow_y, srow_z: rows of the 3x4 matrix.
        let row = |r: usize| {
            [
                f(280 + 16 * r),
                f(284 + 16 * r),
                f(288 + 16 * r),
                f(292 + 16 * r),
            ]
        };
        let m = [row(0), row(1), row(2)];
        return finite(Orientation {
            axes: core::array::from_fn(|j| [m[0][j], m[1][j], m[2][j]]),
            origin: [m[0][3], m[1][3], m[2][3]],
            from: "sform",
        });
    }
    if code(252) > 0 {
        let (b, c, d) = (f(256), f(260), f(264));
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
        let qfac = if f(76) < 0.0 { -1.0 } else { 1.0 };
        let pix = [f(80), f(84), f(88) * qfac];
        return finite(Orientation {
            axes: core::array::from_fn(|j| [r[0][j] * pix[j], r[1][j] * pix[j], r[2][j] * pix[j]]),
            origin: [f(268), f(272), f(276)],
            from: "qform",
        });
    }
    None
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
