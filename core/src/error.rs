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
    /// A volume's brick summary ([`crate::Bricks`]).
    Bricks,
    /// A volume's density table ([`crate::Volume::with_densities`]).
    Densities,
    /// An 8-bit image being magnified ([`crate::magnify`]).
    Image,
}

/// A parameter that has a range (see [`Error::OutOfRange`]).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Parameter {
    /// A volume's spacing.
    Spacing,
    /// The camera's zoom (or the pixel size it gives).
    Zoom,
    /// The camera's azimuth.
    Azimuth,
    /// The camera's elevation.
    Elevation,
    /// The camera's pan.
    Pan,
    /// Camera roll.
    Roll,
    /// Ray casting's step.
    Step,
    /// Intermediate planes per slice.
    Slices,
    /// Slices per plane.
    Stride,
    /// Sheet samples per voxel.
    SheetRes,
    /// Rows of the transfer-function table.
    LutLen,
    /// Standard splatting's footprint-table resolution.
    FootprintRes,
    /// The early-termination threshold.
    EarlyTermination,
    /// The background colour.
    Background,
    /// The shading weights and exponent.
    Shading,
    /// The gradient offset.
    ShadingOffset,
    /// The pre-integration table's side.
    Preintegration,
    /// A truncated Gaussian kernel's radius.
    KernelRadius,
    /// A truncated Gaussian kernel's sigma.
    KernelSigma,
    /// A float volume's density window.
    Window,
    /// A volume's storage order ([`crate::Volume::reordered`]).
    Order,
    /// A compression threshold.
    Threshold,
    /// A fraction of coefficients to keep.
    Fraction,
    /// Wavelet decomposition levels.
    WaveletLevels,
    /// Finest levels left out (level of detail).
    LodDrop,
    /// The detail band rendered alone.
    Band,
    /// Warping once (needs the core's `warp-once` feature).
    Warp,
    /// An intensity projection (needs the `projection` feature).
    Mode,
    /// A clip to a slab of the medium (needs the `clip` feature).
    Clip,
}

impl Parameter {
    /// The rule the value broke.
    pub fn rule(&self) -> &'static str {
        match self {
            Parameter::Spacing => "spacing: every component must be finite and positive",
            Parameter::Warp => "warp once needs the core built with its warp-once feature",
            Parameter::Mode => "an intensity projection needs ray casting or a high-resolution method, one warp per plane, colour, no pre-integration, and the core's projection feature",
            Parameter::Clip => "clip: axis 0, 1 or 2, bounds not NaN, no pre-integration, and the core's clip feature",
            Parameter::Zoom => "zoom must be finite and positive (and give a finite pixel size)",
            Parameter::Azimuth => "azimuth must be finite",
            Parameter::Elevation => "elevation must be finite, within -90..=90 degrees",
            Parameter::Pan => "pan must be finite, at most 10^6 pixels",
            Parameter::Roll => "roll must be finite, at most 10^6 degrees",
            Parameter::Step => {
                "ray-casting step must be finite and positive, at most 2^24 samples per ray"
            }
            Parameter::Slices => "intermediate planes per slice must be 1..=64",
            Parameter::Stride => "slices per plane must be 1..=8",
            Parameter::SheetRes => "sheet resolution must be 0 (automatic) ..= 64",
            Parameter::LutLen => "transfer-function table rows must be 2..=2^20",
            Parameter::FootprintRes => "footprint resolution must be 1..=256",
            Parameter::EarlyTermination => "early termination must be in [0, 1)",
            Parameter::Background => "background channels must be in [0, 1]",
            Parameter::Shading => {
                "shading weights must be finite in [0, 4], shininess at most 1024"
            }
            Parameter::ShadingOffset => "gradient offset must be finite, in (0, 8] voxels",
            Parameter::Preintegration => "pre-integration table side must be 2..=1024",
            Parameter::KernelRadius => "Gaussian radius must be in (0, 8]",
            Parameter::KernelSigma => "Gaussian sigma must be finite and positive",
            Parameter::Window => "window needs finite LO < HI",
            Parameter::Order => {
                "a storage order must name each axis once (0 = x, 1 = y, 2 = z)"
            }
            Parameter::Threshold => "threshold must be zero or positive",
            Parameter::Fraction => "fraction kept must be in [0, 1]",
            Parameter::WaveletLevels => {
                "wavelet levels must be 1..=16, and 2^levels must divide every dimension"
            }
            Parameter::LodDrop => "levels left out (lod_drop) must not exceed the levels",
            Parameter::Band => {
                "band must be a kept detail level: 0 (coarsest) .. levels - lod_drop - 1"
            }
        }
    }
}

/// The rule a transfer function breaks (see [`Error::BadTransferFunction`]).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum TfRule {
    /// 1 to 16 control points.
    Count,
    /// Densities in `[0, 1]`.
    Density,
    /// Densities ascending (equal ones make a step).
    Ascending,
    /// Colour channels in `[0, 1]`.
    Colour,
    /// Opacity in `[0, 1]`.
    Alpha,
}

impl TfRule {
    /// The rule, in words.
    pub fn text(&self) -> &'static str {
        match self {
            TfRule::Count => "needs 1 to 16 control points",
            TfRule::Density => "its density must be in [0, 1]",
            TfRule::Ascending => {
                "its density is below the previous point's (densities must be ascending)"
            }
            TfRule::Colour => "its colour channels must be in [0, 1]",
            TfRule::Alpha => "its alpha must be in [0, 1]",
        }
    }
}

/// What does not fit (see [`Error::Mismatch`]).
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Mismatch {
    /// The volume's dimensions or spacing are not the plan's.
    VolumeAndPlan,
    /// A wavelet plan renders coefficients, not samples.
    WaveletNeedsCoefficients,
    /// A closed-form field is rendered by ray casting only.
    FieldNeedsRaycast,
    /// The coefficients' dimensions, family or levels are not the plan's.
    CoefficientsAndPlan,
    /// The brick summary was built for a volume of other dimensions.
    BricksAndVolume,
    /// The density table is not the volume's (another window or type).
    DensitiesAndVolume,
    /// The coefficients' sorted order or coarse grid was made from other
    /// bytes.
    OrderAndCoefficients,
    /// A reordered copy's samples are not the volume's type or count.
    CopyAndVolume,
}

impl Mismatch {
    /// What does not fit, in words.
    pub fn what(&self) -> &'static str {
        match self {
            Mismatch::VolumeAndPlan => "the volume's dimensions or spacing are not the plan's",
            Mismatch::BricksAndVolume => "the brick summary was built for another volume",
            Mismatch::DensitiesAndVolume => "the density table was filled for another volume",
            Mismatch::CopyAndVolume => "a reordered copy holds other samples than the volume",
            Mismatch::OrderAndCoefficients => {
                "the sorted order or coarse grid was made from other coefficients"
            }
            Mismatch::WaveletNeedsCoefficients => {
                "a wavelet plan renders coefficients (Frame::wavelet), not samples"
            }
            Mismatch::FieldNeedsRaycast => "a closed-form field is rendered by ray casting only",
            Mismatch::CoefficientsAndPlan => {
                "the coefficients' dimensions, family or levels are not the wavelet plan's"
            }
        }
    }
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
    /// A parameter is not finite or outside its range; the variant says
    /// which, and its text the rule.
    OutOfRange(Parameter),
    /// An input does not fit the plan or the method it is handed to.
    Mismatch(Mismatch),
    /// Transfer-function control points that break a rule: which point
    /// (counting from 1; 0 for the list as a whole) and which rule.
    BadTransferFunction {
        /// The offending point, from 1 (0: the number of points).
        point: usize,
        /// The rule it breaks.
        rule: TfRule,
    },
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
            Error::OutOfRange(p) => f.write_str(p.rule()),
            Error::Mismatch(m) => f.write_str(m.what()),
            Error::BadTransferFunction { point: 0, rule } => {
                write!(f, "transfer function: {}", rule.text())
            }
            Error::BadTransferFunction { point, rule } => {
                write!(f, "transfer function point {point}: {}", rule.text())
            }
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
