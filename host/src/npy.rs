//! NumPy `.npy` files (format 1.0) of float64 volumes: C order, shape
//! `(nz, ny, nx)`, so the data are in the volume memory order (x fastest).

use crate::error::{Error, Result};
use std::path::Path;

/// Writes `data` (x fastest) as a float64 array of shape `(nz, ny, nx)`.
pub fn write_f64(path: &Path, dims: [usize; 3], data: &[f64]) -> Result<()> {
    crate::output::write(path, &encode_f64(path, dims, data)?)
}

/// The bytes of [`write_f64`]'s file (`path` names it in errors).
pub fn encode_f64(path: &Path, dims: [usize; 3], data: &[f64]) -> Result<Vec<u8>> {
    let n: usize = dims.iter().product();
    if data.len() != n {
        return Err(Error::format(
            path,
            format!("{} values for dimensions {dims:?}", data.len()),
        ));
    }
    let mut header = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({}, {}, {}), }}",
        dims[2], dims[1], dims[0]
    );
    // Pad with spaces so magic + lengths + header + newline is a multiple of 64.
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + 8 * n);
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    for v in data {
        out.extend_from_slice(&v.to_le_bytes());
    }
    Ok(out)
}

/// Reads a 3D little-endian float64 or float32 C-order `.npy` array of shape
/// `(nz, ny, nx)`; returns `(dims [nx, ny, nz], values)`.
pub fn read_f64(path: &Path) -> Result<([usize; 3], Vec<f64>)> {
    let err = |m: &str| Error::format(path, m);
    let bytes = crate::files::read_file(path)?;
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err(err("not a .npy file (magic)"));
    }
    let (hlen, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        _ => return Err(err("unsupported .npy version")),
    };
    let header = bytes
        .get(start..start + hlen)
        .and_then(|h| std::str::from_utf8(h).ok())
        .ok_or_else(|| err("truncated or non-text header"))?;
    let field = |key: &str| {
        let at = header
            .find(key)
            .ok_or_else(|| err(&format!("header has no {key}")))?;
        Ok::<&str, Error>(&header[at + key.len()..])
    };
    let descr = field("'descr':")?.trim_start();
    let width = if descr.starts_with("'<f8'") {
        8
    } else if descr.starts_with("'<f4'") {
        4
    } else {
        return Err(err(
            "only little-endian float64 or float32 arrays are supported",
        ));
    };
    let fortran = field("'fortran_order':")?.trim_start().starts_with("True");
    let shape = field("'shape':")?;
    let inner = shape
        .trim_start()
        .strip_prefix('(')
        .and_then(|s| s.split(')').next())
        .ok_or_else(|| err("malformed shape"))?;
    let dims: Vec<usize> = inner
        .split(',')
        .filter(|s| !s.trim().is_empty())
        .map(|s| {
            s.trim()
                .parse::<usize>()
                .map_err(|_| err("malformed shape"))
        })
        .collect::<Result<_>>()?;
    if dims.len() != 3 {
        return Err(err(&format!("expected a 3D array, got shape {dims:?}")));
    }
    // The byte count is checked too: a shape of 2^61 floats overflows it.
    let need = dims
        .iter()
        .try_fold(width, |a: usize, &d| a.checked_mul(d))
        .ok_or_else(|| err(&format!("shape {dims:?} overflows the address space")))?;
    let n = need / width;
    let body = &bytes[start + hlen..];
    if body.len() != need {
        return Err(err(&format!(
            "{} data bytes for shape {dims:?} (expected {need})",
            body.len(),
        )));
    }
    crate::budget::check(path.display(), crate::budget::bytes(n, 8))?;
    let values: Vec<f64> = if width == 8 {
        body.chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect()
    } else {
        body.chunks_exact(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()) as f64)
            .collect()
    };
    if !fortran {
        return Ok(([dims[2], dims[1], dims[0]], values));
    }
    // Element (i0, i1, i2) of shape (nz, ny, nx) sits at i0 + nz (i1 + ny i2)
    // in Fortran order; the volume wants i2 + nx (i1 + ny i0).
    let (d0, d1, d2) = (dims[0], dims[1], dims[2]);
    let mut c = vec![0.0; n];
    for i2 in 0..d2 {
        for i1 in 0..d1 {
            for i0 in 0..d0 {
                c[i2 + d2 * (i1 + d1 * i0)] = values[i0 + d0 * (i1 + d1 * i2)];
            }
        }
    }
    Ok(([dims[2], dims[1], dims[0]], c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    #[test]
    fn round_trip_and_errors() {
        let dir = std::env::temp_dir().join(format!("hisplat-npy-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let p = dir.join("v.npy");
        let data: Vec<f64> = (0..24).map(|i| i as f64 * 0.5).collect();
        write_f64(&p, [4, 3, 2], &data).unwrap();
        let bytes = fs::read(&p).unwrap();
        assert_eq!((bytes.len() - 8 * 24) % 64, 0, "header padded to 64");
        assert_eq!(read_f64(&p).unwrap(), ([4, 3, 2], data.clone()));
        fs::write(&p, &bytes[..bytes.len() - 1]).unwrap();
        assert!(read_f64(&p).unwrap_err().to_string().contains("data bytes"));
        fs::write(&p, b"hello").unwrap();
        assert!(read_f64(&p).unwrap_err().to_string().contains("magic"));
        assert!(write_f64(&p, [4, 3, 3], &data).is_err());
        fs::remove_dir_all(&dir).ok();
    }
}
