//! Scene → Plan: every decision and every buffer size, before any work.
//!
//! Enters: a [`Scene`] and the volume's dimensions and spacing. Leaves: a
//! [`Plan`] that every later stage reads (and, through
//! [`Plan::memory`], the two buffer lengths the caller provides).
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

mod footprint;
mod geometry;
mod memory;
mod tile;
mod validate;
mod view;

pub use geometry::Rect;
pub(crate) use geometry::Region;
pub use memory::Memory;
pub(crate) use tile::{Live, Tile};

use crate::error::{Error, Parameter};
use crate::scene::camera::Basis;
use crate::scene::{Clip, Method, Scene, Warp};
use crate::wavelet::Shape;
use footprint::StandardFootprint;
use view::View;

/// Largest image side.
pub const MAX_IMAGE_SIDE: u32 = 1 << 15;
/// Largest sheet resolution and intermediate-plane count.
pub const MAX_RES: u32 = 64;

/// The largest plane stride ([`crate::Scene::stride`]).
pub const MAX_STRIDE: u32 = 8;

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

impl Axes {
    /// The axes of sheets across `a` (0 = x, 1 = y, 2 = z): the other two,
    /// ascending, as columns and rows.
    pub(crate) fn across(a: usize) -> Axes {
        let (b, c) = match a {
            0 => (1, 2),
            1 => (0, 2),
            _ => (0, 1),
        };
        Axes { a, b, c }
    }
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
    /// Composite in sheet space and warp once ([`crate::Warp::Once`], a
    /// high-resolution method).
    once: bool,
}

pub(crate) fn checked_mul(a: usize, b: usize) -> Result<usize, Error> {
    a.checked_mul(b).ok_or(Error::TooLarge)
}

impl Plan {
    /// Plans `scene` for a volume of `dims` samples at `spacing`: the
    /// scene is validated, the view decides the axes, sheet and warp, the
    /// method the planes and its own tables' sizes.
    ///
    /// ```
    /// use hisplat_core::*;
    /// let tf = TransferFunction::new(&[
    ///     ControlPoint { density: 0.0, rgb: [0.0; 3], alpha: 0.0 },
    ///     ControlPoint { density: 1.0, rgb: [1.0; 3], alpha: 0.5 },
    /// ])?;
    /// let mut scene = Scene::new(Method::Intermediate { slices: 3 }, tf);
    /// scene.camera.azimuth = 90.0; // looking down -x: x is the slicing axis
    /// let plan = Plan::new(&scene, [9, 5, 7], [1.0; 3])?;
    /// assert_eq!(plan.axes().a, 0);
    /// assert_eq!(plan.planes(), (9 - 1) * 3 + 1);
    /// scene.camera.zoom = f64::NAN;
    /// assert_eq!(
    ///     Plan::new(&scene, [9, 5, 7], [1.0; 3]),
    ///     Err(Error::OutOfRange(Parameter::Zoom))
    /// );
    /// # Ok::<(), Error>(())
    /// ```
    pub fn new(scene: &Scene, dims: [usize; 3], spacing: [f64; 3]) -> Result<Plan, Error> {
        let scene = validate::scene(scene, dims, spacing)?;
        let s = &scene;
        let view = View::new(s, dims, spacing)?;
        let (a, k) = (view.axes.a, view.k);
        let (planes, plane_step) = match s.method {
            Method::Intermediate { slices } => (
                checked_mul(dims[a] - 1, slices as usize)? + 1,
                1.0 / slices as f64,
            ),
            // Planes at slices 0, s, 2s, … up to the last slice.
            _ => ((dims[a] - 1) / s.stride as usize + 1, s.stride as f64),
        };
        if s.preintegration.is_some() && planes > 1 << 14 {
            // The previous plane's index is kept in the numeric type.
            return Err(Error::TooLarge);
        }
        // The z difference spans the shading offset, as the ray caster's
        // does: with M intermediate planes per slice that is M·offset
        // planes, not the neighbouring plane 1/M away (whose difference is
        // the kernel's local slope: noisy on real data, Catmull-Rom's and
        // the tent's kinks included).
        let (grad_reach, grad_offset) = match s.shading {
            Some(sh) => {
                let r = libm::floor(sh.offset as f64 / plane_step + 0.5);
                (
                    (r.clamp(1.0, MAX_GRAD_REACH as f64)) as usize,
                    (libm::floor(sh.offset as f64 * k as f64 + 0.5) as usize).max(1),
                )
            }
            None => (0, 0),
        };
        let half_width = libm::ceil(s.kernel.radius() * k as f64) as usize;
        if let Method::Raycast { step } = s.method {
            let longest = view.diag / step;
            if !(step.is_finite() && step > 0.0 && longest <= MAX_RAY_SAMPLES) {
                return Err(Error::OutOfRange(Parameter::Step));
            }
        }
        let standard = StandardFootprint::new(s, spacing)?;
        let pyramid = match s.method {
            Method::Wavelet(lv) => Some(validate::levels(&lv, dims, s.splat, k, half_width)?),
            _ => None,
        };
        let once = s.warp == Warp::Once && s.method.sheets();
        Ok(Plan {
            lut_rows: s.lut_len as usize,
            scene,
            dims,
            spacing,
            basis: view.basis,
            pixel: view.pixel,
            axes: view.axes,
            reverse: view.reverse,
            cos_theta: view.cos_theta,
            k,
            sheet: view.sheet,
            warp: view.warp,
            planes,
            plane_step,
            half_width,
            grad_offset,
            grad_reach,
            std_side: standard.side,
            std_half: standard.half,
            std_res: standard.res,
            pyramid,
            once,
        })
    }

    /// The scene this plan was made for.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }
    /// The dimensions of the box rendered (the volume's; a wavelet
    /// volume's before its padding).
    pub fn dims(&self) -> [usize; 3] {
        self.dims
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

    /// Whether the frame composites in sheet space and warps once (always
    /// false in a core built without the `warp-once` feature, whose code
    /// is then left out).
    #[inline(always)]
    pub(crate) fn once(&self) -> bool {
        cfg!(feature = "warp-once") && self.once
    }

    /// The slab the scene composites (always `None` in a core built
    /// without the `clip` feature, whose code is then left out).
    #[inline(always)]
    pub(crate) fn clip(&self) -> Option<Clip> {
        // A constant `None` without the feature: every clipped path folds away.
        if cfg!(feature = "clip") {
            self.scene.clip
        } else {
            None
        }
    }

    /// Whether the clip leaves out plane `z` (index units along the slicing
    /// axis): only a clip across the slicing axis does, whole planes.
    pub(crate) fn clips_plane(&self, z: f64) -> bool {
        self.clip()
            .is_some_and(|c| c.axis == self.axes.a && !c.holds(z))
    }

    /// A clip across a sheet axis: that axis (0: columns, 1: rows) and the
    /// sheet coordinates `[lo, hi)` it keeps, in the walker's single
    /// precision (`k` samples per index unit). Bounds past the sheet are
    /// clamped just beyond it, which keeps or leaves out the same samples;
    /// neighbouring slabs round their common bound alike, so every sample
    /// falls in exactly one.
    pub(crate) fn sheet_clip(&self) -> Option<(usize, f32, f32)> {
        let c = self.clip()?;
        let s = [self.axes.b, self.axes.c]
            .iter()
            .position(|&a| a == c.axis)?;
        let top = self.sheet[s] as f64 + 2.0;
        let at = |x: f64| (x * self.k as f64).clamp(-2.0, top) as f32;
        Some((s, at(c.lo), at(c.hi)))
    }

    /// Voxels beyond a clip across `axis` that the samples it keeps may
    /// read: the kernel's radius, a sheet sample's cell (`1/k`), the
    /// gradient offset, and for standard splatting a footprint's radius
    /// across the plane (a caller holding only a slab of the volume holds
    /// this many more slices on each side).
    pub fn reach(&self, axis: usize) -> usize {
        let offset = self.scene.shading.map_or(0.0, |s| s.offset as f64);
        let spread = match self.scene.method {
            Method::Standard { .. } => {
                let s = self.spacing.get(axis).copied().unwrap_or(1.0);
                self.std_half / (self.cos_theta * s)
            }
            _ => self.scene.kernel.radius() + 1.0,
        };
        // Reaches are at most a few hundred voxels; the cast saturates.
        (libm::ceil(spread + offset) + 1.0) as usize
    }

    /// `need` (plane `z`'s sheet region) less what the clip leaves out,
    /// keeping the cells of every kept sample.
    pub(crate) fn clip_region(&self, need: Region, z: f64) -> Region {
        if self.clips_plane(z) {
            return Region::EMPTY;
        }
        let Some((s, lo, hi)) = self.sheet_clip() else {
            return need;
        };
        // A sample at u reads the cell floor(u) ..= floor(u) + 1.
        let (a, b) = (libm::floorf(lo) as i64, libm::floorf(hi) as i64 + 1);
        let keep = match s {
            0 => Region {
                m0: a,
                m1: b,
                ..need
            },
            _ => Region {
                n0: a,
                n1: b,
                ..need
            },
        };
        need.intersect(keep)
    }

    /// The early-termination threshold in `N` (`None` when off).
    pub(crate) fn early<N: crate::num::Num>(&self, sat: &mut u32) -> Option<N> {
        let t = self.scene.early_termination;
        (t > 0.0).then(|| N::from_f64(t as f64, sat))
    }

    pub(crate) fn colour(&self) -> bool {
        !self.scene.absorption_only
    }

    /// Whether pixels show the largest (`Some(true)`) or smallest density
    /// along their ray instead of compositing (never without the
    /// `projection` feature).
    #[inline(always)]
    pub(crate) fn projection(&self) -> Option<bool> {
        match self.scene.mode {
            _ if !cfg!(feature = "projection") => None,
            crate::scene::Mode::Emission => None,
            crate::scene::Mode::Maximum => Some(true),
            crate::scene::Mode::Minimum => Some(false),
        }
    }

    /// Where a pixel accumulator keeps its transmittance: after the three
    /// colour channels, or first in absorption-only mode (what early
    /// termination reads).
    pub(crate) fn transmittance_slot(&self) -> usize {
        if self.colour() {
            3
        } else {
            0
        }
    }

    /// Values per pixel accumulator: colour and transmittance (or
    /// transmittance), plus the previous plane's density and index when
    /// segments are pre-integrated.
    pub(crate) fn accum_stride(&self) -> usize {
        let base = self.transmittance_slot() + 1;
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

    /// Slices per plane (the scene's stride).
    pub(crate) fn stride(&self) -> usize {
        self.scene.stride as usize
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
        // With a stride the last plane may lie short of the last slice: its
        // slab reaches it, so the slabs still cover the box. (Without one
        // the last plane is the last slice; intermediate planes' positions
        // are rounded, so the rule stays off there, keeping their bytes.)
        if self.stride() > 1 && z + self.plane_step > top {
            return ((z - h).max(0.0), top);
        }
        ((z - h).max(0.0), (z + h).min(top))
    }

    /// World length of a full interior slab along a ray.
    pub(crate) fn slab_len(&self) -> f64 {
        self.plane_step * self.spacing[self.axes.a] / self.cos_theta
    }
}
