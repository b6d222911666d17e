//! Wavelet transforms against PyWavelets' reference values
//! (`tests/data/wavelet_vectors.json`) and perfect reconstruction.

use hisplat_core::wavelet::{analyze, decompose, recompose, scratch_len, synthesize, Wavelet};
use serde_json::Value;

fn vectors() -> Value {
    serde_json::from_str(include_str!("data/wavelet_vectors.json")).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

/// The largest `|a_i - b_i|`.
fn max_diff(a: impl Iterator<Item = f64>, b: &[f64]) -> f64 {
    a.zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn family(name: &str) -> Wavelet {
    match name {
        "haar" => Wavelet::Haar,
        "db2" => Wavelet::Daub4,
        _ => panic!("unknown wavelet {name}"),
    }
}

#[test]
fn filters_equal_pywt() {
    let v = vectors();
    for name in ["haar", "db2"] {
        let w = family(name);
        let lo = floats(&v[name]["dec_lo"]);
        let hi = floats(&v[name]["dec_hi"]);
        assert_eq!(lo.len(), w.dec_lo().unwrap().len());
        for (a, b) in lo.iter().zip(w.dec_lo().unwrap()) {
            assert!((a - b).abs() < 1e-15, "{name} dec_lo");
        }
        for (a, b) in hi.iter().zip(w.dec_hi().unwrap()) {
            assert!((a - b).abs() < 1e-15, "{name} dec_hi");
        }
    }
}

#[test]
fn one_level_1d_equals_pywt_periodization() {
    let v = vectors();
    for case in v["dwt_periodization"].as_array().unwrap() {
        let w = family(case["wavelet"].as_str().unwrap());
        let x = floats(&case["x"]);
        let (ca, cd) = (floats(&case["cA"]), floats(&case["cD"]));
        let h = x.len() / 2;
        if case["dtype"] == "f64" {
            let mut out = vec![0f64; x.len()];
            analyze(w, &x, &mut out, &mut 0).unwrap();
            for k in 0..h {
                assert!(
                    (out[k] - ca[k]).abs() < 1e-12 && (out[h + k] - cd[k]).abs() < 1e-12,
                    "{case}"
                );
            }
            let mut back = vec![0f64; x.len()];
            synthesize(w, &out, &mut back, &mut 0).unwrap();
            for (a, b) in back.iter().zip(&x) {
                assert!((a - b).abs() < 1e-12);
            }
        } else {
            // pywt computes f32 in f32: agree to a few ulps of the largest value.
            let xf: Vec<f32> = x.iter().map(|&v| v as f32).collect();
            let mut out = vec![0f32; x.len()];
            analyze(w, &xf, &mut out, &mut 0).unwrap();
            for k in 0..h {
                assert!(
                    (out[k] as f64 - ca[k]).abs() < 2e-6
                        && (out[h + k] as f64 - cd[k]).abs() < 2e-6,
                    "{case}"
                );
            }
        }
    }
}

#[test]
fn three_d_level_two_equals_pywt_wavedecn_in_mallat_layout() {
    let v = vectors();
    for name in ["haar", "db2"] {
        let case = &v["wavedecn_8cube"][name];
        assert_eq!(case["volume_axis_order"], "axis0=x, axis1=y, axis2=z");
        let want = floats(&case["mallat_array_flat_xyz"]);
        // v[x][y][z] = ((64x + 8y + z) * 37 mod 101) / 100, stored x fastest.
        let mut data = vec![0f64; 512];
        for z in 0..8 {
            for y in 0..8 {
                for x in 0..8 {
                    data[x + 8 * (y + 8 * z)] = ((64 * x + 8 * y + z) * 37 % 101) as f64 / 100.0;
                }
            }
        }
        let orig = data.clone();
        let mut scratch = vec![0f64; scratch_len([8; 3])];
        let levels = case["level"].as_u64().unwrap() as u32;
        decompose(
            family(name),
            &mut data,
            [8; 3],
            levels,
            &mut scratch,
            &mut 0,
        )
        .unwrap();
        for z in 0..8 {
            for y in 0..8 {
                for x in 0..8 {
                    // The reference is a C-order (x, y, z) array: z fastest.
                    let (got, exp) = (data[x + 8 * (y + 8 * z)], want[z + 8 * (y + 8 * x)]);
                    assert!(
                        (got - exp).abs() < 1e-12,
                        "{name} at ({x},{y},{z}): {got} vs {exp}"
                    );
                }
            }
        }
        recompose(
            family(name),
            &mut data,
            [8; 3],
            levels,
            &mut scratch,
            &mut 0,
        )
        .unwrap();
        for (a, b) in data.iter().zip(&orig) {
            assert!((a - b).abs() < 1e-12);
        }
    }
}

const BSPLINES: [(&str, Wavelet); 3] = [
    ("m2", Wavelet::BSpline2),
    ("m3", Wavelet::BSpline3),
    ("m4", Wavelet::BSpline4),
];

#[test]
fn bspline_filters_equal_the_closed_forms_and_the_reference_duals() {
    let v = vectors();
    for (m, w) in BSPLINES {
        let e = &v["bspline"][m];
        let bank = w.bank();
        for (got, want) in [(bank.p, floats(&e["p"])), (bank.q, floats(&e["q"]))] {
            assert_eq!(got.len(), want.len(), "{m}");
            for (a, b) in got.iter().zip(&want) {
                assert!((a - b).abs() < 1e-15, "{m}: {a} vs {b}");
            }
        }
        // The reference lists the infinite duals down to ~1e-10; ours are
        // computed by core/build.rs and go on to the rounding floor.
        for (taps, key) in [(bank.a, "a_infinite"), (bank.b, "b_infinite")] {
            for (k, want) in e[key].as_object().unwrap() {
                let i = k.parse::<i64>().unwrap() - bank.a0;
                let got = if (0..taps.len() as i64).contains(&i) {
                    taps[i as usize]
                } else {
                    0.0
                };
                assert!(
                    (got - want.as_f64().unwrap()).abs() < 1e-14,
                    "{m} {key}[{k}]"
                );
            }
        }
    }
}

#[test]
fn bspline_analysis_is_exact_for_every_period() {
    // Folding the infinite duals modulo N inverts the periodic synthesis at
    // every even length — the thesis's 8-tap filters fail from N = 16 on.
    let mut seed = 7u64;
    for (m, w) in BSPLINES {
        for n in (2..=70).step_by(2) {
            let x: Vec<f64> = (0..n)
                .map(|_| {
                    seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
                    (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
                })
                .collect();
            let (mut c, mut back) = (vec![0f64; n], vec![0f64; n]);
            analyze(w, &x, &mut c, &mut 0).unwrap();
            synthesize(w, &c, &mut back, &mut 0).unwrap();
            let e = max_diff(back.iter().copied(), &x);
            assert!(e < 1e-13, "{m} N = {n}: {e}");
            // And the other way round: analysis of a synthesis returns the
            // coefficients (the bank is a true inverse pair).
            synthesize(w, &x, &mut back, &mut 0).unwrap();
            analyze(w, &back, &mut c, &mut 0).unwrap();
            let e = max_diff(c.iter().copied(), &x);
            assert!(e < 1e-13, "{m} N = {n} (coefficients): {e}");
        }
    }
}

#[test]
fn perfect_reconstruction_at_every_level_and_shape() {
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for w in [
        Wavelet::Haar,
        Wavelet::Daub4,
        Wavelet::BSpline2,
        Wavelet::BSpline3,
        Wavelet::BSpline4,
    ] {
        for (dims, levels) in [
            ([16, 8, 4], 2),
            ([32, 32, 32], 5),
            ([2, 2, 2], 1),
            ([12, 4, 8], 2),
        ] {
            let n: usize = dims.iter().product();
            let orig: Vec<f64> = (0..n).map(|_| rnd()).collect();
            let mut scratch = vec![0f64; scratch_len(dims)];
            let mut d = orig.clone();
            decompose(w, &mut d, dims, levels, &mut scratch, &mut 0).unwrap();
            recompose(w, &mut d, dims, levels, &mut scratch, &mut 0).unwrap();
            let e64 = max_diff(d.iter().copied(), &orig);
            let mut f: Vec<f32> = orig.iter().map(|&v| v as f32).collect();
            let mut sf = vec![0f32; scratch_len(dims)];
            decompose(w, &mut f, dims, levels, &mut sf, &mut 0).unwrap();
            recompose(w, &mut f, dims, levels, &mut sf, &mut 0).unwrap();
            let e32 = max_diff(f.iter().map(|&v| v as f64), &orig);
            // The B-spline duals are not orthonormal: they amplify f32
            // rounding somewhat more than Haar and Daubechies-4 do.
            let bound32 = if w.dec_lo().is_some() { 2e-6 } else { 1e-5 };
            eprintln!("{w:?} {dims:?} L{levels}: f64 {e64:.1e} f32 {e32:.1e}");
            assert!(
                e64 < 1e-13 && e32 < bound32,
                "{w:?} {dims:?} L{levels}: {e64} {e32}"
            );
        }
    }
}
