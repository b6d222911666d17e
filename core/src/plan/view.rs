//! What the camera decides: the principal axis, the sheet resolution and
//! size, and the affine warp from image pixels to sheet samples.

use super::{checked_mul, Affine, Axes, MAX_SHEET_SIDE};
use crate::error::{Error, Parameter};
use crate::scene::camera::{dot, Basis};
use crate::scene::kernel::Kernel;
use crate::scene::{Classify, Scene};

/// The view's decisions for one volume.
pub(super) struct View {
    pub basis: Basis,
    /// Diagonal of the box in world units (1 for a single sample).
    pub diag: f64,
    pub pixel: f64,
    pub axes: Axes,
    pub cos_theta: f64,
    pub reverse: bool,
    pub k: u32,
    pub sheet: [usize; 2],
    pub warp: [Affine; 2],
}

impl View {
    pub fn new(s: &Scene, dims: [usize; 3], spacing: [f64; 3]) -> Result<View, Error> {
        let basis = s.camera.basis()?;

        // World extent of the box spanned by the samples, and pixel size.
        let ext: [f64; 3] = core::array::from_fn(|i| (dims[i] - 1) as f64 * spacing[i]);
        let diag = libm::sqrt(dot(ext, ext));
        // A single sample (diagonal 0) is framed as a unit box.
        let diag = if diag > 0.0 { diag } else { 1.0 };
        let pixel = diag / s.width.max(s.height) as f64 / s.camera.zoom;
        if !(pixel.is_finite() && pixel > 0.0) {
            return Err(Error::OutOfRange(Parameter::Zoom));
        }

        // Principal axis: largest |e_a|, ties to the lower axis.
        let e = basis.eye;
        let mut a = 0;
        for i in 1..3 {
            if libm::fabs(e[i]) > libm::fabs(e[a]) {
                a = i;
            }
        }
        let axes = Axes::across(a);
        let (b, c) = (axes.b, axes.c);
        let cos_theta = libm::fabs(e[a]);
        // The viewer sits at +a when e_a > 0: the last slice is in front.
        let reverse = e[a] > 0.0;

        let k = if s.sheet_res != 0 {
            s.sheet_res
        } else if s.kernel == Kernel::Tent && s.classify == Classify::Pixel {
            // In-plane the tent reconstruction is bilinear within each voxel
            // cell, which is exactly what the warp's bilinear interpolation
            // of a one-sample-per-voxel sheet computes: k = 1 loses nothing.
            1
        } else {
            // About one sheet sample per pixel.
            let want = libm::ceil(spacing[b].max(spacing[c]) / pixel);
            want.clamp(1.0, 16.0) as u32
        };
        let sheet = [
            checked_mul(dims[b] - 1, k as usize)? + 1,
            checked_mul(dims[c] - 1, k as usize)? + 1,
        ];
        checked_mul(sheet[0], sheet[1])?;
        if sheet.iter().any(|&n| n > MAX_SHEET_SIDE) {
            return Err(Error::TooLarge);
        }

        let warp = [b, c].map(|axis| {
            // The ray X = Q - t e meets the plane X_a = (z - (n_a-1)/2) s_a;
            // the sheet coordinate is k (X_axis/s_axis + (n_axis-1)/2)
            // (docs/DESIGN.md, "Warp").
            let g = e[axis] / e[a];
            let kr = k as f64 / spacing[axis];
            let rx = basis.right[axis] - g * basis.right[a];
            let uy = basis.up[axis] - g * basis.up[a];
            // The volume's centre sits at pixel (cx, cy): the image's centre
            // moved by the pan.
            let [px, py] = s.camera.pan;
            let (cx, cy) = (s.width as f64 / 2.0 + px, s.height as f64 / 2.0 + py);
            Affine {
                base: kr
                    * ((0.5 - cx) * pixel * rx + (cy - 0.5) * pixel * uy
                        - g * (dims[a] - 1) as f64 / 2.0 * spacing[a])
                    + k as f64 * (dims[axis] - 1) as f64 / 2.0,
                dx: kr * pixel * rx,
                dy: -kr * pixel * uy,
                dz: kr * g * spacing[a],
            }
        });
        Ok(View {
            basis,
            diag,
            pixel,
            axes,
            cos_theta,
            reverse,
            k,
            sheet,
            warp,
        })
    }
}
