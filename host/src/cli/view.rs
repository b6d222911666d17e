//! The view: named views in patient space, `--up` and `--roll`, and the
//! camera they make with `--azimuth`, `--elevation`, `--zoom` and `--pan`.

use clap::ValueEnum;
use hisplat_core::Camera;

use super::args::{parse_list, RenderArgs};
use crate::error::{Error, Result};

/// Where the viewer stands, in patient space (RAS: x right, y anterior,
/// z superior): superior up for the four side views, anterior up from
/// above and below.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum View {
    Left,
    Right,
    Anterior,
    Posterior,
    Superior,
    Inferior,
}

impl View {
    /// Towards the viewer, and up.
    fn eye_up(self) -> ([f64; 3], [f64; 3]) {
        let s = [0.0, 0.0, 1.0];
        let a = [0.0, 1.0, 0.0];
        match self {
            View::Left => ([-1.0, 0.0, 0.0], s),
            View::Right => ([1.0, 0.0, 0.0], s),
            View::Anterior => (a, s),
            View::Posterior => ([0.0, -1.0, 0.0], s),
            View::Superior => (s, a),
            View::Inferior => ([0.0, 0.0, -1.0], a),
        }
    }
}

/// The camera of --view or --azimuth/--elevation, --up, --roll, --zoom
/// and --pan.
pub(crate) fn camera_of(a: &RenderArgs) -> Result<Camera> {
    let pan = parse_list::<f64>(&a.pan, 2, "--pan")?;
    let (eye, view_up) = match a.view {
        Some(v) => {
            let (e, u) = v.eye_up();
            (Some(e), Some(u))
        }
        None => (None, None),
    };
    let up = match &a.up {
        Some(s) => {
            let v = parse_list::<f64>(s, 3, "--up")?;
            Some([v[0], v[1], v[2]])
        }
        None => view_up,
    };
    let (azimuth, elevation) = match eye {
        Some(e) => (
            e[0].atan2(e[2]).to_degrees(),
            e[1].clamp(-1.0, 1.0).asin().to_degrees(),
        ),
        None => (a.azimuth, a.elevation),
    };
    let mut cam = Camera {
        azimuth,
        elevation,
        zoom: a.zoom,
        pan: [pan[0], pan[1]],
        roll: 0.0,
    };
    if let Some(u) = up {
        let b = cam.basis()?;
        let dot = |p: [f64; 3], q: [f64; 3]| p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
        let (r, v) = (dot(u, b.right), dot(u, b.up));
        if !u.iter().all(|x| x.is_finite()) || r.hypot(v) <= 1e-9 * dot(u, u).sqrt() {
            return Err(Error::usage(format!(
                "--up {u:?}: needs a finite direction not along the view"
            )));
        }
        // Exactly 0 when up is already up: the basis stays bit-identical.
        cam.roll = r.atan2(v).to_degrees();
    }
    cam.roll += a.roll;
    Ok(cam)
}
