//! Errors: small `Copy` enums that say what was wrong and, for buffers, how
//! much was needed.

use core::fmt;

/// Which caller-provided buffer an error is about.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Buffer {
    /// The volume's sample slice.
    Samples,
    /// The frame's shared tables (transfer-function table, footprints).
    Tables,
    /// A tile's working memory (sheets, accumulators, scratch).
    Work,
}

/// Everything that can go wrong in the core. No input makes the core panic;
/// it answers with one of these instead.
#[derive(Clone, Copy, PartialEq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Error {
    /// A borrowed buffer is shorter than the plan needs.
    BufferTooSmall {
        /// Which buffer.
        buffer: Buffer,
        /// Elements needed.
        needed: usize,
        /// Elements given.
        got: usize,
    },
    /// A volume, image or tile dimension is zero.
    ZeroSize,
    /// Sizes whose product (or a derived buffer length) overflows `usize`.
    TooLarge,
    /// A spacing, zoom, step, angle or kernel parameter is not finite or out
    /// of its range; the name says which.
    BadParameter(&'static str),
    /// Transfer-function control points: empty, more than the capacity, not
    /// ascending in density, or outside `[0, 1]`.
    BadTransferFunction,
    /// A tile that is empty or reaches outside the image.
    BadTile,
    /// A byte image (e.g. a compressed volume) that is malformed; the text
    /// says what is wrong.
    BadFormat(&'static str),
    /// A method that does not support the requested option (e.g. the
    /// separable path with a non-separable footprint).
    Unsupported(&'static str),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::BufferTooSmall {
                buffer,
                needed,
                got,
            } => write!(
                f,
                "{buffer:?} buffer too small: {needed} elements needed, {got} given"
            ),
            Error::ZeroSize => f.write_str("a dimension is zero"),
            Error::TooLarge => f.write_str("sizes overflow the address space"),
            Error::BadParameter(p) => write!(f, "parameter `{p}` is not finite or out of range"),
            Error::BadTransferFunction => f.write_str(
                "transfer function: need 1..=16 control points, densities ascending in [0, 1], \
                 colours and alpha in [0, 1]",
            ),
            Error::BadTile => f.write_str("tile is empty or outside the image"),
            Error::BadFormat(what) => write!(f, "malformed data: {what}"),
            Error::Unsupported(what) => write!(f, "unsupported: {what}"),
        }
    }
}

impl core::error::Error for Error {}

/// Checks that `got >= needed`.
pub(crate) fn check_len(buffer: Buffer, needed: usize, got: usize) -> Result<(), Error> {
    if got < needed {
        Err(Error::BufferTooSmall {
            buffer,
            needed,
            got,
        })
    } else {
        Ok(())
    }
}

/// Samples in a volume of `dims`: [`Error::ZeroSize`] for an empty
/// dimension, [`Error::TooLarge`] when the product overflows.
pub(crate) fn sample_count(dims: [usize; 3]) -> Result<usize, Error> {
    if dims.contains(&0) {
        return Err(Error::ZeroSize);
    }
    dims[0]
        .checked_mul(dims[1])
        .and_then(|v| v.checked_mul(dims[2]))
        .ok_or(Error::TooLarge)
}
