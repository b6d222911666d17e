//! What to render and how: the [`Scene`] (method, kernel, camera,
//! transfer function, shading and the knobs that trade speed for accuracy).
//!
//! Enters: nothing but the caller's choices. Leaves: a validated-later
//! description the plan turns into decisions ([`crate::Plan::new`]).

pub(crate) mod camera;
pub(crate) mod kernel;
pub(crate) mod transfer;

use crate::wavelet::Levels;
use camera::Camera;
use kernel::Kernel;
use transfer::TransferFunction;

/// The rendering methods (docs/DESIGN.md, "The pipeline"), each with the
/// parameters only it reads.
#[derive(Clone, Copy, PartialEq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Method {
    /// Ray casting (thesis §2.3.1): point samples every `step` world units
    /// (voxel units at unit spacing) along each ray.
    Raycast {
        /// The sampling distance.
        step: f64,
    },
    /// Westover splatting of shaded colour and opacity (§2.3.2).
    Standard {
        /// Footprint-table samples per voxel (of the finest spacing).
        footprint_res: u32,
    },
    /// Fast high-resolution splatting: slice densities with the z-integrated
    /// kernel (§4.2.1–4.2.2).
    Fast,
    /// Complete high-resolution splatting: slab integrals of the kernel over
    /// all slices in reach (§4.2.3).
    Complete,
    /// `slices` point-sampled planes per slice spacing (§4.5).
    Intermediate {
        /// Planes per slice spacing, `M`.
        slices: u32,
    },
    /// Wavelet splatting of a (compressed) wavelet volume (ch 5): `complete`
    /// splatting of the function the coefficients describe, periodic in
    /// every axis like the transform. The levels say the volume's shape and
    /// which levels to render.
    Wavelet(Levels),
}

impl Method {
    /// Ray casting at the default step, half a voxel.
    pub const RAYCAST: Method = Method::Raycast { step: 0.5 };
    /// Standard splatting with the default footprint table, 8 samples per
    /// voxel.
    pub const STANDARD: Method = Method::Standard { footprint_res: 8 };
    /// Intermediate-slice splatting with the default 4 planes per slice.
    pub const INTERMEDIATE: Method = Method::Intermediate { slices: 4 };

    /// The methods that render volume samples (all but [`Method::Wavelet`],
    /// which renders coefficients), with their default parameters.
    pub const ON_SAMPLES: [Method; 5] = [
        Method::RAYCAST,
        Method::STANDARD,
        Method::Fast,
        Method::Complete,
        Method::INTERMEDIATE,
    ];

    /// The method's name: `raycast`, `standard`, `fast`, `complete`,
    /// `intermediate` or `wavelet`.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Raycast { .. } => "raycast",
            Method::Standard { .. } => "standard",
            Method::Fast => "fast",
            Method::Complete => "complete",
            Method::Intermediate { .. } => "intermediate",
            Method::Wavelet(_) => "wavelet",
        }
    }

    /// Whether the method reconstructs density sheets parallel to the
    /// slices (the high-resolution methods).
    pub(crate) fn sheets(&self) -> bool {
        matches!(
            self,
            Method::Fast | Method::Complete | Method::Intermediate { .. } | Method::Wavelet(_)
        )
    }

    /// Planes per slice spacing: `slices` for intermediate-slice
    /// splatting, one for every other method.
    pub(crate) fn planes_per_slice(&self) -> u32 {
        match self {
            Method::Intermediate { slices } => *slices,
            _ => 1,
        }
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

/// Where the high-resolution methods composite (a knob: speed for
/// accuracy).
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Warp {
    /// Every sheet is warped into the image and composited at the pixels
    /// (the thesis: each pixel interpolates each sheet).
    #[default]
    PerPlane,
    /// Sheets are composited in sheet space, one intermediate sample per
    /// sheet sample at the plane's constant offset, and the intermediate
    /// image is warped into the output once (the shear-warp
    /// factorisation): the work follows the sheets' resolution, not the
    /// image's, and every output pixel interpolates the composited colour
    /// and transmittance of its four intermediate neighbours.
    Once,
}

/// What a pixel shows of the densities along its ray.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Mode {
    /// Emission and absorption: colours and opacities composited front to
    /// back (the thesis).
    #[default]
    Emission,
    /// Maximum intensity projection: the transfer function's colour at the
    /// largest density along the ray, opacity and shading ignored; the
    /// background where the ray misses the volume. Ray casting takes the
    /// largest of its samples, the high-resolution methods the largest of
    /// the pixel's interpolated sheet densities.
    Maximum,
    /// Minimum intensity projection: as [`Mode::Maximum`], the smallest.
    Minimum,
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

/// What to render and how. Built by [`Scene::new`] (whose documentation
/// lists the defaults) and then adjusted field by field; new fields may be
/// added without breaking callers.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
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
    /// Slices per plane for [`Method::Fast`] and [`Method::Complete`]
    /// (1: a plane at every slice, the thesis; `s`: at every `s`-th, each
    /// slab `s` slices thick — a knob, speed for accuracy: a layer thinner
    /// than a slab is sampled once per slab, or averaged over it).
    pub stride: u32,
    /// Stop a pixel once its transmittance falls below this (0: never).
    pub early_termination: f32,
    /// Warp every plane into the image, or composite in sheet space and
    /// warp once (high-resolution methods).
    pub warp: Warp,
    /// Background colour behind the volume.
    pub background: [f32; 3],
    /// Emission–absorption, or a maximum or minimum intensity projection
    /// (ray casting and the high-resolution methods).
    pub mode: Mode,
    /// Composite only the medium inside a slab (`None`: all of it) — the
    /// part of the volume one rank of a distributed render owns.
    pub clip: Option<Clip>,
}

/// A slab of the medium: the samples whose index coordinate along `axis`
/// (0 = x, 1 = y, 2 = z) lies in `[lo, hi)`. Every sample a method
/// composites — a ray-casting sample, or a ray's crossing of a plane — is
/// kept or left out whole, with its own slab length along the ray, so
/// clips that tile an axis (`hi` of one is `lo` of the next) partition the
/// samples exactly: composited front to back in their order along the
/// view, their images make the unclipped one (up to the rounding of the
/// over operator's association, and a pixel that early termination would
/// have stopped in an earlier slab). Reconstruction still reads the
/// voxels around a kept sample, so a caller holding only part of a
/// volume needs the kernel's reach (and the gradient offset) beyond the
/// slab. Infinite bounds are allowed.
#[derive(Clone, Copy, PartialEq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Clip {
    /// The axis the slab is cut across.
    pub axis: usize,
    /// The first index coordinate kept.
    pub lo: f64,
    /// The first index coordinate past the slab.
    pub hi: f64,
}

impl Clip {
    /// Whether index coordinate `x` along the axis is inside.
    #[inline(always)]
    pub fn holds(&self, x: f64) -> bool {
        x >= self.lo && x < self.hi
    }
}

impl Scene {
    /// A scene with the library's defaults: tent kernel, front view at zoom
    /// 1, 256×256, automatic sheet resolution, **unshaded**, separable
    /// splatting (per-voxel for standard splatting), per-pixel
    /// classification, a 1024-row table, a plane at every slice, no early
    /// termination, every plane warped into the image, black background,
    /// emission–absorption. (The `hisplat` command line starts from other
    /// defaults — shaded, zoom 1.3 — see its `--help`.)
    pub fn new(method: Method, transfer: TransferFunction) -> Self {
        Scene {
            method,
            kernel: Kernel::Tent,
            camera: Camera::default(),
            width: 256,
            height: 256,
            transfer,
            sheet_res: 0,
            shading: None,
            absorption_only: false,
            splat: if matches!(method, Method::Standard { .. }) {
                Splat::PerVoxel
            } else {
                Splat::Separable
            },
            classify: Classify::Pixel,
            preintegration: None,
            lut_len: 1024,
            stride: 1,
            early_termination: 0.0,
            warp: Warp::PerPlane,
            background: [0.0; 3],
            mode: Mode::Emission,
            clip: None,
        }
    }
}
