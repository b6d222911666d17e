//! Scene description on the host: parsing of kernels and transfer functions,
//! and the defaults that give a good picture of the ripples phantom.

use crate::error::{Error, Result};
use hisplat_core::{Camera, Kernel, Method, Scene, Shading, TransferFunction};

/// `scene` rendered at `width × height` for magnification to its own size
/// (`--render-size`): the same view, its pan (in pixels) scaled to the
/// smaller image.
pub fn rendered_at(scene: &Scene, (width, height): (u32, u32)) -> Scene {
    let mut s = scene.clone();
    s.camera.pan[0] *= f64::from(width) / f64::from(scene.width);
    s.camera.pan[1] *= f64::from(height) / f64::from(scene.height);
    (s.width, s.height) = (width, height);
    s
}

/// The default transfer function for the ripples phantom: a surface-like
/// band of opacity around the 0.5 iso-value (alpha 0.9 per unit at 0.5,
/// transparent below 0.42 and above 0.58), so the rippled iso-surface shows
/// as the thesis's Fig 4.13 does. `alpha(0) = 0`, as comparisons require.
pub const RIPPLES_TF: &str =
    "0,0,0,0,0;0.42,0.2,0.3,0.8,0;0.5,1,0.7,0.3,0.9;0.58,0.9,0.9,0.9,0;1,0,0,0,0";

/// The ray-casting step of the reference image (docs/DESIGN.md).
pub const REFERENCE_STEP: f64 = 0.05;
/// The command line's early termination: a pixel stops once less than
/// 2^-10 of its light is left, so no pixel moves by more than 2^-10 of the
/// brightest colour (0.25 grey levels unshaded, 0.33 shaded) — the bound
/// `tests/termination.rs` checks.
pub const DEFAULT_EARLY_TERMINATION: f32 = 1.0 / 1024.0;
/// Transfer-function rows of the reference image: fine enough that the
/// table is not what limits its accuracy.
pub const REFERENCE_LUT_LEN: u32 = 1 << 16;

/// The ripples scene the CLI renders by default: surface-like transfer
/// function, shaded, `az 20°, el 35°`, zoom 1.3.
pub fn ripples_scene(method: Method, width: u32, height: u32) -> Scene {
    let mut s = Scene::new(
        method,
        parse_tf(RIPPLES_TF).expect("built-in transfer function"),
    );
    s.width = width;
    s.height = height;
    s.camera = Camera {
        azimuth: 20.0,
        elevation: 35.0,
        zoom: 1.3,
        pan: [0.0; 2],
        roll: 0.0,
    };
    s.shading = Some(Shading::default());
    s
}

/// The reference for `scene`: ray casting in f64 (the caller picks the
/// numeric type) with step 0.05 and the same kernel, camera, transfer
/// function, shading and boundary.
pub fn reference_of(scene: &Scene) -> Scene {
    let mut r = scene.clone();
    r.method = Method::Raycast {
        step: REFERENCE_STEP,
    };
    r.lut_len = REFERENCE_LUT_LEN;
    r.stride = 1;
    r.early_termination = 0.0;
    r.splat = hisplat_core::Splat::PerVoxel;
    r
}

/// A smooth surface-like transfer function for accuracy comparisons: a wide
/// band of opacity (0.3–0.7, peak alpha 0.25 per unit at 0.5).
pub const SMOOTH_SURFACE_TF: &str =
    "0,0,0,0,0;0.3,0.2,0.3,0.8,0;0.5,1,0.7,0.3,0.25;0.7,0.9,0.9,0.9,0;1,0,0,0,0";

pub use crate::transfer::{parse_tf, PRESETS};

/// A transfer function from a preset name, a file or the `d,r,g,b,a;…`
/// form ([`crate::transfer::Spec::parse`]), over normalised density — a
/// preset in data units taken over the window `(0, 1)`.
pub fn load_tf(spec: &str) -> Result<TransferFunction> {
    crate::transfer::Spec::parse(spec)?.resolve((0.0, 1.0), None)
}

/// Parses a kernel name: `box|tent|quadratic|cubic|catmull-rom|gaussian`
/// (`gaussian:RADIUS:SIGMA` sets the parameters).
pub fn parse_kernel(s: &str) -> Result<Kernel> {
    let k = match s {
        "box" => Kernel::Box,
        "tent" => Kernel::Tent,
        "quadratic" => Kernel::Quadratic,
        "cubic" => Kernel::Cubic,
        "catmull-rom" => Kernel::CatmullRom,
        "gaussian" => Kernel::GAUSSIAN,
        _ => {
            let parts: Vec<&str> = s.split(':').collect();
            match parts.as_slice() {
                ["gaussian", r, sg] => Kernel::Gaussian {
                    radius: r
                        .parse()
                        .map_err(|_| Error::usage(format!("gaussian radius `{r}`")))?,
                    sigma: sg
                        .parse()
                        .map_err(|_| Error::usage(format!("gaussian sigma `{sg}`")))?,
                },
                _ => {
                    return Err(Error::usage(format!(
                        "unknown kernel `{s}` (box, tent, quadratic, cubic, gaussian[:R:SIGMA], catmull-rom)"
                    )))
                }
            }
        }
    };
    k.validate()?;
    Ok(k)
}

/// The name of a kernel as [`parse_kernel`] reads it.
pub fn kernel_name(k: Kernel) -> String {
    match k {
        Kernel::Box => "box".into(),
        Kernel::Tent => "tent".into(),
        Kernel::Quadratic => "quadratic".into(),
        Kernel::Cubic => "cubic".into(),
        Kernel::CatmullRom => "catmull-rom".into(),
        Kernel::Gaussian { radius, sigma } => format!("gaussian:{radius}:{sigma}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_and_json_files_load() {
        for (name, _, _, _) in PRESETS {
            assert!(load_tf(name).is_ok(), "{name}");
        }
        let dir = std::env::temp_dir().join(format!("hisplat-tf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("tf.json");
        std::fs::write(&p, r#"[[0,0,0,0,0], {"d":1,"r":1,"g":0.5,"b":0,"a":0.8}]"#).unwrap();
        let tf = load_tf(p.to_str().unwrap()).unwrap();
        assert_eq!(tf.points().len(), 2);
        assert_eq!(tf.points()[1].rgb, [1.0, 0.5, 0.0]);
        std::fs::write(&p, r#"[[0,0,0,0]]"#).unwrap();
        assert!(load_tf(p.to_str().unwrap())
            .unwrap_err()
            .to_string()
            .contains("point 1"));
        std::fs::write(&p, r#"[[0.5,0,0,0,0],[0.2,0,0,0,0]]"#).unwrap();
        let e = load_tf(p.to_str().unwrap()).unwrap_err().to_string();
        assert!(e.contains("point 2") && e.contains("ascending"), "{e}");
        // The inline form names the point and the rule too.
        let e = parse_tf("0,0,0,0,0;0.5,1,2,1,0.5").unwrap_err().to_string();
        assert!(e.contains("point 2") && e.contains("colour"), "{e}");
        assert!(load_tf("ct-bones")
            .unwrap_err()
            .to_string()
            .contains("presets"));
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn parses_and_rejects() {
        assert_eq!(parse_tf(RIPPLES_TF).unwrap().points().len(), 5);
        assert!(parse_tf("0,0,0,0").is_err());
        assert!(parse_tf("0,0,0,0,x").is_err());
        assert!(parse_tf("0.5,0,0,0,0;0.2,0,0,0,0").is_err());
        for k in [
            "box",
            "tent",
            "quadratic",
            "cubic",
            "catmull-rom",
            "gaussian",
            "gaussian:3:1",
        ] {
            assert_eq!(
                kernel_name(parse_kernel(k).unwrap()),
                if k == "gaussian" { "gaussian:2:0.6" } else { k }
            );
        }
        assert!(parse_kernel("gaussian:0:1").is_err());
        assert!(parse_kernel("lanczos").is_err());
    }
}
