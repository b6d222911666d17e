//! NRRD: `.nrrd` (attached) and `.nhdr` (detached), raw or gzip.

use std::path::Path;

use super::header::{fields, get, numbers, three};
use super::{
    count, decode, fail, read_exact_stream, read_file, read_limited, Kind, Loaded, Orientation, Res,
};

pub(super) fn read(path: &Path) -> Res<Loaded> {
    let bytes = read_file(path)?;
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
        "ushort" | "unsigned short" | "unsigned short int" | "uint16" | "uint16_t" => Kind::U16,
        "short" | "short int" | "signed short" | "signed short int" | "int16" | "int16_t" => {
            Kind::I16
        }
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
        core::array::from_fn(|a| norm([v[3 * a], v[3 * a + 1], v[3 * a + 2]]))
    } else {
        [1.0; 3]
    };
    let big = match get(&f, "endian").map(str::to_ascii_lowercase).as_deref() {
        None | Some("little") => false,
        Some("big") => true,
        Some(e) => return fail(path, format!("NRRD endian `{e}` is neither little nor big")),
    };
    // A detached raw data file may be mapped (and larger than memory).
    let detached = get(&f, "data file").or_else(|| get(&f, "datafile"));
    let encoding = get(&f, "encoding").unwrap_or("raw");
    if let (Some(file), "raw", Ok(skip @ 0..)) = (
        detached,
        encoding,
        get(&f, "byte skip").unwrap_or("0").parse::<i64>(),
    ) {
        let layout = (dims, kind, big, spacing);
        if let Some(mut loaded) = super::map_beside(path, file, skip as u64, layout)? {
            loaded.orientation = orientation(path, &f)?;
            return Ok(loaded);
        }
    }
    let n = count(path, dims)?;
    let need = n * kind.size();
    // `byte skip`: bytes before the data (after decompression); -1 means the
    // data are the last bytes of a raw file.
    let skip = match get(&f, "byte skip") {
        None => 0i64,
        Some(v) => match v.trim().parse::<i64>() {
            Ok(k) if k >= -1 => k,
            _ => {
                return fail(
                    path,
                    format!("`byte skip: {v}` is neither -1 nor a byte count"),
                )
            }
        },
    };
    if skip == -1 && encoding != "raw" {
        return fail(path, "`byte skip: -1` needs raw encoding");
    }
    let with_skip = need
        .checked_add(skip.max(0) as usize)
        .ok_or_else(|| crate::error::Error::format(path, "byte skip overflows"))?;
    let mut data_file = None;
    let raw_data = match get(&f, "data file").or_else(|| get(&f, "datafile")) {
        Some(file) => {
            let p = path.parent().unwrap_or(Path::new(".")).join(file);
            data_file = Some(p.clone());
            match encoding {
                // Raw data must be exactly what the header describes.
                "raw" if skip >= 0 => read_limited(&p, with_skip)?,
                _ => read_file(&p)?,
            }
        }
        None if attached => bytes[head_len..].to_vec(),
        None => return fail(path, "detached header without `data file`"),
    };
    let data = match encoding {
        "raw" => raw_data,
        "gzip" | "gz" => {
            read_exact_stream(path, flate2::read::GzDecoder::new(&raw_data[..]), with_skip)?
        }
        e => {
            return fail(
                path,
                format!("NRRD encoding `{e}` is not supported (raw, gzip)"),
            )
        }
    };
    let data = match skip {
        -1 if data.len() >= need => &data[data.len() - need..],
        -1 => {
            return fail(
                path,
                format!("{} data bytes, but {need} are needed", data.len()),
            )
        }
        k => data.get(k as usize..).unwrap_or(&[]),
    };
    let mut loaded = decode(path, dims, spacing, kind, big, data, 1.0, 0.0)?;
    loaded.files.extend(data_file);
    loaded.orientation = orientation(path, &f)?;
    Ok(loaded)
}

/// `space` and `space directions` (and `space origin`) as a voxel-to-RAS
/// map; none without a patient space (`scanner-xyz`, `3D-right-handed`
/// or no `space`: the grid as stored).
fn orientation(path: &Path, f: &[(String, &str)]) -> Res<Option<Orientation>> {
    let (Some(space), Some(dirs)) = (get(f, "space"), get(f, "space directions")) else {
        return Ok(None);
    };
    // The sign that turns each of the space's axes into R, A and S.
    let signs = match space.trim().to_ascii_lowercase().as_str() {
        "ras" | "right-anterior-superior" => [1.0, 1.0, 1.0],
        "las" | "left-anterior-superior" => [-1.0, 1.0, 1.0],
        "lps" | "left-posterior-superior" => [-1.0, -1.0, 1.0],
        _ => return Ok(None),
    };
    let v = numbers::<f64>(path, "space directions", dirs)?;
    if v.len() != 9 {
        return fail(path, "`space directions` needs three 3-vectors");
    }
    let origin = match get(f, "space origin") {
        Some(o) => three(
            path,
            "space origin",
            numbers::<f64>(path, "space origin", o)?,
        )?,
        None => [0.0; 3],
    };
    let ras = |p: [f64; 3]| [p[0] * signs[0], p[1] * signs[1], p[2] * signs[2]];
    Ok(Some(Orientation {
        axes: core::array::from_fn(|j| ras([v[3 * j], v[3 * j + 1], v[3 * j + 2]])),
        origin: ras(origin),
        from: "space directions",
    }))
}

/// The length of a vector, without the overflow or underflow of squaring
/// its components (`space directions` of 1e-200 are a spacing of 1e-200,
/// not 0).
fn norm(v: [f64; 3]) -> f64 {
    let m = v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    if !(m > 0.0 && m.is_finite()) {
        return m;
    }
    m * v.iter().map(|x| (x / m) * (x / m)).sum::<f64>().sqrt()
}
