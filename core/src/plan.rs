//! Scene → Plan: every decision and every buffer size, before any work.
//!
//! The plan picks the principal axis (the volume axis most parallel to the
//! view direction), the front-to-back order of the planes (volume slices, or
//! intermediate planes for [`Method::Intermediate`]), the sheet resolution,
//! the affine warp from image pixels to sheet samples for every plane, and
//! the exact lengths of the two buffers a render needs: the frame's shared
//! tables and one tile's working memory. It asks for nothing a scene does
//! not use: no colour channels in absorption-only mode, no gradient ring
//! without shading, no separable scratch for per-voxel splatting, no sheets
//! at all for ray casting.

use crate::camera::{dot, Basis, Camera};
use crate::error::Error;
use crate::kernel::Kernel;
use crate::pyramid::{Shape, PHI};
use crate::sparse::check_levels;
use crate::synthesis;
use crate::transfer::{Lut, TransferFunction};
use crate::wavelet::Wavelet;

/// The rendering methods (DESIGN.md §4).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Method {
    /// Ray casting, point samples every `step` (§2.3.1).
    Raycast,
    /// Westover splatting of shaded colour and opacity (§2.3.2).
    Standard,
    /// Fast high-resolution splatting: slice densities with the z-integrated
    /// kernel (§4.2.1–4.2.2).
    Fast,
    /// Complete high-resolution splatting: slab integrals of the kernel over
    /// all slices in reach (§4.2.3).
    Complete,
    /// `M` point-sampled planes per slice spacing (§4.5).
    Intermediate,
    /// Wavelet splatting of a (compressed) wavelet volume (ch 5): `complete`
    /// splatting of the function the coefficients describe, periodic in
    /// every axis like the transform.
    Wavelet,
}

/// Which levels of a wavelet volume a [`Method::Wavelet`] scene renders.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Levels {
    /// The family the volume was transformed with.
    pub wavelet: Wavelet,
    /// Decomposition levels of the volume.
    pub levels: u32,
    /// Level of detail: leave out this many of the finest detail levels
    /// (splatting the coarser approximation with its own, wider scaling
    /// function).
    pub lod_drop: u32,
    /// Band-pass: render only the detail coefficients of this level
    /// (0 = coarsest). Densities are then signed.
    pub band: Option<u32>,
}

impl Levels {
    /// All levels of a `levels`-level `wavelet` volume.
    pub fn all(wavelet: Wavelet, levels: u32) -> Self {
        Levels {
            wavelet,
            levels,
            lod_drop: 0,
            band: None,
        }
    }
}

impl Method {
    /// The methods that render volume samples (all but [`Method::Wavelet`],
    /// which renders coefficients).
    pub const ON_SAMPLES: [Method; 5] = [
        Method::Raycast,
        Method::Standard,
        Method::Fast,
        Method::Complete,
        Method::Intermediate,
    ];

    /// Whether the method reconstructs density sheets parallel to the
    /// slices (the high-resolution methods).
    pub(crate) fn sheets(&self) -> bool {
        matches!(
            self,
            Method::Fast | Method::Complete | Method::Intermediate | Method::Wavelet
        )
    }
}

/// How a slice is splatted into a sheet.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Splat {
    /// One footprint per voxel, as the thesis does (counts `splats`).
    PerVoxel,
    /// Combine slices along z, then one pass along each in-slice axis
    /// (separable kernels only; the high-resolution methods).
    Separable,
}

/// Where high-resolution splatting classifies (and shades): see the
/// `highres` module docs.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Classify {
    /// Interpolate densities and gradients to the pixel, classify there.
    #[default]
    Pixel,
    /// Classify every sheet sample, interpolate colours (the thesis).
    Sheet,
}

/// Phong-style headlight shading.
#[derive(Clone, Copy, PartialEq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Shading {
    /// Ambient weight.
    pub ambient: f32,
    /// Lambert weight.
    pub diffuse: f32,
    /// Blinn-Phong weight (white highlight).
    pub specular: f32,
    /// Blinn-Phong exponent.
    pub shininess: u32,
    /// Central-difference offset in voxels (§4.2.1, Fig 4.3); on sheets it
    /// is rounded to whole sheet samples (at least one).
    pub offset: f32,
}

impl Default for Shading {
    fn default() -> Self {
        Shading {
            ambient: 0.3,
            diffuse: 0.7,
            specular: 0.3,
            shininess: 24,
            offset: 1.0,
        }
    }
}

/// What to render and how.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The method.
    pub method: Method,
    /// The reconstruction kernel.
    pub kernel: Kernel,
    /// The camera.
    pub camera: Camera,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Density → colour and opacity.
    pub transfer: TransferFunction,
    /// Sheet samples per voxel along the in-slice axes (0: automatic — one
    /// for the tent kernel with per-pixel classification, where it is exact,
    /// else about one sheet sample per pixel).
    pub sheet_res: u32,
    /// Ray-casting step in world units (voxel units at unit spacing).
    pub step: f64,
    /// Planes per slice spacing for [`Method::Intermediate`].
    pub slices: u32,
    /// Shading, or `None` for emission–absorption colours as classified.
    pub shading: Option<Shading>,
    /// X-ray mode: only absorption; the image is `1 - transmittance`.
    pub absorption_only: bool,
    /// Per-voxel or separable splatting. For [`Method::Wavelet`]:
    /// `PerVoxel` is the thesis's direct splat of every coefficient found by
    /// the octree traversal, `Separable` combines each level along the
    /// slicing axis, synthesises the levels in the sheet's plane and splats
    /// once at the finest level kept.
    pub splat: Splat,
    /// Classify per pixel or per sheet sample (high-resolution methods).
    pub classify: Classify,
    /// Pre-integrated segments between consecutive planes (high-resolution
    /// methods with [`Classify::Pixel`]): the side of the (front, back)
    /// density table, or `None` for one classification per slab (the
    /// thesis).
    pub preintegration: Option<u32>,
    /// Rows of the transfer-function table.
    pub lut_len: u32,
    /// [`Method::Standard`]: footprint-table samples per voxel (of the
    /// finest spacing).
    pub footprint_res: u32,
    /// Stop a pixel once its transmittance falls below this (0: never).
    pub early_termination: f32,
    /// Background colour behind the volume.
    pub background: [f32; 3],
    /// The wavelet volume's shape and the levels to render
    /// ([`Method::Wavelet`] only).
    pub wavelet: Option<Levels>,
}

impl Scene {
    /// A scene with the defaults: tent kernel, front view, 256×256, one
    /// sheet sample per pixel, step 0.5, 4 intermediate planes, unshaded,
    /// separable splatting, a 1024-row table.
    pub fn new(method: Method, transfer: TransferFunction) -> Self {
        Scene {
            method,
            kernel: Kernel::Tent,
            camera: Camera::default(),
            width: 256,
            height: 256,
            transfer,
            sheet_res: 0,
            step: 0.5,
            slices: 4,
            shading: None,
            absorption_only: false,
            splat: if method == Method::Standard {
                Splat::PerVoxel
            } else {
                Splat::Separable
            },
            classify: Classify::Pixel,
            preintegration: None,
            lut_len: 1024,
            footprint_res: 8,
            early_termination: 0.0,
            background: [0.0; 3],
            wavelet: None,
        }
    }
}

/// A rectangle of image pixels.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Rect {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width.
    pub w: u32,
    /// Height.
    pub h: u32,
}

impl Rect {
    /// A rectangle.
    pub const fn new(x: u32, y: u32, w: u32, h: u32) -> Self {
        Rect { x, y, w, h }
    }
    /// Pixels in the rectangle.
    pub fn area(&self) -> usize {
        self.w as usize * self.h as usize
    }
    /// The rectangle cut into tiles of at most `w × h` pixels (a zero side
    /// counts as one), row by row from the top left: they cover it without
    /// overlap, the last column and row of tiles taking what is left.
    pub fn tiles(self, w: u32, h: u32) -> impl Iterator<Item = Rect> {
        let (w, h) = (w.max(1), h.max(1));
        let (x1, y1) = (self.x.saturating_add(self.w), self.y.saturating_add(self.h));
        (self.y..y1).step_by(h as usize).flat_map(move |y| {
            (self.x..x1)
                .step_by(w as usize)
                .map(move |x| Rect::new(x, y, w.min(x1 - x), h.min(y1 - y)))
        })
    }
}

/// A rectangle of sheet samples, inclusive bounds.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) struct Region {
    pub m0: i64,
    pub m1: i64,
    pub n0: i64,
    pub n1: i64,
}

impl Region {
    pub const EMPTY: Region = Region {
        m0: 0,
        m1: -1,
        n0: 0,
        n1: -1,
    };
    pub fn is_empty(&self) -> bool {
        self.m1 < self.m0 || self.n1 < self.n0
    }
    #[inline(always)]
    pub fn width(&self) -> usize {
        (self.m1 - self.m0 + 1).max(0) as usize
    }
    #[inline(always)]
    pub fn height(&self) -> usize {
        (self.n1 - self.n0 + 1).max(0) as usize
    }
    pub fn union(self, o: Region) -> Region {
        if o.is_empty() {
            return self;
        }
        if self.is_empty() {
            return o;
        }
        Region {
            m0: self.m0.min(o.m0),
            m1: self.m1.max(o.m1),
            n0: self.n0.min(o.n0),
            n1: self.n1.max(o.n1),
        }
    }
    /// Grows by `d` samples on every side (past the sheet's edge, too).
    pub fn grow(self, d: i64) -> Region {
        if self.is_empty() {
            return self;
        }
        Region {
            m0: self.m0 - d,
            m1: self.m1 + d,
            n0: self.n0 - d,
            n1: self.n1 + d,
        }
    }
}

/// The length of each buffer a render needs, in elements of the numeric
/// type, and how the work buffer is split.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Memory {
    /// Transfer-function table.
    pub lut: usize,
    /// Footprint tables (1D at sheet resolution, or the 2D footprint of
    /// [`Method::Standard`]).
    pub footprint: usize,
    /// Pre-integrated segment table.
    pub segments: usize,
    /// Per-pixel accumulators of a tile (colour and transmittance).
    pub accum: usize,
    /// Density sheets (a ring of three when shading needs z-gradients).
    pub sheets: usize,
    /// Classified (premultiplied colour and opacity) sheet, for
    /// [`Classify::Sheet`].
    pub classified: usize,
    /// Gradient sheet (three components), for shading with
    /// [`Classify::Pixel`].
    pub gradients: usize,
    /// Separable-pass scratch (z-combined slice and the first pass; for
    /// wavelets the per-level planes of the 2D synthesis).
    pub scratch: usize,
    /// [`Method::Standard`]'s view-aligned sheet of optical depth and colour.
    pub view_sheet: usize,
    /// [`Method::Wavelet`]'s per-level footprint tables.
    pub pyramid: usize,
}

impl Memory {
    /// Length of the shared tables buffer.
    pub fn tables(&self) -> usize {
        self.lut + self.footprint + self.segments + self.pyramid
    }
    /// Length of one tile's work buffer.
    pub fn work(&self) -> usize {
        self.accum + self.sheets + self.classified + self.gradients + self.scratch + self.view_sheet
    }
}

/// Largest image side.
pub const MAX_IMAGE_SIDE: u32 = 1 << 15;
/// Largest sheet resolution and intermediate-plane count.
pub const MAX_RES: u32 = 64;

/// Most planes between a plane and its z-gradient neighbours (an offset of
/// more than this many intermediate planes is shortened to it).
pub const MAX_GRAD_REACH: usize = 8;
/// Largest sheet side in samples: sheet coordinates are f32, exact to a
/// small fraction of a sample below this.
pub const MAX_SHEET_SIDE: usize = 1 << 20;
/// Most samples along one ray.
pub const MAX_RAY_SAMPLES: f64 = (1u64 << 24) as f64;

/// The principal-axis frame: `a` is the slicing axis, `b` and `c` the sheet
/// axes (sheet column and row).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub struct Axes {
    /// Slicing axis (0 = x, 1 = y, 2 = z).
    pub a: usize,
    /// Sheet column axis.
    pub b: usize,
    /// Sheet row axis.
    pub c: usize,
}

/// An affine map `base + px*dx + py*dy + z*dz` from pixel (centre) and plane
/// position (index units along the slicing axis) to a sheet coordinate.
#[derive(Clone, Copy, PartialEq, Debug)]
pub(crate) struct Affine {
    pub base: f64,
    pub dx: f64,
    pub dy: f64,
    pub dz: f64,
}

/// Everything decided before rendering.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub(crate) scene: Scene,
    pub(crate) dims: [usize; 3],
    pub(crate) spacing: [f64; 3],
    pub(crate) basis: Basis,
    pub(crate) pixel: f64,
    pub(crate) axes: Axes,
    pub(crate) reverse: bool,
    pub(crate) cos_theta: f64,
    pub(crate) k: u32,
    pub(crate) sheet: [usize; 2],
    pub(crate) warp: [Affine; 2],
    pub(crate) planes: usize,
    pub(crate) plane_step: f64,
    pub(crate) half_width: usize,
    pub(crate) grad_offset: usize,
    /// Planes between a plane and the neighbours of its z central
    /// difference (0 without shading; absorption-only scenes have none).
    pub(crate) grad_reach: usize,
    pub(crate) lut_rows: usize,
    pub(crate) std_side: usize,
    pub(crate) std_half: f64,
    /// Footprint-table samples per world unit.
    pub(crate) std_res: f64,
    /// [`Method::Wavelet`]'s level structure.
    pub(crate) pyramid: Option<Shape>,
}

fn checked_mul(a: usize, b: usize) -> Result<usize, Error> {
    a.checked_mul(b).ok_or(Error::TooLarge)
}

impl Plan {
    /// Plans `scene` for a volume of `dims` samples at `spacing`.
    pub fn new(scene: &Scene, dims: [usize; 3], spacing: [f64; 3]) -> Result<Plan, Error> {
        let s = scene;
        if s.width == 0 || s.height == 0 || dims.contains(&0) {
            return Err(Error::ZeroSize);
        }
        if s.width > MAX_IMAGE_SIDE
            || s.height > MAX_IMAGE_SIDE
            || dims.iter().any(|&d| d > 1 << 24)
        {
            return Err(Error::TooLarge);
        }
        if spacing.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(Error::BadParameter("spacing"));
        }
        s.kernel.validate()?;
        if s.sheet_res > MAX_RES {
            return Err(Error::BadParameter("sheet_res"));
        }
        if s.slices == 0 || s.slices > MAX_RES {
            return Err(Error::BadParameter("slices"));
        }
        if !(2..=1 << 20).contains(&s.lut_len) {
            return Err(Error::BadParameter("lut_len"));
        }
        if !(1..=256).contains(&s.footprint_res) {
            return Err(Error::BadParameter("footprint_res"));
        }
        if !(s.early_termination >= 0.0 && s.early_termination < 1.0) {
            return Err(Error::BadParameter("early_termination"));
        }
        if s.background.iter().any(|c| !(0.0..=1.0).contains(c)) {
            return Err(Error::BadParameter("background"));
        }
        if let Some(sh) = s.shading {
            let w = [sh.ambient, sh.diffuse, sh.specular];
            if w.iter().any(|v| !(v.is_finite() && *v >= 0.0 && *v <= 4.0)) || sh.shininess > 1024 {
                return Err(Error::BadParameter("shading"));
            }
            if !(sh.offset.is_finite() && sh.offset > 0.0 && sh.offset <= 8.0) {
                return Err(Error::BadParameter("shading offset"));
            }
        }
        let mut scene = s.clone();
        if scene.absorption_only {
            // Nothing to shade without colour: no gradient sheets either.
            scene.shading = None;
        }
        let s = &scene;
        if let Some(side) = s.preintegration {
            if !(2..=1024).contains(&side) {
                return Err(Error::BadParameter("preintegration"));
            }
            if !s.method.sheets() || s.classify != Classify::Pixel {
                return Err(Error::Unsupported(
                    "pre-integration needs a high-resolution method with per-pixel classification",
                ));
            }
        }
        if s.method == Method::Standard && s.splat == Splat::Separable {
            return Err(Error::Unsupported(
                "standard splatting's view-dependent footprint is not separable",
            ));
        }
        let basis = s.camera.basis()?;

        // World extent of the box spanned by the samples, and pixel size.
        let ext: [f64; 3] = core::array::from_fn(|i| (dims[i] - 1) as f64 * spacing[i]);
        let diag = libm::sqrt(dot(ext, ext));
        // A single sample (diagonal 0) is framed as a unit box.
        let diag = if diag > 0.0 { diag } else { 1.0 };
        let pixel = diag / s.width.max(s.height) as f64 / s.camera.zoom;
        if !(pixel.is_finite() && pixel > 0.0) {
            return Err(Error::BadParameter("zoom"));
        }

        // Principal axis: largest |e_a|, ties to the lower axis.
        let e = basis.eye;
        let mut a = 0;
        for i in 1..3 {
            if libm::fabs(e[i]) > libm::fabs(e[a]) {
                a = i;
            }
        }
        let (b, c) = match a {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        let axes = Axes { a, b, c };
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
            // Derivation in DESIGN notes: X = Q - t e meets the plane X_a =
            // (z - (n_a-1)/2) s_a; the sheet coordinate is k (X_axis/s_axis +
            // (n_axis-1)/2).
            let g = e[axis] / e[a];
            let kr = k as f64 / spacing[axis];
            let rx = basis.right[axis] - g * basis.right[a];
            let uy = basis.up[axis] - g * basis.up[a];
            let (w, h) = (s.width as f64, s.height as f64);
            Affine {
                base: kr
                    * ((0.5 - w / 2.0) * pixel * rx + (h / 2.0 - 0.5) * pixel * uy
                        - g * (dims[a] - 1) as f64 / 2.0 * spacing[a])
                    + k as f64 * (dims[axis] - 1) as f64 / 2.0,
                dx: kr * pixel * rx,
                dy: -kr * pixel * uy,
                dz: kr * g * spacing[a],
            }
        });

        let (planes, plane_step) = match s.method {
            Method::Intermediate => (
                checked_mul(dims[a] - 1, s.slices as usize)? + 1,
                1.0 / s.slices as f64,
            ),
            _ => (dims[a], 1.0),
        };
        // The z difference spans the shading offset, as the ray caster's
        // does: with M intermediate planes per slice that is M·offset
        // planes, not the neighbouring plane 1/M away (whose difference is
        // the kernel's local slope: noisy on real data, Catmull-Rom's and
        // the tent's kinks included).
        let grad_reach = match s.shading {
            Some(sh) => {
                let r = libm::floor(sh.offset as f64 / plane_step + 0.5);
                (r.clamp(1.0, MAX_GRAD_REACH as f64)) as usize
            }
            None => 0,
        };

        if s.preintegration.is_some() && planes > 1 << 14 {
            // The previous plane's index is kept in the numeric type.
            return Err(Error::TooLarge);
        }
        let radius = s.kernel.radius();
        let half_width = libm::ceil(radius * k as f64) as usize;
        let grad_offset = match s.shading {
            Some(sh) => (libm::floor(sh.offset as f64 * k as f64 + 0.5) as usize).max(1),
            None => 0,
        };

        if s.method == Method::Raycast {
            let longest = diag / s.step;
            if !(s.step.is_finite() && s.step > 0.0 && longest <= MAX_RAY_SAMPLES) {
                return Err(Error::BadParameter("step"));
            }
        }

        // Standard: the footprint table covers the kernel's bounding sphere,
        // sampled per voxel of the finest spacing (so scaling the spacing
        // scales the table with it).
        let std_res = s.footprint_res as f64 / spacing[0].min(spacing[1]).min(spacing[2]);
        let rs = [0, 1, 2].map(|i| radius * spacing[i]);
        let std_half = libm::sqrt(dot(rs, rs));
        let std_side = if s.method == Method::Standard {
            2 * (libm::ceil(std_half * std_res) as usize) + 1
        } else {
            0
        };
        checked_mul(std_side, std_side)?;

        let pyramid = match (s.method, s.wavelet) {
            (Method::Wavelet, Some(lv)) => {
                check_levels(dims, lv.levels)?;
                let kept = lv.levels.saturating_sub(lv.lod_drop);
                if lv.lod_drop > lv.levels {
                    return Err(Error::BadParameter("lod_drop exceeds the levels"));
                }
                if lv.band.is_some_and(|b| b >= kept) {
                    return Err(Error::BadParameter(
                        "band: no such detail level (0 = coarsest, below levels - lod_drop)",
                    ));
                }
                Some(
                    Shape::new(&lv, dims, s.splat, k, half_width)
                        .ok_or(Error::BadParameter("wavelet levels"))?,
                )
            }
            (Method::Wavelet, None) => {
                return Err(Error::BadParameter(
                    "a wavelet scene needs the volume's levels (Scene::wavelet)",
                ))
            }
            _ => None,
        };

        Ok(Plan {
            scene: scene.clone(),
            dims,
            spacing,
            basis,
            pixel,
            axes,
            reverse,
            cos_theta,
            k,
            sheet,
            warp,
            planes,
            plane_step,
            half_width,
            grad_offset,
            grad_reach,
            lut_rows: s.lut_len as usize,
            std_side,
            std_half,
            std_res,
            pyramid,
        })
    }

    /// The scene this plan was made for.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }
    /// The slicing axis and the two sheet axes.
    pub fn axes(&self) -> Axes {
        self.axes
    }
    /// Sheet samples per voxel (`k`).
    pub fn sheet_res(&self) -> u32 {
        self.k
    }
    /// Full sheet size in samples (columns, rows).
    pub fn sheet_size(&self) -> [usize; 2] {
        self.sheet
    }
    /// Number of planes composited (slices, or intermediate planes).
    pub fn planes(&self) -> usize {
        self.planes
    }
    /// `|cos θ|` between the view direction and the slicing axis.
    pub fn cos_theta(&self) -> f64 {
        self.cos_theta
    }
    /// Pixel size in world units.
    pub fn pixel_size(&self) -> f64 {
        self.pixel
    }
    /// Whether planes are drawn from the last slice to the first (the
    /// viewer sits on the positive side of the slicing axis).
    pub fn reversed(&self) -> bool {
        self.reverse
    }
    /// The whole image as a tile.
    pub fn full_frame(&self) -> Rect {
        Rect::new(0, 0, self.scene.width, self.scene.height)
    }

    pub(crate) fn colour(&self) -> bool {
        !self.scene.absorption_only
    }

    /// Values per pixel accumulator: colour and transmittance (or
    /// transmittance), plus the previous plane's density and index when
    /// segments are pre-integrated.
    pub(crate) fn accum_stride(&self) -> usize {
        let base = if self.colour() { 4 } else { 1 };
        base + if self.scene.preintegration.is_some() {
            2
        } else {
            0
        }
    }

    /// Index (along the slicing axis, in plane steps) of the `p`-th plane in
    /// front-to-back order.
    pub(crate) fn plane_index(&self, p: usize) -> usize {
        if self.reverse {
            self.planes - 1 - p
        } else {
            p
        }
    }

    /// Position (index units along the slicing axis) of the `p`-th plane in
    /// front-to-back order.
    pub(crate) fn plane_z(&self, p: usize) -> f64 {
        self.plane_index(p) as f64 * self.plane_step
    }

    /// The slab of plane `z`, clipped to the box: `(lo, hi)` in index units.
    pub(crate) fn slab(&self, z: f64) -> (f64, f64) {
        let top = (self.dims[self.axes.a] - 1) as f64;
        let h = self.plane_step / 2.0;
        ((z - h).max(0.0), (z + h).min(top))
    }

    /// World length of a full interior slab along a ray.
    pub(crate) fn slab_len(&self) -> f64 {
        self.plane_step * self.spacing[self.axes.a] / self.cos_theta
    }

    /// Sheet samples that the pixels of `tile` read at plane `z` (bilinear
    /// neighbours and one sample of slack for rounding), clipped to the sheet.
    pub(crate) fn needed(&self, tile: Rect, z: f64) -> Region {
        let corners = |aff: &Affine| {
            let (x0, x1) = (tile.x as f64, (tile.x + tile.w - 1) as f64);
            let (y0, y1) = (tile.y as f64, (tile.y + tile.h - 1) as f64);
            let b = aff.base + z * aff.dz;
            let at = |x: f64, y: f64| b + x * aff.dx + y * aff.dy;
            // Rounded products and sums are monotone in each operand, so the
            // extremes over the tile's four corners are the corners the
            // signs of dx and dy pick (two evaluations in software double
            // precision on a single-precision FPU, not four and six
            // comparisons).
            let ((xl, xh), (yl, yh)) = (
                if aff.dx >= 0.0 { (x0, x1) } else { (x1, x0) },
                if aff.dy >= 0.0 { (y0, y1) } else { (y1, y0) },
            );
            let (lo, hi) = (at(xl, yl), at(xh, yh));
            if lo.is_nan() || hi.is_nan() {
                return (i64::MAX, i64::MIN); // nothing is needed
            }
            (libm::floor(lo) as i64 - 1, libm::floor(hi) as i64 + 2)
        };
        self.on_sheet(corners(&self.warp[0]), corners(&self.warp[1]))
    }

    /// The sample ranges `m0..=m1` and `n0..=n1` clipped to the sheet.
    fn on_sheet(&self, (m0, m1): (i64, i64), (n0, n1): (i64, i64)) -> Region {
        let (w, h) = (self.sheet[0] as i64, self.sheet[1] as i64);
        Region {
            m0: m0.max(0),
            m1: m1.min(w - 1),
            n0: n0.max(0),
            n1: n1.min(h - 1),
        }
    }

    /// Upper bounds of `needed` width and height for a tile of `w × h`
    /// pixels, widened by `extra_z` plane steps of drift and `grow` samples on
    /// each side.
    fn region_bound(&self, w: u32, h: u32, extra_z: f64, grow: usize) -> [usize; 2] {
        let bound = |aff: &Affine, full: usize| {
            let ext = libm::fabs(aff.dx) * (w - 1) as f64
                + libm::fabs(aff.dy) * (h - 1) as f64
                + libm::fabs(aff.dz) * extra_z;
            // floor(hi)+2 - (floor(lo)-1) + 1 <= ext + 5.
            let n = libm::ceil(ext) as usize + 5;
            n.min(full) + 2 * grow
        };
        [
            bound(&self.warp[0], self.sheet[0]),
            bound(&self.warp[1], self.sheet[1]),
        ]
    }

    /// Density sheets kept at once: the plane and, for z gradients, the
    /// `grad_reach` planes either side.
    pub(crate) fn ring(&self) -> usize {
        2 * self.grad_reach + 1
    }

    /// Sheet regions (density, classified) bounds for a tile size.
    pub(crate) fn sheet_bounds(&self, w: u32, h: u32) -> ([usize; 2], [usize; 2]) {
        let need = self.region_bound(w, h, 0.0, 0);
        let dens = if self.grad_reach > 0 {
            let span = 2.0 * self.grad_reach as f64 * self.plane_step;
            self.region_bound(w, h, span, self.grad_offset)
        } else {
            need
        };
        (dens, need)
    }

    /// Voxels (along one sheet axis) whose footprints reach a region of
    /// `len` sheet samples (not clipped to the volume: under the periodic
    /// boundary the range wraps around).
    pub(crate) fn voxel_bound(&self, len: usize) -> usize {
        (len + 2 * self.half_width) / self.k as usize + 2
    }

    /// Buffer lengths for tiles of at most `w × h` pixels.
    pub fn memory(&self, w: u32, h: u32) -> Result<Memory, Error> {
        if w == 0 || h == 0 {
            return Err(Error::ZeroSize);
        }
        let colour = self.colour();
        let px = checked_mul(w as usize, h as usize)?;
        let acc_ch = if colour { 4 } else { 1 };
        let mut m = Memory {
            lut: checked_mul(self.lut_rows, Lut::<f32>::channels(colour))?,
            ..Memory::default()
        };
        if let Some(side) = self.scene.preintegration {
            let side = side as usize;
            m.segments = checked_mul(
                side * side,
                crate::segment::Segments::<f32>::channels(colour),
            )?;
        }
        match self.scene.method {
            Method::Raycast => {}
            Method::Standard => {
                m.footprint = self.std_side * self.std_side;
                m.accum = checked_mul(px, acc_ch)?;
                m.view_sheet = checked_mul(px, acc_ch)?;
            }
            _ => {
                m.footprint = 2 * self.half_width + 1 + crate::footprint::z_table_len(self);
                m.accum = checked_mul(px, self.accum_stride())?;
                let (dens, need) = self.sheet_bounds(w, h);
                let ring = self.ring();
                m.sheets = checked_mul(ring, checked_mul(dens[0], dens[1])?)?;
                let need_len = checked_mul(need[0], need[1])?;
                match self.scene.classify {
                    Classify::Sheet => m.classified = checked_mul(acc_ch, need_len)?,
                    Classify::Pixel if ring > 1 => m.gradients = checked_mul(3, need_len)?,
                    Classify::Pixel => {}
                }
                if let Some(sh) = &self.pyramid {
                    m.pyramid = sh.tables_len();
                    if self.scene.splat == Splat::Separable {
                        m.scratch = synthesis::scratch_len(sh, sh.table[sh.fin][PHI].1, dens);
                    }
                } else if self.scene.splat == Splat::Separable {
                    let ni = self.voxel_bound(dens[0]);
                    let nj = self.voxel_bound(dens[1]);
                    m.scratch = checked_mul(ni, nj)?
                        .checked_add(checked_mul(ni, dens[1])?)
                        .ok_or(Error::TooLarge)?;
                }
            }
        }
        m.tables().checked_add(m.work()).ok_or(Error::TooLarge)?;
        Ok(m)
    }

    /// Checks that `tile` lies inside the image and is not empty.
    pub(crate) fn check_tile(&self, tile: Rect) -> Result<(), Error> {
        let (w, h) = (self.scene.width as u64, self.scene.height as u64);
        let right = tile.x as u64 + tile.w as u64;
        let bottom = tile.y as u64 + tile.h as u64;
        if tile.w == 0 || tile.h == 0 || right > w || bottom > h {
            return Err(Error::BadTile);
        }
        Ok(())
    }

    /// World position of pixel centre `(px, py)` on the image plane through
    /// the volume centre.
    pub(crate) fn pixel_origin(&self, px: u32, py: u32) -> [f64; 3] {
        let (w, h) = (self.scene.width as f64, self.scene.height as f64);
        let x = (px as f64 + 0.5 - w / 2.0) * self.pixel;
        let y = (h / 2.0 - (py as f64 + 0.5)) * self.pixel;
        let (r, u) = (self.basis.right, self.basis.up);
        [0, 1, 2].map(|i| x * r[i] + y * u[i])
    }

    /// Index-space position of world point `p`.
    pub(crate) fn to_index(&self, p: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|i| p[i] / self.spacing[i] + (self.dims[i] - 1) as f64 / 2.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transfer::ControlPoint;

    /// `needed` as defined: the extremes over all four tile corners.
    fn needed_by_definition(plan: &Plan, tile: Rect, z: f64) -> Region {
        let corners = |aff: &Affine| {
            let xs = [tile.x as f64, (tile.x + tile.w - 1) as f64];
            let ys = [tile.y as f64, (tile.y + tile.h - 1) as f64];
            let b = aff.base + z * aff.dz;
            let vals = ys.map(|y| xs.map(|x| b + x * aff.dx + y * aff.dy));
            let lo = vals.iter().flatten().fold(f64::INFINITY, |a, &v| a.min(v));
            let hi = vals
                .iter()
                .flatten()
                .fold(f64::NEG_INFINITY, |a, &v| a.max(v));
            (libm::floor(lo) as i64 - 1, libm::floor(hi) as i64 + 2)
        };
        plan.on_sheet(corners(&plan.warp[0]), corners(&plan.warp[1]))
    }

    #[test]
    fn needed_picks_the_extreme_corners() {
        let p = |density, alpha| ControlPoint {
            density,
            rgb: [1.0; 3],
            alpha,
        };
        let tf = TransferFunction::new(&[p(0.0, 0.0), p(1.0, 1.0)]).unwrap();
        let mut scene = Scene::new(Method::Complete, tf);
        (scene.width, scene.height) = (97, 61);
        let mut checked = 0;
        // Every octant and the axis-aligned views (zero dx or dy).
        for azimuth in (-180..180).step_by(15) {
            for elevation in (-90..=90).step_by(15) {
                scene.camera = Camera {
                    azimuth: azimuth as f64,
                    elevation: elevation as f64,
                    zoom: 1.0 + (azimuth + 180) as f64 / 360.0,
                };
                let plan = Plan::new(&scene, [19, 23, 17], [1.0, 0.7, 1.3]).unwrap();
                let tiles = Rect::new(0, 0, 97, 61)
                    .tiles(13, 7)
                    .chain([Rect::new(5, 9, 1, 1)]);
                for tile in tiles {
                    for q in (0..plan.planes).step_by(3) {
                        let z = plan.plane_z(q);
                        assert_eq!(plan.needed(tile, z), needed_by_definition(&plan, tile, z));
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 10_000, "{checked}");
    }
}
