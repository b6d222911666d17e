//! What a frame renders: a view of the caller's samples ([`Volume`]), a
//! closed-form [`Field`] (ray casting only), or the coefficients of a
//! wavelet volume read in place ([`Sparse`]) — one [`Input`].
//!
//! Enters: the caller's sample slice (u8, u16 or f32), dims, spacing,
//! window and boundary. Leaves: densities in `[0, 1]` in the numeric type,
//! by position or along lines.

mod bricks;
mod field;
mod volume;

pub use bricks::{Bricks, BRICK, REACH};
pub use field::Field;
pub(crate) use volume::Lines;
pub use volume::{Boundary, Samples, Volume};

use crate::wavelet::sparse::Sparse;

/// What a [`crate::Frame`] renders.
// Passed once per frame, never kept in a collection: its size does not
// matter.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug)]
pub enum Input<'a> {
    /// Volume samples (every method but wavelet splatting).
    Samples(Volume<'a>),
    /// A closed-form density field on the plan's box (ray casting only: a
    /// reference not limited by samples).
    Field(&'a dyn Field),
    /// Compressed wavelet coefficients read in place (wavelet splatting).
    Coeffs(Sparse<'a>),
}

impl<'a> From<Volume<'a>> for Input<'a> {
    fn from(v: Volume<'a>) -> Self {
        Input::Samples(v)
    }
}

impl<'a> From<Sparse<'a>> for Input<'a> {
    fn from(c: Sparse<'a>) -> Self {
        Input::Coeffs(c)
    }
}
