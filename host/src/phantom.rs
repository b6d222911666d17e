//! Built-in phantoms.

use crate::error::{Error, Result};
use std::f64::consts::PI;

/// A volume of densities in `[0, 1]`, memory order `x + nx*(y + ny*z)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Phantom {
    /// Samples along x, y, z.
    pub dims: [usize; 3],
    /// Densities.
    pub data: Vec<f32>,
}

/// The Marschner–Lobb parameters of docs/DESIGN.md.
pub const RIPPLES_FM: f64 = 6.0;
/// The Marschner–Lobb amplitude.
pub const RIPPLES_ALPHA: f64 = 0.25;

/// The Marschner–Lobb function (§4.6 eq 4.11) at `(x, y, z)` in `[-1, 1]³`.
pub fn ripples_at(x: f64, y: f64, z: f64) -> f64 {
    let (fm, a) = (RIPPLES_FM, RIPPLES_ALPHA);
    let r = (x * x + y * y).sqrt();
    let rho = (2.0 * PI * fm * (PI * r / 2.0).cos()).cos();
    (1.0 - (PI * z / 2.0).sin() + a * (1.0 + rho)) / (2.0 * (1.0 + a))
}

/// The ripples function on the box of an `n³` grid, in closed form: the
/// reference that is not limited by the samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RipplesField {
    /// Samples per side of the grid whose box the field fills.
    pub n: usize,
}

impl hisplat_core::Field for RipplesField {
    fn density(&self, p: [f64; 3]) -> f64 {
        let c = |t: f64| {
            if self.n < 2 {
                0.0
            } else {
                -1.0 + 2.0 * t / (self.n - 1) as f64
            }
        };
        ripples_at(c(p[0]), c(p[1]), c(p[2]))
    }
}

/// The closed form of a phantom given by name, where there is one
/// (`ripples[:N]`).
pub fn field_by_name(spec: &str) -> Option<RipplesField> {
    let (name, n) = spec
        .split_once(':')
        .map_or((spec, None), |(a, b)| (a, Some(b)));
    if name != "ripples" {
        return None;
    }
    let n = n.map_or(Some(RIPPLES_N), |n| n.parse().ok())?;
    Some(RipplesField { n })
}

/// Side of the ripples phantom when the name gives none (docs/DESIGN.md).
pub const RIPPLES_N: usize = 41;

/// Grid coordinate `x_i = -1 + 2i/(n-1)` (both ends included).
pub fn ripples_coord(i: usize, n: usize) -> f64 {
    if n < 2 {
        return 0.0;
    }
    -1.0 + 2.0 * i as f64 / (n - 1) as f64
}

/// Samples `f(x, y, z)` on the `n³` grid of [`ripples_coord`] (x fastest).
fn sample_grid(n: usize, f: impl Fn(f64, f64, f64) -> f64) -> Phantom {
    let mut data = Vec::with_capacity(n * n * n);
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                data.push(f(
                    ripples_coord(i, n),
                    ripples_coord(j, n),
                    ripples_coord(k, n),
                ) as f32);
            }
        }
    }
    Phantom { dims: [n; 3], data }
}

/// The ripples phantom sampled on an `n³` grid.
pub fn ripples(n: usize) -> Phantom {
    sample_grid(n, ripples_at)
}

/// A solid ball of density 1 and radius 0.8 (in `[-1, 1]³` coordinates),
/// with a one-voxel linear rim so it is band-limited.
pub fn sphere(n: usize) -> Phantom {
    let h = if n > 1 { 2.0 / (n - 1) as f64 } else { 1.0 };
    sample_grid(n, |x, y, z| {
        let r = (x * x + y * y + z * z).sqrt();
        ((0.8 - r) / h + 0.5).clamp(0.0, 1.0)
    })
}

/// The modified 3D Shepp–Logan head (Toft; the ellipsoids of Schabel's
/// `phantom3d`): `(A, a, b, c, x0, y0, z0, phi, theta, psi)`, angles in
/// degrees, densities summed inside each ellipsoid.
const SHEPP_LOGAN: [[f64; 10]; 10] = [
    [1.0, 0.69, 0.92, 0.81, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [-0.8, 0.6624, 0.874, 0.78, 0.0, -0.0184, 0.0, 0.0, 0.0, 0.0],
    [-0.2, 0.11, 0.31, 0.22, 0.22, 0.0, 0.0, -18.0, 0.0, 10.0],
    [-0.2, 0.16, 0.41, 0.28, -0.22, 0.0, 0.0, 18.0, 0.0, 10.0],
    [0.1, 0.21, 0.25, 0.41, 0.0, 0.35, -0.15, 0.0, 0.0, 0.0],
    [0.1, 0.046, 0.046, 0.05, 0.0, 0.1, 0.25, 0.0, 0.0, 0.0],
    [0.1, 0.046, 0.046, 0.05, 0.0, -0.1, 0.25, 0.0, 0.0, 0.0],
    [0.1, 0.046, 0.023, 0.05, -0.08, -0.605, 0.0, 0.0, 0.0, 0.0],
    [0.1, 0.023, 0.023, 0.02, 0.0, -0.606, 0.0, 0.0, 0.0, 0.0],
    [0.1, 0.023, 0.046, 0.02, 0.06, -0.605, 0.0, 0.0, 0.0, 0.0],
];

/// The 3D Shepp–Logan head phantom on an `n³` grid over `[-1, 1]³`
/// (densities 0 … 1).
pub fn shepp_logan(n: usize) -> Phantom {
    sample_grid(n, |x, y, z| {
        let mut v = 0.0;
        for e in &SHEPP_LOGAN {
            let [a0, a, b, c, x0, y0, z0, phi, theta, psi] = *e;
            let (phi, theta, psi) = (phi.to_radians(), theta.to_radians(), psi.to_radians());
            let (cf, sf, ct, st, cp, sp) = (
                phi.cos(),
                phi.sin(),
                theta.cos(),
                theta.sin(),
                psi.cos(),
                psi.sin(),
            );
            // Euler rotation of the grid point (z-x-z), then the ellipsoid test.
            let xr = (cp * cf - ct * sf * sp) * x + (cp * sf + ct * cf * sp) * y + sp * st * z;
            let yr = (-sp * cf - ct * sf * cp) * x + (-sp * sf + ct * cf * cp) * y + cp * st * z;
            let zr = st * sf * x - st * cf * y + ct * z;
            let q = ((xr - x0) / a).powi(2) + ((yr - y0) / b).powi(2) + ((zr - z0) / c).powi(2);
            if q <= 1.0 {
                v += a0;
            }
        }
        v.clamp(0.0, 1.0)
    })
}

/// Fine detail that exposes blur: three thin spherical shells (radii 0.3,
/// 0.55, 0.8; Gaussian profile of 0.6 voxel) and three thin rods along the
/// axes.
pub fn shells(n: usize) -> Phantom {
    let h = if n > 1 { 2.0 / (n - 1) as f64 } else { 1.0 };
    let w = 0.6 * h;
    sample_grid(n, |x, y, z| {
        let r = (x * x + y * y + z * z).sqrt();
        let shells: f64 = [0.3, 0.55, 0.8]
            .iter()
            .map(|r0| (-((r - r0) / w).powi(2)).exp())
            .sum();
        let rods = [(y, z), (x, z), (x, y)]
            .iter()
            .map(|(a, b)| (-((a * a + b * b) / (w * w))).exp())
            .sum::<f64>();
        (shells + rods).min(1.0)
    })
}

/// A phantom by name: `ripples[:N]` (default 41), `sphere[:N]` (64),
/// `shepp-logan[:N]` (64) or `shells[:N]` (64).
pub fn by_name(spec: &str) -> Result<Phantom> {
    let (name, n) = match spec.split_once(':') {
        Some((name, n)) => {
            let n: usize = n
                .parse()
                .map_err(|_| Error::usage(format!("phantom size `{n}` is not a whole number")))?;
            (name, Some(n))
        }
        None => (spec, None),
    };
    let check = |n: usize| {
        if (1..=1024).contains(&n) {
            Ok(n)
        } else {
            Err(Error::usage(format!(
                "phantom size {n} is outside 1..=1024"
            )))
        }
    };
    match name {
        "ripples" => Ok(ripples(check(n.unwrap_or(RIPPLES_N))?)),
        "sphere" => Ok(sphere(check(n.unwrap_or(64))?)),
        "shepp-logan" => Ok(shepp_logan(check(n.unwrap_or(64))?)),
        "shells" => Ok(shells(check(n.unwrap_or(64))?)),
        _ => Err(Error::usage(format!(
            "unknown phantom `{name}` (known: ripples[:N], sphere[:N], shepp-logan[:N], shells[:N])"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ripples_matches_its_formula_and_range() {
        let p = ripples(9);
        assert_eq!(p.data.len(), 729);
        // At the centre column r = 0: rho = cos(2 pi fM) = 1.
        let mid = p.data[4 + 9 * (4 + 9 * 4)] as f64;
        assert!((mid - (1.0 + 0.25 * 2.0) / 2.5).abs() < 1e-6);
        assert!(p.data.iter().all(|&v| (0.0..=1.0).contains(&v)));
        assert_eq!(ripples_coord(0, 9), -1.0);
        assert_eq!(ripples_coord(8, 9), 1.0);
        // The field agrees with the samples at grid points.
        use hisplat_core::Field;
        let f = RipplesField { n: 9 };
        let (i, j, k) = (2, 7, 5);
        let at = f.density([i as f64, j as f64, k as f64]);
        assert!((at - p.data[i + 9 * (j + 9 * k)] as f64).abs() < 1e-6);
    }

    #[test]
    fn shepp_logan_has_its_known_structure() {
        let p = shepp_logan(65);
        let at = |x: usize, y: usize, z: usize| p.data[x + 65 * (y + 65 * z)];
        // Centre: skull 1 - brain 0.8 = 0.2; outside the skull: 0.
        assert!((at(32, 32, 32) - 0.2).abs() < 1e-6);
        assert_eq!(at(0, 0, 0), 0.0);
        // The skull rim along x at |x| just below 0.69 stays 1.
        assert!(
            (at(10, 32, 32) - 1.0).abs() < 1e-6,
            "x = -0.6875: skull only"
        );
        assert!(
            (at(11, 32, 32) - 0.2).abs() < 1e-6,
            "x = -0.656: inside the brain too"
        );
        let s = shells(33);
        assert!(s.data.iter().all(|v| (0.0..=1.0).contains(v)));
    }

    #[test]
    fn names_parse() {
        assert_eq!(by_name("ripples:5").unwrap().dims, [5, 5, 5]);
        assert!(by_name("ripples:x").is_err());
        assert!(by_name("ripples:0").is_err());
        assert!(by_name("teapot").is_err());
        assert_eq!(field_by_name("ripples"), Some(RipplesField { n: 41 }));
        assert_eq!(field_by_name("ripples:9"), Some(RipplesField { n: 9 }));
        assert_eq!(field_by_name("sphere:9"), None);
    }
}
