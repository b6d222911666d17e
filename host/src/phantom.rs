//! Built-in phantoms.

use std::f64::consts::PI;

/// A volume of densities in `[0, 1]`, memory order `x + nx*(y + ny*z)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Phantom {
    /// Samples along x, y, z.
    pub dims: [usize; 3],
    /// Densities.
    pub data: Vec<f32>,
}

/// The Marschner–Lobb parameters of DESIGN.md §7.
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

/// A phantom by name: `ripples[:N]` (default 41) or `sphere[:N]` (default 64).
pub fn by_name(spec: &str) -> Result<Phantom, String> {
    let (name, n) = match spec.split_once(':') {
        Some((name, n)) => {
            let n: usize = n
                .parse()
                .map_err(|_| format!("phantom size `{n}` is not a whole number"))?;
            (name, Some(n))
        }
        None => (spec, None),
    };
    let check = |n: usize| {
        if (1..=1024).contains(&n) {
            Ok(n)
        } else {
            Err(format!("phantom size {n} is outside 1..=1024"))
        }
    };
    match name {
        "ripples" => Ok(ripples(check(n.unwrap_or(41))?)),
        "sphere" => Ok(sphere(check(n.unwrap_or(64))?)),
        _ => Err(format!(
            "unknown phantom `{name}` (known: ripples[:N], sphere[:N])"
        )),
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
    }

    #[test]
    fn names_parse() {
        assert_eq!(by_name("ripples:5").unwrap().dims, [5, 5, 5]);
        assert!(by_name("ripples:x").is_err());
        assert!(by_name("ripples:0").is_err());
        assert!(by_name("teapot").is_err());
    }
}
