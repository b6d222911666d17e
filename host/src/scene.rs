//! Scene description on the host: parsing of kernels and transfer functions,
//! and the defaults that give a good picture of the ripples phantom.

use hisplat_core::{Camera, ControlPoint, Kernel, Method, Scene, Shading, TransferFunction};

/// The default transfer function for the ripples phantom: a surface-like
/// band of opacity around the 0.5 iso-value (alpha 0.9 per unit at 0.5,
/// transparent below 0.42 and above 0.58), so the rippled iso-surface shows
/// as the thesis's Fig 4.13 does. `alpha(0) = 0`, as comparisons require.
pub const RIPPLES_TF: &str =
    "0,0,0,0,0;0.42,0.2,0.3,0.8,0;0.5,1,0.7,0.3,0.9;0.58,0.9,0.9,0.9,0;1,0,0,0,0";

/// The ray-casting step of the reference image (DESIGN.md §7).
pub const REFERENCE_STEP: f64 = 0.05;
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
    };
    s.shading = Some(Shading::default());
    s
}

/// The reference for `scene`: ray casting in f64 (the caller picks the
/// numeric type) with step 0.05 and the same kernel, camera, transfer
/// function, shading and boundary.
pub fn reference_of(scene: &Scene) -> Scene {
    let mut r = scene.clone();
    r.method = Method::Raycast;
    r.step = REFERENCE_STEP;
    r.lut_len = REFERENCE_LUT_LEN;
    r.early_termination = 0.0;
    r.splat = hisplat_core::Splat::PerVoxel;
    r
}

/// A smooth surface-like transfer function for accuracy comparisons: a wide
/// band of opacity (0.3–0.7, peak alpha 0.25 per unit at 0.5).
pub const SMOOTH_SURFACE_TF: &str =
    "0,0,0,0,0;0.3,0.2,0.3,0.8,0;0.5,1,0.7,0.3,0.25;0.7,0.9,0.9,0.9,0;1,0,0,0,0";

/// Parses `d,r,g,b,a;d,r,g,b,a;…`.
pub fn parse_tf(s: &str) -> Result<TransferFunction, String> {
    let mut pts = Vec::new();
    for (i, p) in s.split(';').filter(|p| !p.trim().is_empty()).enumerate() {
        let v: Vec<f32> = p
            .split(',')
            .map(|x| x.trim().parse::<f32>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("transfer-function point {}: `{p}`: {e}", i + 1))?;
        if v.len() != 5 {
            return Err(format!(
                "transfer-function point {} `{p}` has {} values; expected d,r,g,b,a",
                i + 1,
                v.len()
            ));
        }
        pts.push(ControlPoint {
            density: v[0],
            rgb: [v[1], v[2], v[3]],
            alpha: v[4],
        });
    }
    TransferFunction::new(&pts).map_err(|e| e.to_string())
}

/// Parses a kernel name: `box|tent|quadratic|cubic|catmull-rom|gaussian`
/// (`gaussian:RADIUS:SIGMA` sets the parameters).
pub fn parse_kernel(s: &str) -> Result<Kernel, String> {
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
                    radius: r.parse().map_err(|_| format!("gaussian radius `{r}`"))?,
                    sigma: sg.parse().map_err(|_| format!("gaussian sigma `{sg}`"))?,
                },
                _ => {
                    return Err(format!(
                        "unknown kernel `{s}` (box, tent, quadratic, cubic, gaussian[:R:SIGMA], catmull-rom)"
                    ))
                }
            }
        }
    };
    k.validate().map_err(|e| e.to_string())?;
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
