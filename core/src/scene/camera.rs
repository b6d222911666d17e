//! The orthographic camera of docs/DESIGN.md.

use crate::error::{Error, Parameter};

/// Azimuth and elevation in degrees, a zoom factor and a pan.
#[derive(Clone, Copy, PartialEq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Camera {
    /// Rotation about +y, degrees.
    pub azimuth: f64,
    /// Elevation towards +y, degrees, in `[-90, 90]`.
    pub elevation: f64,
    /// Magnification; 1 fits the volume's diagonal to the image.
    pub zoom: f64,
    /// Where the volume's centre appears, in pixels from the image's
    /// centre (right, down): a pan of the view.
    pub pan: [f64; 2],
    /// Rotation of the view about the viewing direction, degrees: the
    /// image's up turns towards its right by this angle (the picture
    /// turns the other way).
    pub roll: f64,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            azimuth: 0.0,
            elevation: 0.0,
            zoom: 1.0,
            pan: [0.0; 2],
            roll: 0.0,
        }
    }
}

/// An orthonormal view basis in world coordinates.
#[derive(Clone, Copy, PartialEq, Debug)]
pub struct Basis {
    /// Towards the viewer; rays travel along `-eye`.
    pub eye: [f64; 3],
    /// Image right.
    pub right: [f64; 3],
    /// Image up.
    pub up: [f64; 3],
}

impl Camera {
    /// The view basis: `e = (cos el sin az, sin el, cos el cos az)`,
    /// `r = normalize((0,1,0) × e)` (or `(1,0,0)` looking straight up or
    /// down), `u = e × r`; then, with a roll ρ, `r' = cos ρ r − sin ρ u`
    /// and `u' = sin ρ r + cos ρ u` (a roll of 0 leaves them untouched).
    pub fn basis(&self) -> Result<Basis, Error> {
        if !self.azimuth.is_finite() {
            return Err(Error::OutOfRange(Parameter::Azimuth));
        }
        if !(self.elevation.is_finite() && libm::fabs(self.elevation) <= 90.0) {
            return Err(Error::OutOfRange(Parameter::Elevation));
        }
        if !(self.zoom.is_finite() && self.zoom > 0.0) {
            return Err(Error::OutOfRange(Parameter::Zoom));
        }
        if !(self.roll.is_finite() && libm::fabs(self.roll) <= 1e6) {
            return Err(Error::OutOfRange(Parameter::Roll));
        }
        if !self
            .pan
            .iter()
            .all(|p| p.is_finite() && libm::fabs(*p) <= 1e6)
        {
            return Err(Error::OutOfRange(Parameter::Pan));
        }
        let (az, el) = (self.azimuth.to_radians(), self.elevation.to_radians());
        let (sa, ca) = (libm::sin(az), libm::cos(az));
        let (se, ce) = (libm::sin(el), libm::cos(el));
        let eye = [ce * sa, se, ce * ca];
        // (0,1,0) × e = (e_z, 0, -e_x)
        let (rx, rz) = (eye[2], -eye[0]);
        let norm = libm::sqrt(rx * rx + rz * rz);
        let right = if libm::fabs(self.elevation) == 90.0 || norm < 1e-12 {
            [1.0, 0.0, 0.0]
        } else {
            [rx / norm, 0.0, rz / norm]
        };
        let up = cross(eye, right);
        let mut b = Basis { eye, right, up };
        if self.roll != 0.0 {
            let r = self.roll.to_radians();
            let (s, c) = (libm::sin(r), libm::cos(r));
            for i in 0..3 {
                b.right[i] = right[i] * c - up[i] * s;
                b.up[i] = right[i] * s + up[i] * c;
            }
        }
        Ok(b)
    }
}

#[inline(always)]
pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn front_view_looks_down_minus_z() {
        let b = Camera::default().basis().unwrap();
        assert_eq!(b.eye, [0.0, 0.0, 1.0]);
        assert_eq!(b.right, [1.0, 0.0, 0.0]);
        assert_eq!(b.up, [0.0, 1.0, 0.0]);
    }

    #[test]
    fn basis_is_orthonormal_and_right_handed() {
        for &(az, el) in &[
            (30.0, 20.0),
            (-135.0, 89.999),
            (0.0, 90.0),
            (0.0, -90.0),
            (720.5, -45.0),
        ] {
            let b = Camera {
                azimuth: az,
                elevation: el,
                zoom: 1.0,
                pan: [0.0; 2],
                roll: az / 7.0,
            }
            .basis()
            .unwrap();
            for v in [b.eye, b.right, b.up] {
                assert!((dot(v, v) - 1.0).abs() < 1e-12);
            }
            assert!(dot(b.eye, b.right).abs() < 1e-12);
            assert!(dot(b.eye, b.up).abs() < 1e-12);
            let c = cross(b.right, b.up);
            assert!((dot(c, b.eye) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn a_roll_turns_up_towards_right() {
        let cam = |roll| {
            Camera {
                roll,
                ..Camera::default()
            }
            .basis()
            .unwrap()
        };
        let b = cam(90.0);
        let near = |a: [f64; 3], e: [f64; 3]| (0..3).all(|i| (a[i] - e[i]).abs() < 1e-15);
        assert!(near(b.up, [1.0, 0.0, 0.0]) && near(b.right, [0.0, -1.0, 0.0]));
        assert_eq!(cam(0.0), Camera::default().basis().unwrap());
        assert!(Camera {
            roll: f64::NAN,
            ..Camera::default()
        }
        .basis()
        .is_err());
    }

    #[test]
    fn rejects_bad_angles() {
        let bad = |az, el, zoom| {
            Camera {
                azimuth: az,
                elevation: el,
                zoom,
                pan: [0.0; 2],
                roll: 0.0,
            }
            .basis()
            .is_err()
        };
        assert!(bad(f64::NAN, 0.0, 1.0));
        assert!(bad(0.0, 91.0, 1.0));
        assert!(bad(0.0, 0.0, 0.0));
        assert!(bad(0.0, 0.0, f64::INFINITY));
    }
}
