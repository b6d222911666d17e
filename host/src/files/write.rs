//! Writing float volumes: `.npy`, `.nrrd`, `.mhd` + `.raw`, `.nii`.

use std::path::{Path, PathBuf};

use super::{count, fail, Res};
use crate::npy;
use crate::output::Outputs;

/// Writes a float volume (x fastest) in the format its extension names:
/// `.npy`, `.nrrd` (raw, little-endian float), `.mhd` (+ `.raw` beside it)
/// or `.nii`/`.nii.gz` (NIfTI-1, float32, millimetres, qform and sform
/// set); every file whole or not at all.
pub fn save(path: &Path, dims: [usize; 3], spacing: [f64; 3], data: &[f32]) -> Res<()> {
    let mut out = Outputs::new();
    for (p, bytes) in encode(path, dims, spacing, data)? {
        out.stage(&p, &bytes)?;
    }
    out.commit()
}

/// The files of [`save`]: `(path, bytes)`, the data file of a `.mhd`
/// first.
pub fn encode(
    path: &Path,
    dims: [usize; 3],
    spacing: [f64; 3],
    data: &[f32],
) -> Res<Vec<(PathBuf, Vec<u8>)>> {
    let n = count(path, dims)?;
    if data.len() != n {
        return fail(
            path,
            format!("{} values for dimensions {dims:?}", data.len()),
        );
    }
    let name = path.to_string_lossy().to_lowercase();
    let body: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
    let one = |bytes: Vec<u8>| Ok(vec![(path.to_path_buf(), bytes)]);
    if name.ends_with(".npy") {
        let v: Vec<f64> = data.iter().map(|&x| x as f64).collect();
        return one(npy::encode_f64(path, dims, &v)?);
    }
    if name.ends_with(".nrrd") {
        let mut out = format!(
            "NRRD0004\ntype: float\ndimension: 3\nsizes: {} {} {}\nspacings: {} {} {}\nencoding: raw\nendian: little\n\n",
            dims[0], dims[1], dims[2], spacing[0], spacing[1], spacing[2]
        )
        .into_bytes();
        out.extend_from_slice(&body);
        return one(out);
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
        return Ok(vec![(raw, body), (path.to_path_buf(), header.into_bytes())]);
    }
    if name.ends_with(".nii") || name.ends_with(".nii.gz") {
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
        h[123] = 2; // xyzt_units: millimetres
                    // qform and sform (code 1, scanner): axes along x, y, z, the volume
                    // centred on the origin as hisplat places it (docs/DESIGN.md).
        let origin: [f32; 3] =
            core::array::from_fn(|a| (-((dims[a] - 1) as f64) / 2.0 * spacing[a]) as f32);
        h[252..254].copy_from_slice(&1i16.to_le_bytes());
        h[254..256].copy_from_slice(&1i16.to_le_bytes());
        for (a, o) in origin.iter().enumerate() {
            h[268 + 4 * a..272 + 4 * a].copy_from_slice(&o.to_le_bytes());
            let mut row = [0f32; 4];
            row[a] = spacing[a] as f32;
            row[3] = *o;
            for (i, v) in row.iter().enumerate() {
                let at = 280 + 16 * a + 4 * i;
                h[at..at + 4].copy_from_slice(&v.to_le_bytes());
            }
        }
        h[344..348].copy_from_slice(b"n+1\0");
        h.extend_from_slice(&body);
        if name.ends_with(".gz") {
            use std::io::Write as _;
            let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
            gz.write_all(&h)
                .and_then(|()| gz.finish())
                .map(|bytes| h = bytes)
                .map_err(|e| crate::error::Error::io(path, e))?;
        }
        return one(h);
    }
    fail(
        path,
        "unknown output format (.npy, .nrrd, .mhd, .nii, .nii.gz)",
    )
}
