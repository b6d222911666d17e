//! The scene a render's options describe: the method with its own
//! parameters, the transfer function over the volume's window, the camera,
//! shading and the rest of `Scene` (everything but the volume).

use hisplat_core::{
    Classify, Levels, Method, Mode, Scene, Shading, Splat, TransferFunction, Volume, Warp,
};

use super::args::{
    parse_list, parse_size, ClassifyArg, MethodArg, ModeArg, OnOff, Preintegration, RenderArgs,
    SplatArg, WarpArg,
};
use crate::error::{Error, Result};
use crate::scene::{parse_kernel, RIPPLES_TF};
use crate::transfer::{colour_map, Spec};
use crate::wavelets::{self, LevelCount};

/// The scene the render options describe (everything but the volume).
pub(crate) fn scene_of(a: &RenderArgs) -> Result<Scene> {
    scene_with(a, tf_of(a, None)?)
}

/// The transfer function of --tf (or --tf-points) and --colormap, over the
/// window `data.1` (data units) of volume `data.0`; without a volume the
/// data are taken as densities (the phantom's), and `--tf auto` is refused.
pub(crate) fn tf_of(
    a: &RenderArgs,
    data: Option<(&Volume, (f64, f64))>,
) -> Result<TransferFunction> {
    // What was asked for; without --tf or --tf-points a file gets the
    // function fitted to its histogram, the phantom its iso-surface band.
    let named = match (&a.tf, &a.tf_points) {
        (Some(t), _) => Some(t.as_str()),
        (None, None) if a.band.is_some() => Some("diverging"),
        (None, None) if a.input.is_some() && data.is_some() => Some("auto"),
        _ => None,
    };
    let spec = match (named, data) {
        (Some("auto"), Some((vol, _))) => Spec::auto(vol),
        (Some("auto"), None) => {
            return Err(Error::usage(
                "--tf auto fits the volume's histogram: it needs a volume",
            ))
        }
        (Some(spec), _) => Spec::parse(spec)?,
        (None, _) => Spec::parse(a.tf_points.as_deref().unwrap_or(RIPPLES_TF))?,
    };
    let map = a.colormap.as_deref().map(colour_map).transpose()?;
    spec.resolve(data.map_or((0.0, 1.0), |d| d.1), map)
}

/// The scene the render options describe with transfer function `tf`.
pub(crate) fn scene_with(a: &RenderArgs, tf: TransferFunction) -> Result<Scene> {
    let (width, height) = parse_size(&a.size)?;
    let mut scene = Scene::new(method_of(a)?, tf);
    let bg = parse_list::<f32>(&a.background, 3, "--background")?;
    scene.background = [bg[0], bg[1], bg[2]];
    scene.kernel = parse_kernel(a.kernel.as_deref().unwrap_or("tent"))?;
    scene.camera = super::view::camera_of(a)?;
    scene.width = width;
    scene.height = height;
    scene.sheet_res = a.sheet_res;
    scene.shading = (a.shading == OnOff::On).then(|| Shading {
        offset: a.gradient_offset,
        ..Shading::default()
    });
    scene.absorption_only = a.absorption_only;
    scene.splat = match a.splat {
        SplatArg::Auto => scene.splat,
        SplatArg::PerVoxel => Splat::PerVoxel,
        SplatArg::Separable => Splat::Separable,
    };
    scene.classify = match a.classify {
        ClassifyArg::Pixel => Classify::Pixel,
        ClassifyArg::Sheet => Classify::Sheet,
    };
    scene.lut_len = a.lut_len;
    scene.stride = a.stride;
    scene.early_termination = a.early_termination;
    scene.warp = match a.warp {
        WarpArg::PerPlane => Warp::PerPlane,
        WarpArg::Once => Warp::Once,
    };
    scene.mode = match a.mode {
        ModeArg::Ea => Mode::Emission,
        ModeArg::Mip => Mode::Maximum,
        ModeArg::Minip => Mode::Minimum,
    };
    scene.preintegration = match a.preintegration {
        Preintegration::Side(0) => None,
        Preintegration::Side(n) => Some(n),
        Preintegration::Auto => auto_preintegration(&scene, a.distributed),
    };
    // Rendered at --render-size when given (magnified to --size on output).
    match &a.render_size {
        Some(size) => Ok(crate::scene::rendered_at(&scene, parse_size(size)?)),
        None => Ok(scene),
    }
}

/// The table side `--preintegration auto` gives (64: the error of 128 to
/// 1 %, on the MNI head, at a quarter of the table).
pub(crate) const AUTO_SIDE: u32 = 64;

/// `--preintegration auto`: segments where one sample per slab misses
/// most — a transfer function that is a band, transparent above its
/// visible densities as below, whose layers a slab can step over (MNI grey
/// matter, `fast`: error 1.55 -> 0.40) — in the scenes segments serve:
/// unshaded (a segment is shaded with one gradient, which blurs
/// highlights), emission–absorption, `fast`, `complete` or `intermediate`
/// with per-pixel classification, not distributed (a segment would
/// start in another rank's slab).
fn auto_preintegration(s: &Scene, distributed: bool) -> Option<u32> {
    let points = s.transfer.points();
    let band =
        points.last().is_some_and(|p| p.alpha == 0.0) && points.iter().any(|p| p.alpha > 0.0);
    let serves = matches!(
        s.method,
        Method::Fast | Method::Complete | Method::Intermediate { .. }
    ) && s.classify == Classify::Pixel
        && s.shading.is_none()
        && s.mode == Mode::Emission
        && !distributed;
    (band && serves).then_some(AUTO_SIDE)
}

/// The method `--method` names, with the parameters only it reads (for
/// wavelet splatting the levels of `--wavelet` and `--levels`, which a
/// `.hwv` input replaces by its own).
pub(crate) fn method_of(a: &RenderArgs) -> Result<Method> {
    Ok(match a.method {
        MethodArg::Raycast => Method::Raycast { step: a.step },
        MethodArg::Standard => Method::Standard {
            footprint_res: a.footprint_res,
        },
        MethodArg::Fast => Method::Fast,
        MethodArg::Complete => Method::Complete,
        MethodArg::Intermediate => Method::Intermediate { slices: a.slices },
        MethodArg::Wavelet => Method::Wavelet(Levels {
            wavelet: wavelets::parse_wavelet(&a.wavelet)?,
            // `auto` is resolved on the volume; the compressed volume's own
            // levels replace these (`Job::new`).
            levels: match a.levels {
                LevelCount::Exactly(n) => n,
                LevelCount::Auto => 1,
            },
            lod_drop: a.lod_drop,
            band: a.band,
            // Resolved on the coefficients (`Job::new`).
            band_window: [0.0, 1.0],
        }),
    })
}

/// `--band-window LO,HI` (finite, LO < HI), if given.
pub(crate) fn band_window_of(a: &RenderArgs) -> Result<Option<[f32; 2]>> {
    let Some(text) = &a.band_window else {
        return Ok(None);
    };
    let v = parse_list::<f32>(text, 2, "--band-window")?;
    if !(v[0].is_finite() && v[1].is_finite() && v[0] < v[1]) {
        return Err(Error::usage(format!(
            "--band-window {text}: needs finite LO < HI"
        )));
    }
    Ok(Some([v[0], v[1]]))
}

#[cfg(test)]
mod tests {
    use super::AUTO_SIDE;
    use crate::cli::json::scene_from_json;

    /// `--preintegration auto` pre-integrates unshaded bands only, and a
    /// side given (0 too) is kept.
    #[test]
    fn auto_preintegration_takes_unshaded_bands() {
        let band = "0,0,0,0,0;0.4,1,1,1,0.5;0.6,0,0,0,0;1,0,0,0,0";
        let ramp = "0,0,0,0,0;0.4,0,0,0,0;1,1,1,1,0.8";
        let side = |extra: &str| {
            let json = format!(r#"{{"phantom": "ripples:16", {extra}}}"#);
            scene_from_json(&json).unwrap().preintegration
        };
        let with = |tf: &str, rest: &str| side(&format!(r#""tf-points": "{tf}", {rest}"#));
        assert_eq!(with(band, r#""shading": "off""#), Some(AUTO_SIDE));
        assert_eq!(
            with(band, r#""shading": "off", "method": "complete""#),
            Some(AUTO_SIDE)
        );
        assert_eq!(with(band, r#""shading": "on""#), None);
        assert_eq!(with(ramp, r#""shading": "off""#), None);
        assert_eq!(with(band, r#""shading": "off", "classify": "sheet""#), None);
        assert_eq!(with(band, r#""shading": "off", "method": "raycast""#), None);
        assert_eq!(with(band, r#""shading": "off", "mode": "mip""#), None);
        assert_eq!(
            with(band, r#""shading": "off", "preintegration": "0""#),
            None
        );
        assert_eq!(
            with(ramp, r#""shading": "on", "preintegration": "32""#),
            Some(32)
        );
    }
}
