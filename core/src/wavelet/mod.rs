//! Wavelet volumes as data: periodic transforms (Haar, db2, B-spline
//! m = 2, 3, 4; 1D and the 3D Mallat decomposition), thresholding and its
//! bounds ([`compress`]), the in-place byte format ([`sparse`]), its coefficients sorted for
//! planes across x or y ([`order`]), its coarse levels synthesised once
//! ([`coarse`]) and the
//! level structure the plan and the reconstruction read (thesis ch 5).
//!
//! Enters: samples or coefficients in the caller's buffers, or bytes.
//! Leaves: coefficients, their compressed bytes, and [`Levels`] (which
//! levels a render keeps). Wavelet *splatting* is the reconstruction
//! stage's (`reconstruct::synthesis`, `reconstruct::octree`).

pub mod coarse;
pub mod compress;
mod levels;
pub mod order;
pub mod sparse;
mod transform;

pub use levels::{padded, Levels};
pub(crate) use levels::{Shape, MAX_FILTER, PHI, PSI};
pub use transform::*;

pub(crate) use compress::MAX_LEVELS;
pub(crate) use sparse::check_levels;
