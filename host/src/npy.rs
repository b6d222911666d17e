//! NumPy `.npy` files: any integer or float array read (through `npyz`),
//! float64 written (C order, shape `(nz, ny, nx)`: the volume's memory
//! order, x fastest).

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

/// Which volume axis each index of an array names: `zyx` (the default,
/// NumPy's image convention `a[z, y, x]`, so a C-order array is in the
/// volume's memory order) or any other order of the three letters
/// (`xyz` for an array indexed `a[x, y, z]`, as nibabel's
/// `get_fdata()` returns a NIfTI volume).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Axes(pub [usize; 3]);

impl Default for Axes {
    fn default() -> Self {
        Axes([2, 1, 0])
    }
}

impl Axes {
    /// From `--axes` (`zyx`, `xyz`, …).
    pub fn parse(s: &str) -> Result<Axes> {
        let letters: Vec<Option<usize>> = s
            .chars()
            .map(|c| "xyz".find(c.to_ascii_lowercase()))
            .collect();
        let a = match letters[..] {
            [Some(a), Some(b), Some(c)] if a != b && b != c && a != c => [a, b, c],
            _ => {
                return Err(Error::usage(format!(
                    "--axes `{s}`: the array's index order, a permutation of xyz (zyx: a[z, y, x])"
                )))
            }
        };
        Ok(Axes(a))
    }
}

/// The samples of a `.npy` array, as stored (any byte order).
#[derive(Clone, Debug, PartialEq)]
pub enum Values {
    /// `u1` (and `b1`, as 0 and 255).
    U8(Vec<u8>),
    /// `u2`.
    U16(Vec<u16>),
    /// `i1`, `i2`, `u4`, `i4`, `f4`, `f8` (exact for all but the widest
    /// integers and f8, which round to f32's 24 bits).
    F64(Vec<f64>),
}

/// Reads a 3D `.npy` array of any integer or float type (NumPy format
/// 1.0–3.0, either byte order, C or Fortran order, through `npyz`) whose
/// indices name the volume axes `axes`; returns `(dims [nx, ny, nz],
/// samples x fastest)`.
pub fn read(path: &Path, axes: Axes) -> Result<([usize; 3], Values)> {
    let err = |m: String| Error::format(path, m);
    let bytes = crate::files::read_file(path)?;
    screen_header(&bytes).map_err(err)?;
    let mut rest: &[u8] = &bytes;
    let header = npyz::NpyHeader::from_reader(&mut rest)
        .map_err(|e| err(format!("not a readable .npy header ({e})")))?;
    let file = npyz::NpyFile::with_header(header, rest);
    let shape = file.shape().to_vec();
    if shape.len() != 3 {
        return Err(err(format!("expected a 3D array, got shape {shape:?}")));
    }
    let npyz::DType::Plain(ty) = file.dtype() else {
        return Err(err(format!(
            "{}: not a plain numeric dtype",
            file.dtype().descr()
        )));
    };
    use npyz::TypeChar as T;
    let (kind, size) = (ty.type_char(), ty.size_field() as usize);
    if !matches!(
        (kind, size),
        (T::Bool, 1) | (T::Uint | T::Int, 1 | 2 | 4) | (T::Float, 4 | 8)
    ) {
        return Err(err(format!(
            "dtype {ty}: not supported (u1, i1, u2, i2, u4, i4, f4, f8, b1)"
        )));
    }
    // The byte count is checked too: a shape of 2^61 floats overflows it.
    let need = shape
        .iter()
        .try_fold(size as u64, |a, &d| a.checked_mul(d))
        .filter(|&n| n <= usize::MAX as u64)
        .ok_or_else(|| err(format!("shape {shape:?} overflows the address space")))?;
    if rest.len() as u64 != need {
        return Err(err(format!(
            "{} data bytes for shape {shape:?} of {ty} (expected {need})",
            rest.len()
        )));
    }
    let n = (need as usize) / size;
    let wide = !matches!((kind, size), (T::Bool | T::Uint, 1) | (T::Uint, 2));
    crate::budget::check(
        path.display(),
        crate::budget::bytes(n, if wide { 8 } else { 2 }),
    )?;
    let fortran = file.order() == npyz::Order::Fortran;
    let bad = |e: std::io::Error| err(format!("damaged data ({e})"));
    let values = match (kind, size) {
        // Booleans as 0 and 255: a mask renders as a solid at the default window.
        (T::Bool, _) => Values::U8(
            file.into_vec::<bool>()
                .map_err(bad)?
                .into_iter()
                .map(|b| 255 * u8::from(b))
                .collect(),
        ),
        (T::Uint, 1) => Values::U8(file.into_vec::<u8>().map_err(bad)?),
        (T::Uint, 2) => Values::U16(file.into_vec::<u16>().map_err(bad)?),
        (T::Int, 1) => Values::F64(widen(file.into_vec::<i8>().map_err(bad)?)),
        (T::Int, 2) => Values::F64(widen(file.into_vec::<i16>().map_err(bad)?)),
        (T::Uint, _) => Values::F64(widen(file.into_vec::<u32>().map_err(bad)?)),
        (T::Int, _) => Values::F64(widen(file.into_vec::<i32>().map_err(bad)?)),
        (_, 4) => Values::F64(widen(file.into_vec::<f32>().map_err(bad)?)),
        _ => Values::F64(file.into_vec::<f64>().map_err(bad)?),
    };
    let shape = [shape[0] as usize, shape[1] as usize, shape[2] as usize];
    let mut dims = [0usize; 3];
    for k in 0..3 {
        dims[axes.0[k]] = shape[k];
    }
    let order = Reorder {
        shape,
        axes,
        fortran,
    };
    Ok((
        dims,
        match values {
            Values::U8(v) => Values::U8(order.apply(v)),
            Values::U16(v) => Values::U16(order.apply(v)),
            Values::F64(v) => Values::F64(order.apply(v)),
        },
    ))
}

/// Screens the header's text before `npyz` parses it: its parser takes
/// time exponential in the nesting of brackets (18 levels: 1.5 s, each one
/// more doubles it), and it multiplies the shape out unchecked.
fn screen_header(bytes: &[u8]) -> std::result::Result<(), String> {
    let (len, start) = match bytes.get(6) {
        Some(1) if bytes.len() >= 10 => {
            (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10usize)
        }
        Some(2 | 3) if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        _ => return Ok(()), // npyz says what is wrong with it
    };
    if len > MAX_HEADER {
        return Err(format!(
            "a header of {len} bytes (NumPy reads at most {MAX_HEADER})"
        ));
    }
    // npyz allocates the header's stated length before reading it.
    let text = bytes
        .get(start..start.saturating_add(len))
        .ok_or_else(|| format!("a header of {len} bytes runs past the end of the file"))?;
    let text = String::from_utf8_lossy(text);
    nesting_fits(&text)?;
    shape_fits(&text)
}

/// NumPy's own limit on a header's length (`max_header_size`, since 1.24):
/// npyz's parser takes a second per 400 kB of header.
const MAX_HEADER: usize = 10_000;

/// The deepest nesting a header may have: a structured dtype with a
/// sub-array field (`{'descr': [('a', '<f4', (2,))], ...}`) nests three
/// levels, and anything deeper is not a volume this reader takes.
const MAX_NESTING: usize = 8;

fn nesting_fits(text: &str) -> std::result::Result<(), String> {
    let mut depth = 0usize;
    for c in text.bytes() {
        match c {
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
        if depth > MAX_NESTING {
            return Err(format!(
                "the header nests brackets deeper than {MAX_NESTING} levels"
            ));
        }
    }
    Ok(())
}

/// Checks that the header's shape has a byte count that fits 64 bits.
fn shape_fits(text: &str) -> std::result::Result<(), String> {
    let Some(at) = text.find("'shape'") else {
        return Ok(());
    };
    let inner = text[at..].split(['(', ')']).nth(1).unwrap_or("");
    let mut total = 8u64; // the widest item
    for d in inner.split(',').map(str::trim).filter(|d| !d.is_empty()) {
        let fits = d.parse::<u64>().ok().and_then(|d| total.checked_mul(d));
        total = fits.ok_or_else(|| format!("shape ({inner}) overflows the address space"))?;
    }
    Ok(())
}

fn widen<T: Into<f64>>(v: Vec<T>) -> Vec<f64> {
    v.into_iter().map(Into::into).collect()
}

/// From an array's storage order to the volume's (x fastest).
struct Reorder {
    shape: [usize; 3],
    axes: Axes,
    fortran: bool,
}

impl Reorder {
    fn apply<T: Copy>(&self, v: Vec<T>) -> Vec<T> {
        let s = self.shape;
        // Storage stride of each array index.
        let stride = if self.fortran {
            [1, s[0], s[0] * s[1]]
        } else {
            [s[1] * s[2], s[2], 1]
        };
        // The array index each volume axis is.
        let mut of = [0usize; 3];
        for k in 0..3 {
            of[self.axes.0[k]] = k;
        }
        let st = [stride[of[0]], stride[of[1]], stride[of[2]]];
        if st == [1, s[of[0]], s[of[0]] * s[of[1]]] {
            return v; // already x fastest
        }
        let (nx, ny, nz) = (s[of[0]], s[of[1]], s[of[2]]);
        let mut out = Vec::with_capacity(v.len());
        for z in 0..nz {
            for y in 0..ny {
                out.extend((0..nx).map(|x| v[x * st[0] + y * st[1] + z * st[2]]));
            }
        }
        out
    }
}

/// Reads a 3D `.npy` array (see [`read`], default axes) as f64 values.
pub fn read_f64(path: &Path) -> Result<([usize; 3], Vec<f64>)> {
    let (dims, v) = read(path, Axes::default())?;
    Ok((
        dims,
        match v {
            Values::U8(v) => widen(v),
            Values::U16(v) => widen(v),
            Values::F64(v) => v,
        },
    ))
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

    /// A header whose dtype nests 80 brackets deep (found by the fuzzer)
    /// is refused at once instead of parsed for hours, and so are headers
    /// beyond NumPy's length limit or the file's end; a structured dtype
    /// nested as deep as real ones still reaches npyz's parser.
    #[test]
    fn pathological_headers_are_refused() {
        let dir = std::env::temp_dir().join(format!("hisplat-npy-deep-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let p = dir.join("v.npy");
        let file = |descr: &str| {
            let h = format!("{{'descr': {descr}, 'fortran_order': False, 'shape': (2, 1, 1), }}");
            let h = format!("{h:<118}\n");
            let mut b = b"\x93NUMPY\x01\x00".to_vec();
            b.extend((h.len() as u16).to_le_bytes());
            b.extend(h.as_bytes());
            b.extend([0u8; 16]);
            b
        };
        let deep = format!("{} '<f8'", "[".repeat(80));
        fs::write(&p, file(&deep)).unwrap();
        let e = read_f64(&p).unwrap_err().to_string();
        assert!(e.contains("deeper than 8"), "{e}");
        fs::write(&p, file("[('a', '<f8', (1,))]")).unwrap();
        let e = read_f64(&p).unwrap_err().to_string();
        assert!(e.contains("not a plain numeric dtype"), "{e}");
        let long = format!("'<f8'{}", " ".repeat(10_000));
        fs::write(&p, file(&long)).unwrap();
        let e = read_f64(&p).unwrap_err().to_string();
        assert!(e.contains("NumPy reads at most 10000"), "{e}");
        let mut cut = file("'<f8'");
        cut.truncate(100);
        fs::write(&p, cut).unwrap();
        let e = read_f64(&p).unwrap_err().to_string();
        assert!(e.contains("runs past the end"), "{e}");
        fs::write(&p, file("'<f8'")).unwrap();
        assert_eq!(read_f64(&p).unwrap(), ([1, 1, 2], vec![0.0; 2]));
        fs::remove_dir_all(&dir).ok();
    }
}
