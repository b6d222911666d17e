//! Speed against accuracy: the variants of a scene that `hisplat tradeoff`
//! renders, their Pareto front and the CSV table (the plot is `plot`'s).

use std::fmt::Write as _;

use hisplat_core::wavelet::Wavelet;
use hisplat_core::{Classify, Kernel, Levels, Method, Scene, Splat, Warp};

use crate::frame::Numeric;

/// One way to render the scene.
#[derive(Clone, Debug)]
pub struct Variant {
    /// A short name (`complete k=1`, `raycast L=0.5`, …).
    pub label: String,
    /// The scene.
    pub scene: Scene,
    /// The numeric type.
    pub numeric: Numeric,
    /// For [`Method::Wavelet`]: the volume is compressed with this family
    /// and levels, keeping this fraction of the coefficients.
    pub coding: Option<Coding>,
    /// The image's size when the scene renders smaller and is magnified to
    /// it (`--render-size`).
    pub display: Option<(u32, u32)>,
}

/// How a wavelet variant compresses the volume.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coding {
    /// The family.
    pub wavelet: Wavelet,
    /// Decomposition levels.
    pub levels: u32,
    /// Fraction of the coefficients kept (1 = lossless).
    pub keep: f64,
}

/// The variants of `base` measured: each method and its knobs (ray step,
/// intermediate planes, a plane stride of two, sheet resolution, kernel,
/// per-voxel splatting, per-sheet classification, pre-integration, fixed
/// point, the micromath backend, early termination, warping once, half the
/// image's size magnified and, when
/// every side of `dims` divides by 2³, wavelet splatting at several
/// retained fractions on both paths).
/// Each is measured against the f64 reference with its own kernel.
pub fn variants(base: &Scene, dims: [usize; 3]) -> Vec<Variant> {
    let mut v = Vec::new();
    let mut add = |label: String, f: &dyn Fn(&mut Scene), numeric: Numeric| {
        // One sample per slab, at every slice, unless the variant says
        // otherwise.
        let mut s = base.clone();
        s.preintegration = None;
        s.stride = 1;
        f(&mut s);
        v.push(Variant {
            label,
            scene: s,
            numeric,
            coding: None,
            display: None,
        });
    };
    for l in [1.0, 0.5, 0.25] {
        add(
            format!("raycast L={l}"),
            &|s| {
                s.method = Method::Raycast { step: l };
            },
            Numeric::F32,
        );
    }
    add(
        "raycast L=0.5 early-termination".into(),
        &|s| {
            s.method = Method::Raycast { step: 0.5 };
            s.early_termination = 0.01;
        },
        Numeric::F32,
    );
    add(
        "standard".into(),
        &|s| {
            s.method = Method::STANDARD;
            s.splat = Splat::PerVoxel;
        },
        Numeric::F32,
    );
    add("fast".into(), &|s| s.method = Method::Fast, Numeric::F32);
    add(
        "fast stride 2".into(),
        &|s| {
            s.method = Method::Fast;
            s.stride = 2;
        },
        Numeric::F32,
    );
    for k in [0, 2, 4] {
        add(
            format!(
                "complete k={}",
                if k == 0 { "auto".into() } else { k.to_string() }
            ),
            &|s| {
                s.method = Method::Complete;
                s.sheet_res = k;
            },
            Numeric::F32,
        );
    }
    add(
        "complete per-voxel".into(),
        &|s| {
            s.method = Method::Complete;
            s.splat = Splat::PerVoxel;
        },
        Numeric::F32,
    );
    add(
        "complete classify-sheet".into(),
        &|s| {
            s.method = Method::Complete;
            s.classify = Classify::Sheet;
        },
        Numeric::F32,
    );
    add(
        "complete pre-integrated".into(),
        &|s| {
            s.method = Method::Complete;
            s.preintegration = Some(128);
        },
        Numeric::F32,
    );
    add(
        "complete fixed".into(),
        &|s| s.method = Method::Complete,
        Numeric::Fixed,
    );
    add(
        "complete f32-micromath".into(),
        &|s| s.method = Method::Complete,
        Numeric::Micromath,
    );
    for (name, k) in [
        ("cubic", Kernel::Cubic),
        ("catmull-rom", Kernel::CatmullRom),
    ] {
        if k != base.kernel {
            add(
                format!("complete {name}"),
                &|s| {
                    s.method = Method::Complete;
                    s.kernel = k;
                },
                Numeric::F32,
            );
        }
    }
    add(
        "complete early-termination 0.05".into(),
        &|s| {
            s.method = Method::Complete;
            s.early_termination = 0.05;
        },
        Numeric::F32,
    );
    for (label, method, k) in [
        ("fast warp-once", Method::Fast, 0),
        ("complete warp-once k=2", Method::Complete, 2),
    ] {
        add(
            label.into(),
            &|s| {
                s.method = method;
                s.warp = Warp::Once;
                s.sheet_res = k;
            },
            Numeric::F32,
        );
    }
    for m in [2, 4, 8] {
        add(
            format!("intermediate M={m}"),
            &|s| {
                s.method = Method::Intermediate { slices: m };
            },
            Numeric::F32,
        );
    }
    // Half the image's size, magnified (a volume coarser than the image).
    let half = ((base.width / 2).max(1), (base.height / 2).max(1));
    for (label, method) in [
        ("fast magnified 2x", Method::Fast),
        (
            "intermediate M=2 magnified 2x",
            Method::Intermediate { slices: 2 },
        ),
    ] {
        let mut s = base.clone();
        (s.preintegration, s.stride, s.method) = (None, 1, method);
        v.push(Variant {
            label: label.into(),
            scene: crate::scene::rendered_at(&s, half),
            numeric: Numeric::F32,
            coding: None,
            display: Some((base.width, base.height)),
        });
    }
    let levels = 3;
    if dims.iter().all(|&n| n >= 8 && n % (1 << levels) == 0) {
        for (keep, splat) in [
            (1.0, Splat::Separable),
            (0.2, Splat::Separable),
            (0.05, Splat::Separable),
            (0.05, Splat::PerVoxel),
        ] {
            let mut s = base.clone();
            s.stride = 1;
            s.method = Method::Wavelet(Levels::all(Wavelet::BSpline2, levels));
            s.splat = splat;
            let path = if splat == Splat::PerVoxel {
                " per-voxel"
            } else {
                ""
            };
            v.push(Variant {
                label: format!("wavelet keep={keep}{path}"),
                scene: s,
                numeric: Numeric::F32,
                coding: Some(Coding {
                    wavelet: Wavelet::BSpline2,
                    levels,
                    keep,
                }),
                display: None,
            });
        }
    }
    v
}

/// A measured variant.
#[derive(Clone, Debug)]
pub struct Row {
    /// The variant's label.
    pub label: String,
    /// Median time (ms).
    pub time_ms: f64,
    /// Mean absolute error against the reference (0–255).
    pub mean_abs: f64,
    /// Largest absolute error.
    pub max_abs: f64,
    /// Root mean square error.
    pub rmse: f64,
    /// Mean absolute error against the closed-form reference, for phantoms
    /// that have one (ripples).
    pub analytic_mean_abs: Option<f64>,
}

/// Which rows are on the Pareto front (no other row is both faster and at
/// least as accurate, or as fast and more accurate).
pub fn pareto(rows: &[Row]) -> Vec<bool> {
    rows.iter()
        .map(|r| {
            !rows.iter().any(|o| {
                (o.time_ms < r.time_ms && o.mean_abs <= r.mean_abs)
                    || (o.time_ms <= r.time_ms && o.mean_abs < r.mean_abs)
            })
        })
        .collect()
}

/// The rows as CSV.
pub fn csv(rows: &[Row], front: &[bool]) -> String {
    let mut s = String::from("variant,time_ms,mean_abs,max_abs,rmse,pareto,analytic_mean_abs\n");
    for (r, f) in rows.iter().zip(front) {
        let analytic = r
            .analytic_mean_abs
            .map_or(String::new(), |e| format!("{e:.4}"));
        writeln!(
            s,
            "{},{:.3},{:.4},{:.1},{:.4},{},{analytic}",
            r.label, r.time_ms, r.mean_abs, r.max_abs, r.rmse, f
        )
        .unwrap();
    }
    s
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn row(label: &str, t: f64, e: f64) -> Row {
        Row {
            label: label.into(),
            time_ms: t,
            mean_abs: e,
            max_abs: 0.0,
            rmse: 0.0,
            analytic_mean_abs: None,
        }
    }

    /// Five points: a, b and e on the front, c and d dominated.
    pub(crate) fn five_rows() -> [Row; 5] {
        [
            row("a", 1.0, 5.0),
            row("b", 2.0, 1.0),
            row("c", 3.0, 2.0),
            row("d", 1.0, 6.0),
            row("e", 10.0, 0.1),
        ]
    }

    #[test]
    fn the_pareto_front_keeps_only_undominated_points() {
        let rows = five_rows();
        assert_eq!(pareto(&rows), vec![true, true, false, false, true]);
        assert!(csv(&rows, &pareto(&rows)).lines().count() == 6);
    }

    #[test]
    fn wavelet_variants_only_where_the_volume_divides() {
        let base = crate::scene::ripples_scene(Method::Complete, 8, 8);
        let with = variants(&base, [64; 3]);
        let without = variants(&base, [41; 3]);
        assert_eq!(with.len() - without.len(), 4);
        assert!(without.iter().all(|v| v.coding.is_none()));
        for v in with.iter().filter(|v| v.coding.is_some()) {
            let levels = match v.scene.method {
                Method::Wavelet(l) => Some(l.levels),
                _ => None,
            };
            assert_eq!(levels, v.coding.map(|c| c.levels), "{}", v.label);
        }
    }
}
