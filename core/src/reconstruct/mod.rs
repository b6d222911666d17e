//! Reconstruction: density sheets parallel to the slices, from the
//! volume's samples or from wavelet coefficients, over just the region a
//! tile reads.
//!
//! Enters: the plan, an input (samples or coefficients) and a plane. Leaves:
//! the plane's density sheet (`sheet::Sheet`).
//!
//! - `footprint`: the 1D kernel tables at sheet resolution, the per-plane
//!   slice weights, and standard splatting's 2D view footprint;
//! - `occupancy`: which sheet bricks a plane may show, from the volume's
//!   brick summary and the frame's transfer function (what is skipped);
//! - `sheet`: per-voxel and separable splatting of samples;
//! - `spans`: per line of a sheet region, the cells that may show (what
//!   the walker cuts its rows of pixels to);
//! - `above`: the cells wholly inside a layer above the visible range
//!   (what pre-integrated segments pass over there);
//! - `pyramid`: wavelet levels' footprint tables and slab weights;
//! - `synthesis`, `octree`: the separable and the direct (thesis) paths of
//!   wavelet splatting.

pub(crate) mod above;
pub(crate) mod footprint;
pub(crate) mod occupancy;
pub(crate) mod octree;
pub(crate) mod pyramid;
pub(crate) mod sheet;
pub(crate) mod spans;
pub(crate) mod synthesis;
