//! Reconstruction kernels: separable products of one 1D profile `h`,
//! centred on the sample, in index units (one unit = one sample spacing).

use crate::error::{Error, Parameter};

/// The largest kernel radius (in samples) the renderer accepts. It bounds
/// the fixed-capacity arrays of per-slice weights.
pub const MAX_RADIUS: f64 = 8.0;

/// A 1D kernel profile; the 3D kernel is `h(x) h(y) h(z)`.
#[derive(Clone, Copy, PartialEq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Kernel {
    /// Nearest neighbour: 1 on `[-1/2, 1/2)` (half-open, so exactly one
    /// sample claims every point).
    Box,
    /// Linear B-spline (trilinear interpolation), radius 1.
    Tent,
    /// Quadratic B-spline, radius 1.5.
    Quadratic,
    /// Cubic B-spline, radius 2.
    Cubic,
    /// Gaussian of standard deviation `sigma`, truncated at `radius` and
    /// rescaled to unit integral.
    Gaussian {
        /// Truncation radius in samples, `(0, MAX_RADIUS]`.
        radius: f32,
        /// Standard deviation in samples, `> 0`.
        sigma: f32,
    },
    /// Catmull-Rom cubic (interpolating, negative lobes), radius 2.
    CatmullRom,
}

impl Kernel {
    /// Every kernel (the Gaussian with its default parameters).
    pub const ALL: [Kernel; 6] = [
        Kernel::Box,
        Kernel::Tent,
        Kernel::Quadratic,
        Kernel::Cubic,
        Kernel::GAUSSIAN,
        Kernel::CatmullRom,
    ];

    /// The default Gaussian: radius 2, sigma 0.6.
    pub const GAUSSIAN: Kernel = Kernel::Gaussian {
        radius: 2.0,
        sigma: 0.6,
    };

    /// Checks the parameters.
    pub fn validate(&self) -> Result<(), Error> {
        if let Kernel::Gaussian { radius, sigma } = *self {
            if !(radius > 0.0 && radius as f64 <= MAX_RADIUS) {
                return Err(Error::OutOfRange(Parameter::KernelRadius));
            }
            if !(sigma > 0.0 && sigma.is_finite()) {
                return Err(Error::OutOfRange(Parameter::KernelSigma));
            }
        }
        Ok(())
    }

    /// Support radius: `h(x) = 0` for `|x| >= radius`.
    pub fn radius(&self) -> f64 {
        match *self {
            Kernel::Box => 0.5,
            Kernel::Tent => 1.0,
            Kernel::Quadratic => 1.5,
            Kernel::Cubic | Kernel::CatmullRom => 2.0,
            Kernel::Gaussian { radius, .. } => radius as f64,
        }
    }

    /// Whether the kernel is a cardinal B-spline of order `m` (2 tent, 3
    /// quadratic, 4 cubic) — the scaling functions of the wavelet families.
    pub fn bspline_order(&self) -> Option<u32> {
        match self {
            Kernel::Tent => Some(2),
            Kernel::Quadratic => Some(3),
            Kernel::Cubic => Some(4),
            _ => None,
        }
    }

    /// `h(x)`.
    pub fn eval(&self, x: f64) -> f64 {
        let a = libm::fabs(x);
        match *self {
            Kernel::Box => {
                if (-0.5..0.5).contains(&x) {
                    1.0
                } else {
                    0.0
                }
            }
            Kernel::Tent => {
                if a < 1.0 {
                    1.0 - a
                } else {
                    0.0
                }
            }
            Kernel::Quadratic => {
                if a < 0.5 {
                    0.75 - a * a
                } else if a < 1.5 {
                    let t = 1.5 - a;
                    0.5 * t * t
                } else {
                    0.0
                }
            }
            Kernel::Cubic => {
                if a < 1.0 {
                    (4.0 - 6.0 * a * a + 3.0 * a * a * a) / 6.0
                } else if a < 2.0 {
                    let t = 2.0 - a;
                    t * t * t / 6.0
                } else {
                    0.0
                }
            }
            Kernel::CatmullRom => {
                if a < 1.0 {
                    1.5 * a * a * a - 2.5 * a * a + 1.0
                } else if a < 2.0 {
                    -0.5 * a * a * a + 2.5 * a * a - 4.0 * a + 2.0
                } else {
                    0.0
                }
            }
            Kernel::Gaussian { radius, sigma } => {
                let (r, s) = (radius as f64, sigma as f64);
                if a >= r {
                    return 0.0;
                }
                libm::exp(-0.5 * (x / s) * (x / s)) / gaussian_mass(r, s)
            }
        }
    }

    /// `∫_{-∞}^{x} h`, by Gauss–Legendre quadrature on pieces split at every
    /// half-integer and at the radius, so every polynomial piece is integrated
    /// exactly and the Gaussian to about 1e-15.
    pub fn cumulative(&self, x: f64) -> f64 {
        let r = self.radius();
        if x <= -r {
            return 0.0;
        }
        let end = if x < r { x } else { r };
        let mut total = 0.0;
        let mut a = -r;
        while a < end {
            // Next breakpoint: the next half-integer above `a`, or `end`.
            let next_half = libm::floor(a * 2.0 + 1.0) * 0.5;
            let b = if next_half < end { next_half } else { end };
            total += gauss_legendre(|t| self.eval(t), a, b);
            a = b;
        }
        total
    }

    /// `∫_a^b h`.
    pub fn integral(&self, a: f64, b: f64) -> f64 {
        self.cumulative(b) - self.cumulative(a)
    }
}

fn gaussian_mass(r: f64, s: f64) -> f64 {
    // ∫_{-r}^{r} exp(-x²/2s²) dx = s √(2π) erf(r / (s √2)).
    s * libm::sqrt(2.0 * core::f64::consts::PI) * libm::erf(r / (s * core::f64::consts::SQRT_2))
}

/// 8-point Gauss–Legendre on `[a, b]`: exact for polynomials of degree 15.
pub(crate) fn gauss_legendre(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    const X: [f64; 4] = [
        0.183_434_642_495_649_8,
        0.525_532_409_916_329,
        0.796_666_477_413_626_7,
        0.960_289_856_497_536_3,
    ];
    const W: [f64; 4] = [
        0.362_683_783_378_362,
        0.313_706_645_877_887_3,
        0.222_381_034_453_374_5,
        0.101_228_536_290_376_3,
    ];
    let (m, h) = ((a + b) * 0.5, (b - a) * 0.5);
    let mut s = 0.0;
    for i in 0..4 {
        s += W[i] * (f(m - h * X[i]) + f(m + h * X[i]));
    }
    s * h
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: [Kernel; 6] = Kernel::ALL;

    #[test]
    fn kernels_have_unit_integral() {
        for k in ALL {
            let i = k.integral(-10.0, 10.0);
            assert!((i - 1.0).abs() < 1e-12, "{k:?}: {i}");
        }
    }

    #[test]
    fn splines_form_a_partition_of_unity() {
        for k in [
            Kernel::Box,
            Kernel::Tent,
            Kernel::Quadratic,
            Kernel::Cubic,
            Kernel::CatmullRom,
        ] {
            for t in 0..50 {
                let x = t as f64 / 50.0;
                let s: f64 = (-4..=4).map(|i| k.eval(x - i as f64)).sum();
                assert!((s - 1.0).abs() < 1e-12, "{k:?} at {x}: {s}");
            }
        }
    }

    #[test]
    fn slab_integrals_match_closed_forms() {
        // Tent: the slab [-1/2, 1/2] holds 3/4, a neighbour's slab 1/8.
        assert!((Kernel::Tent.integral(-0.5, 0.5) - 0.75).abs() < 1e-15);
        assert!((Kernel::Tent.integral(0.5, 1.5) - 0.125).abs() < 1e-15);
        // Cubic B-spline: ∫_{-1/2}^{1/2} = 115/192.
        assert!((Kernel::Cubic.integral(-0.5, 0.5) - 115.0 / 192.0).abs() < 1e-15);
        assert!((Kernel::Box.integral(0.0, 0.25) - 0.25).abs() < 1e-15);
    }

    #[test]
    fn catmull_rom_interpolates() {
        assert_eq!(Kernel::CatmullRom.eval(0.0), 1.0);
        assert_eq!(Kernel::CatmullRom.eval(1.0), 0.0);
        assert!(Kernel::CatmullRom.eval(1.5) < 0.0);
    }
}
