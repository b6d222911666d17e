//! Golden images: checksums of the 8-bit output of a set of scenes that
//! covers every method × {f32, fixed} × {shaded, unshaded, X-ray} × {axis,
//! diagonal view} × {u8, u16, f32 samples} (wavelet splatting: of a
//! compressed volume, × {f32, fixed} × modes × views). They pin the exact
//! bytes, so a change that moves any pixel is noticed. For a reviewer, the
//! diagonal shaded f32 image of each method is also kept as a PNG
//! (`tests/data/golden/`) and compared exactly.
//!
//! The checksums are recorded from the code. A wrong golden cannot be
//! blessed silently: every scene must also stay within a stated mean error
//! of the f64 ray-cast reference (an independent computation), checked on
//! every run. To re-record after a deliberate change:
//! `HISPLAT_BLESS=1 cargo test --release --test golden`, then review the diff
//! of `tests/data/golden.txt`.

mod common;

use common::*;
use hisplat_core::sparse::Sparse;
use hisplat_core::wavelet::Wavelet;
use hisplat_core::{Boundary, Camera, Levels, Method, Num, Plan, Q16};
use hisplat_core::{Samples, Scene, Volume};
use hisplat_host::scene::{parse_tf, reference_of, ripples_scene, SMOOTH_SURFACE_TF};
use hisplat_host::wavelets::{compress, decode, Drop};
use hisplat_host::{render, Image, Rendered};

const METHODS: [(Method, &str, f64); 5] = [
    // (method, name, bound on the mean error against the f64 reference:
    // the largest error measured over the method's 36 scenes when the
    // goldens were recorded, plus about 30 %)
    (Method::Raycast { step: 0.5 }, "raycast", 0.5), // measured 0.31
    (Method::STANDARD, "standard", 24.0),            // 18.5 (axis view, shaded)
    (Method::Fast, "fast", 6.0),                     // 4.70
    (Method::Complete, "complete", 6.0),             // 4.69
    (Method::Intermediate { slices: 2 }, "intermediate", 2.5), // 1.87
];

fn fnv1a(bytes: &[u8]) -> u32 {
    bytes.iter().fold(0x811c_9dc5u32, |h, &b| {
        (h ^ b as u32).wrapping_mul(0x0100_0193)
    })
}

fn render_samples<N: Num>(s: &Scene, vol: Volume) -> Rendered {
    render_tiles::<N>(s, vol, &[full_frame(s)])
}

fn render_wavelet<N: Num>(s: &Scene, c: Sparse) -> Rendered {
    let plan = Plan::new(s, c.dims(), [1.0; 3]).unwrap();
    render::<N>(&plan, c, &[full_frame(s)], THREADS).unwrap()
}

/// The goldens of a run: a checksum line per scene, and the pictures kept
/// for a reviewer.
#[derive(Default)]
struct Goldens {
    lines: Vec<String>,
    pictures: Vec<(String, Image)>,
}

impl Goldens {
    /// Bounds `r` against the f64 `reference` (the independent check that a
    /// wrong golden cannot pass), then records its checksum as `key`, and
    /// its picture under `picture` if given.
    fn record(
        &mut self,
        key: String,
        r: Rendered,
        reference: &Rendered,
        bound: f64,
        picture: Option<&str>,
    ) {
        let e = error(&r, reference).mean_abs;
        assert!(e <= bound, "{key}: error {e} > {bound}");
        self.lines
            .push(format!("{key} {:08x}", fnv1a(&r.image.rgb)));
        if let Some(name) = picture {
            self.pictures.push((name.to_string(), r.image));
        }
    }
}

/// The scene of every golden: ripples, smooth TF, 32², at `view`, `mode`.
fn golden_scene(method: Method, az: f64, el: f64, mode: &str) -> Scene {
    let mut s = ripples_scene(method, 32, 32);
    s.transfer = parse_tf(SMOOTH_SURFACE_TF).unwrap();
    s.camera = Camera {
        azimuth: az,
        elevation: el,
        zoom: 1.3,
        pan: [0.0; 2],
        roll: 0.0,
    };
    match mode {
        "unshaded" => s.shading = None,
        "xray" => s.absorption_only = true,
        _ => {}
    }
    s
}

const VIEWS: [(&str, f64, f64); 2] = [
    ("axis", 0.0, 0.0),
    ("diagonal", 45.0, 35.264_389_682_754_654),
];

/// Wavelet goldens: ripples 32³ kept at 20 % of its B-spline (m = 2)
/// coefficients over two levels; each image is bounded against the f64 ray
/// caster over the volume those coefficients reconstruct (periodic, as
/// wavelet splatting repeats the volume).
fn wavelet_goldens(goldens: &mut Goldens) {
    let p = ripples(32);
    let data: Vec<f64> = p.data.iter().map(|&v| v as f64).collect();
    let (bytes, _) = compress(p.dims, &data, Wavelet::BSpline2, 2, Drop::Keep(0.2)).unwrap();
    let coeffs = Sparse::parse(&bytes).unwrap();
    let (dims, back) = decode(&bytes).unwrap();
    let back: Vec<f32> = back.iter().map(|&v| v as f32).collect();
    let vol = Volume::new(Samples::F32(&back), dims)
        .unwrap()
        .with_boundary(Boundary::Periodic);
    // The largest error measured when recorded, 4.07 (diagonal, X-ray),
    // plus about 30 % (axis views: 0.16-0.23).
    let bound = 5.3;
    for (view, az, el) in VIEWS {
        for mode in ["shaded", "unshaded", "xray"] {
            let lv = Levels::all(Wavelet::BSpline2, 2);
            let s = golden_scene(Method::Wavelet(lv), az, el, mode);
            let reference = render_tiles::<f64>(&reference_of(&s), vol, &[full_frame(&s)]);
            for numeric in ["f32", "fixed"] {
                let r = if numeric == "f32" {
                    render_wavelet::<f32>(&s, coeffs)
                } else {
                    render_wavelet::<Q16>(&s, coeffs)
                };
                let picture =
                    ((view, mode, numeric) == ("diagonal", "shaded", "f32")).then_some("wavelet");
                let key = format!("wavelet {view} {mode} compressed {numeric}");
                goldens.record(key, r, &reference, bound, picture);
            }
        }
    }
}

/// Compares (or, when blessing, writes) the reference PNGs exactly.
fn check_pictures(pictures: &[(String, Image)], bless: bool) {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/golden");
    for (name, img) in pictures {
        let path = std::path::PathBuf::from(dir).join(format!("{name}-diagonal-shaded-f32.png"));
        if bless {
            std::fs::create_dir_all(dir).unwrap();
            img.write_png(&path).unwrap();
            continue;
        }
        let want = Image::read_png(&path).expect("a reference PNG (HISPLAT_BLESS=1 records it)");
        assert!(
            want == *img,
            "{}: the image differs from the reference PNG",
            path.display()
        );
    }
}

#[test]
fn golden_images_are_unchanged() {
    let ph = ripples(25);
    let u8s: Vec<u8> = ph.data.iter().map(|&v| (v * 255.0).round() as u8).collect();
    let u16s: Vec<u16> = ph
        .data
        .iter()
        .map(|&v| (v * 65535.0).round() as u16)
        .collect();
    let mut goldens = Goldens::default();
    for (method, name, bound) in METHODS {
        for (view, az, el) in VIEWS {
            for mode in ["shaded", "unshaded", "xray"] {
                for (samples, vol) in [
                    ("u8", Volume::new(Samples::U8(&u8s), ph.dims).unwrap()),
                    ("u16", Volume::new(Samples::U16(&u16s), ph.dims).unwrap()),
                    ("f32", Volume::new(Samples::F32(&ph.data), ph.dims).unwrap()),
                ] {
                    let s = golden_scene(method, az, el, mode);
                    let reference = render_tiles::<f64>(&reference_of(&s), vol, &[full_frame(&s)]);
                    for numeric in ["f32", "fixed"] {
                        let r = if numeric == "f32" {
                            render_samples::<f32>(&s, vol)
                        } else {
                            render_samples::<Q16>(&s, vol)
                        };
                        let shown = ("diagonal", "shaded", "u8", "f32");
                        let picture = ((view, mode, samples, numeric) == shown).then_some(name);
                        let key = format!("{name} {view} {mode} {samples} {numeric}");
                        goldens.record(key, r, &reference, bound, picture);
                    }
                }
            }
        }
    }
    assert_eq!(goldens.lines.len(), 5 * 2 * 3 * 3 * 2);
    wavelet_goldens(&mut goldens);
    let Goldens { lines, pictures } = goldens;
    let text = lines.join("\n") + "\n";
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/golden.txt");
    let bless = std::env::var_os("HISPLAT_BLESS").is_some();
    check_pictures(&pictures, bless);
    if bless {
        std::fs::write(path, &text).unwrap();
        eprintln!("blessed {} golden checksums into {path}", lines.len());
        return;
    }
    let want =
        std::fs::read_to_string(path).expect("tests/data/golden.txt (HISPLAT_BLESS=1 records it)");
    let diff: Vec<String> = want
        .lines()
        .zip(text.lines())
        .filter(|(a, b)| a != b)
        .map(|(a, b)| format!("  recorded {a}\n  now      {b}"))
        .collect();
    assert!(
        diff.is_empty() && want.lines().count() == lines.len(),
        "{} golden images changed:\n{}\n(re-record deliberately with HISPLAT_BLESS=1)",
        diff.len(),
        diff.join("\n")
    );
}
