//! Where a file's voxels lie in the patient, and the reordering that puts
//! any axis-aligned storage order into RAS: x to the patient's right, y
//! anterior, z superior (the NIfTI convention; DICOM, NRRD `LPS` and
//! MetaImage files are in LPS and converted).

use super::{Data, Loaded, Res};
use crate::error::Error;

/// The voxel-to-patient map a file states: patient position (RAS, mm) of
/// voxel `(i, j, k)` = `axes[0] i + axes[1] j + axes[2] k + origin`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Orientation {
    /// Each voxel axis's step in patient space (RAS).
    pub axes: [[f64; 3]; 3],
    /// The first voxel's position (RAS).
    pub origin: [f64; 3],
    /// Where it came from (`sform`, `qform`, `space directions`, …).
    pub from: &'static str,
}

/// Voxel axes that deviate from a patient axis by more than this many
/// degrees make a volume oblique.
pub const OBLIQUE_DEGREES: f64 = 0.01;

impl Orientation {
    /// From a map in LPS (DICOM, ITK): x and y change sign.
    pub fn from_lps(axes: [[f64; 3]; 3], origin: [f64; 3], from: &'static str) -> Self {
        let ras = |v: [f64; 3]| [-v[0], -v[1], v[2]];
        Orientation {
            axes: axes.map(ras),
            origin: ras(origin),
            from,
        }
    }

    /// The patient axis (0 = R, 1 = A, 2 = S) and direction (+1 or -1)
    /// of each voxel axis, or why there is none: a degenerate axis, two
    /// voxel axes along one patient axis, or an oblique one.
    pub fn aligned(&self) -> Result<[(usize, f64); 3], String> {
        let mut out = [(0usize, 1.0f64); 3];
        for (j, v) in self.axes.iter().enumerate() {
            let len = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            if !(len > 0.0 && len.is_finite()) {
                return Err(format!("voxel axis {j} has no direction ({v:?})"));
            }
            let a = (0..3)
                .max_by(|&p, &q| v[p].abs().total_cmp(&v[q].abs()))
                .unwrap_or(0);
            let angle = (v[a].abs() / len).min(1.0).acos().to_degrees();
            if angle > OBLIQUE_DEGREES {
                return Err(format!(
                    "oblique: voxel axis {j} lies {angle:.2}° from the {} axis",
                    ["left-right", "anterior-posterior", "inferior-superior"][a]
                ));
            }
            out[j] = (a, v[a].signum());
        }
        if out[0].0 == out[1].0 || out[1].0 == out[2].0 || out[0].0 == out[2].0 {
            return Err("two voxel axes point along one patient axis".into());
        }
        Ok(out)
    }

    /// The three-letter code of the storage order: the patient direction
    /// each voxel axis increases towards (`RAS`, `LPS`, `LPI`, …).
    pub fn code(&self) -> Option<String> {
        self.aligned().ok().map(|a| code_of(&a))
    }
}

/// The three letters of axes `aligned` ([`Orientation::aligned`]).
fn code_of(aligned: &[(usize, f64); 3]) -> String {
    aligned
        .iter()
        .map(|&(axis, sign)| {
            let [pos, neg] = [['R', 'L'], ['A', 'P'], ['S', 'I']][axis];
            if sign > 0.0 {
                pos
            } else {
                neg
            }
        })
        .collect()
}

impl Loaded {
    /// Reorders the samples (and dimensions and spacing) so that x, y and z
    /// run towards the patient's right, anterior and superior: an exact
    /// permutation and flip of the voxels, no resampling. A volume without
    /// an orientation is left as stored (taken as RAS already); an oblique
    /// one is refused, saying by how much (`--orientation stored` renders
    /// it as stored). Returns the storage order it had, when it changed.
    pub fn to_ras(&mut self) -> Res<Option<String>> {
        let Some(o) = self.orientation else {
            return Ok(None);
        };
        let name = self.files.first().cloned().unwrap_or_default();
        let aligned = o.aligned().map_err(|why| {
            Error::format(
                &name,
                format!(
                    "{why} (its {}): hisplat renders axis-aligned volumes in patient space and does not \
                     resample; --orientation stored renders the voxel grid as stored",
                    o.from
                ),
            )
        })?;
        let code = code_of(&aligned);
        if aligned
            .iter()
            .enumerate()
            .all(|(j, &(a, s))| a == j && s > 0.0)
        {
            return Ok(None);
        }
        let d = self.dims;
        let mut dims = [0; 3];
        let mut spacing = [0.0; 3];
        for (j, &(a, _)) in aligned.iter().enumerate() {
            dims[a] = d[j];
            spacing[a] = self.spacing[j];
        }
        // New axis a is stored axis j, forwards or backwards.
        let stride = [1, d[0], d[0] * d[1]];
        let mut base = 0usize;
        let mut step = [0isize; 3];
        for (j, &(a, sign)) in aligned.iter().enumerate() {
            step[a] = stride[j] as isize * sign as isize;
            if sign < 0.0 {
                base += (d[j] - 1) * stride[j];
            }
        }
        // The reordered copy lives in memory (a mapped volume too).
        let size = match &self.data {
            Data::U8(_) => 1,
            Data::U16(_) => 2,
            Data::F32(_) => 4,
        };
        let n = dims.iter().product::<usize>();
        crate::budget::check(
            format!(
                "{} reordered to RAS (--orientation stored renders it as stored)",
                name.display()
            ),
            crate::budget::bytes(n, size),
        )?;
        self.data = match &self.data {
            Data::U8(v) => Data::U8(reorder(v, dims, base, step).into()),
            Data::U16(v) => Data::U16(reorder(v, dims, base, step).into()),
            Data::F32(v) => Data::F32(reorder(v, dims, base, step).into()),
        };
        self.dims = dims;
        self.spacing = spacing;
        // The map now describes the reordered grid (the first voxel moves).
        let mut axes = [[0.0; 3]; 3];
        let mut origin = o.origin;
        for (j, &(a, sign)) in aligned.iter().enumerate() {
            axes[a] = o.axes[j].map(|x| x * sign);
            if sign < 0.0 {
                for (p, x) in origin.iter_mut().zip(o.axes[j]) {
                    *p += x * (d[j] - 1) as f64;
                }
            }
        }
        self.orientation = Some(Orientation { axes, origin, ..o });
        Ok(Some(code))
    }
}

/// The reordered samples, x fastest: voxel `(x, y, z)` is stored at
/// `base + x step[0] + y step[1] + z step[2]`.
fn reorder<T: Copy>(v: &[T], dims: [usize; 3], base: usize, step: [isize; 3]) -> Vec<T> {
    let mut out = Vec::with_capacity(v.len());
    for z in 0..dims[2] as isize {
        for y in 0..dims[1] as isize {
            let row = base as isize + y * step[1] + z * step[2];
            out.extend((0..dims[0] as isize).map(|x| v[(row + x * step[0]) as usize]));
        }
    }
    out
}
