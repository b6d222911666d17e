//! MetaImage: `.mhd` (with a data file) and `.mha` (data after the header).

use std::path::Path;

use super::header::{fields, get, numbers, three};
use super::{
    count, decode, fail, read_exact_stream, read_file, read_limited, Kind, Loaded, Orientation, Res,
};
use crate::error::Error;

pub(super) fn read(path: &Path) -> Res<Loaded> {
    let bytes = read_file(path)?;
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
        .ok_or_else(|| Error::format(path, "no ElementDataFile line (not a MetaImage header)"))?;
    let text =
        std::str::from_utf8(&bytes[..text_end]).or_else(|_| fail(path, "header is not text"))?;
    let f = fields(text, "=");
    if get(&f, "ndims") != Some("3") {
        return fail(path, "only 3D MetaImage volumes are supported (NDims = 3)");
    }
    let compressed = get(&f, "compresseddata").is_some_and(|v| v.eq_ignore_ascii_case("true"));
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
    let msb = get(&f, "binarydatabyteordermsb").or_else(|| get(&f, "elementbyteordermsb"));
    let big = match msb.map(str::to_ascii_lowercase).as_deref() {
        None | Some("false") | Some("0") => false,
        Some("true") | Some("1") => true,
        Some(v) => {
            return fail(
                path,
                format!("BinaryDataByteOrderMSB `{v}` is neither True nor False"),
            )
        }
    };
    let file = get(&f, "elementdatafile").unwrap_or("");
    // A raw data file may be mapped (and larger than memory).
    if !compressed && !file.eq_ignore_ascii_case("LOCAL") {
        let layout = (dims, kind, big, spacing);
        if let Some(mut loaded) = super::map_beside(path, file, 0, layout)? {
            loaded.orientation = orientation(path, &f, spacing)?;
            return Ok(loaded);
        }
    }
    let n = count(path, dims)?;
    let need = n * kind.size();
    let (from, stored) = if file.eq_ignore_ascii_case("LOCAL") {
        (path.to_path_buf(), bytes[text_end..].to_vec())
    } else {
        let p = path.parent().unwrap_or(Path::new(".")).join(file);
        let stored = if compressed {
            read_file(&p)?
        } else {
            read_limited(&p, need)?
        };
        (p, stored)
    };
    // CompressedData = True: a zlib stream of exactly the samples.
    let data = if compressed {
        read_exact_stream(&from, flate2::read::ZlibDecoder::new(&stored[..]), need)?
    } else {
        stored
    };
    let mut loaded = decode(&from, dims, spacing, kind, big, &data, 1.0, 0.0)?;
    loaded.orientation = orientation(path, &f, spacing)?;
    Ok(loaded)
}

/// `TransformMatrix` (each consecutive triple is one voxel axis's
/// direction, as ITK reads it) and `Offset`, in ITK's LPS, as a
/// voxel-to-RAS map; none without a matrix.
fn orientation(path: &Path, f: &[(String, &str)], spacing: [f64; 3]) -> Res<Option<Orientation>> {
    let Some(m) = get(f, "transformmatrix")
        .or_else(|| get(f, "rotation"))
        .or_else(|| get(f, "orientation"))
    else {
        return Ok(None);
    };
    let m = numbers::<f64>(path, "TransformMatrix", m)?;
    if m.len() != 9 {
        return fail(path, "`TransformMatrix` needs 9 values");
    }
    let origin = match get(f, "offset")
        .or_else(|| get(f, "origin"))
        .or_else(|| get(f, "position"))
    {
        Some(o) => three(path, "Offset", numbers::<f64>(path, "Offset", o)?)?,
        None => [0.0; 3],
    };
    let axes = core::array::from_fn(|j| core::array::from_fn(|a| m[3 * j + a] * spacing[j]));
    Ok(Some(Orientation::from_lps(axes, origin, "TransformMatrix")))
}
