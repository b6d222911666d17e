//! The scene's parameters checked against their ranges, before any
//! decision is taken on them.

use super::{MAX_IMAGE_SIDE, MAX_RES, MAX_STRIDE};
use crate::error::{Error, Parameter};
use crate::scene::{Classify, Method, Mode, Scene, Splat, Warp};
use crate::wavelet::{check_levels, Levels, Shape};

/// The scene as planned: every parameter in range, and absorption-only
/// scenes without shading (nothing to shade without colour, so no gradient
/// sheets either).
pub(super) fn scene(s: &Scene, dims: [usize; 3], spacing: [f64; 3]) -> Result<Scene, Error> {
    if s.width == 0 || s.height == 0 || dims.contains(&0) {
        return Err(Error::ZeroSize);
    }
    if s.width > MAX_IMAGE_SIDE || s.height > MAX_IMAGE_SIDE || dims.iter().any(|&d| d > 1 << 24) {
        return Err(Error::TooLarge);
    }
    if spacing.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(Error::OutOfRange(Parameter::Spacing));
    }
    s.kernel.validate()?;
    if s.sheet_res > MAX_RES {
        return Err(Error::OutOfRange(Parameter::SheetRes));
    }
    if let Method::Intermediate { slices } = s.method {
        if slices == 0 || slices > MAX_RES {
            return Err(Error::OutOfRange(Parameter::Slices));
        }
    }
    if !(1..=MAX_STRIDE).contains(&s.stride) {
        return Err(Error::OutOfRange(Parameter::Stride));
    }
    if s.stride > 1 && !matches!(s.method, Method::Fast | Method::Complete) {
        return Err(Error::Unsupported(
            "a plane stride needs the fast or complete method",
        ));
    }
    if !(2..=1 << 20).contains(&s.lut_len) {
        return Err(Error::OutOfRange(Parameter::LutLen));
    }
    if let Method::Standard { footprint_res } = s.method {
        if !(1..=256).contains(&footprint_res) {
            return Err(Error::OutOfRange(Parameter::FootprintRes));
        }
    }
    if s.warp == Warp::Once && !cfg!(feature = "warp-once") {
        return Err(Error::OutOfRange(Parameter::Warp));
    }
    if s.mode != Mode::Emission
        && (!cfg!(feature = "projection")
            || matches!(s.method, Method::Standard { .. })
            || s.warp == Warp::Once
            || s.preintegration.is_some()
            || s.absorption_only)
    {
        return Err(Error::OutOfRange(Parameter::Mode));
    }
    if let Some(c) = s.clip {
        if !cfg!(feature = "clip")
            || c.axis > 2
            || c.lo.is_nan()
            || c.hi.is_nan()
            || s.preintegration.is_some()
        {
            // (A pre-integrated segment starts at the previous plane's
            // sample, which the clip may have left to another slab.)
            return Err(Error::OutOfRange(Parameter::Clip));
        }
    }
    if !(s.early_termination >= 0.0 && s.early_termination < 1.0) {
        return Err(Error::OutOfRange(Parameter::EarlyTermination));
    }
    if s.background.iter().any(|c| !(0.0..=1.0).contains(c)) {
        return Err(Error::OutOfRange(Parameter::Background));
    }
    if let Some(sh) = s.shading {
        let w = [sh.ambient, sh.diffuse, sh.specular];
        if w.iter().any(|v| !(v.is_finite() && *v >= 0.0 && *v <= 4.0)) || sh.shininess > 1024 {
            return Err(Error::OutOfRange(Parameter::Shading));
        }
        if !(sh.offset.is_finite() && sh.offset > 0.0 && sh.offset <= 8.0) {
            return Err(Error::OutOfRange(Parameter::ShadingOffset));
        }
    }
    let mut scene = s.clone();
    if scene.absorption_only {
        scene.shading = None;
    }
    if let Some(side) = scene.preintegration {
        if !(2..=1024).contains(&side) {
            return Err(Error::OutOfRange(Parameter::Preintegration));
        }
        if !scene.method.sheets() || scene.classify != Classify::Pixel {
            return Err(Error::Unsupported(
                "pre-integration needs a high-resolution method with per-pixel classification",
            ));
        }
    }
    if matches!(scene.method, Method::Standard { .. }) && scene.splat == Splat::Separable {
        return Err(Error::Unsupported(
            "standard splatting's view-dependent footprint is not separable",
        ));
    }
    Ok(scene)
}

/// The level structure of a wavelet scene's volume, once its levels fit
/// the volume and the level of detail and band exist.
pub(super) fn levels(
    lv: &Levels,
    dims: [usize; 3],
    splat: Splat,
    k: u32,
    half_width: usize,
) -> Result<Shape, Error> {
    // The box is `dims`; the coefficients cover it padded.
    let dims = match crate::wavelet::padded(dims, lv.levels) {
        Some(p) if lv.levels >= 1 && (lv.levels as usize) <= crate::wavelet::MAX_LEVELS => p,
        _ => return Err(Error::OutOfRange(Parameter::WaveletLevels)),
    };
    check_levels(dims, lv.levels)?;
    let kept = lv.levels.saturating_sub(lv.lod_drop);
    if lv.lod_drop > lv.levels {
        return Err(Error::OutOfRange(Parameter::LodDrop));
    }
    if lv.band.is_some_and(|b| b >= kept) {
        return Err(Error::OutOfRange(Parameter::Band));
    }
    let [lo, hi] = lv.band_window;
    if lv.band.is_some() && !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(Error::OutOfRange(Parameter::Window));
    }
    Shape::new(lv, dims, splat == Splat::Separable, k, half_width)
        .ok_or(Error::OutOfRange(Parameter::WaveletLevels))
}
