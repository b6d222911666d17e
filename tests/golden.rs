//! Golden images: checksums of the 8-bit output of a set of scenes that
//! covers every method × {f32, fixed} × {shaded, unshaded, X-ray} × {axis,
//! diagonal view} × {u8, u16, f32 samples}. They pin the exact bytes, so a
//! change that moves any pixel is noticed.
//!
//! The checksums are recorded from the code. A wrong golden cannot be
//! blessed silently: every scene must also stay within a stated mean error
//! of the f64 ray-cast reference (an independent computation), checked on
//! every run. To re-record after a deliberate change:
//! `HISPLAT_BLESS=1 cargo test --release --test golden`, then review the diff
//! of `tests/data/golden.txt`.

mod common;

use common::*;
use hisplat_core::{Camera, Method, Num, Q16};
use hisplat_core::{Samples, Scene, Volume};
use hisplat_host::scene::{parse_tf, reference_of, ripples_scene, SMOOTH_SURFACE_TF};

const METHODS: [(Method, &str, f64); 5] = [
    // (method, name, bound on the mean error against the f64 reference:
    // the largest error measured over the method's 36 scenes when the
    // goldens were recorded, plus about 30 %)
    (Method::Raycast, "raycast", 0.5),           // measured 0.31
    (Method::Standard, "standard", 24.0),        // 18.5 (axis view, shaded)
    (Method::Fast, "fast", 6.0),                 // 4.70
    (Method::Complete, "complete", 6.0),         // 4.69
    (Method::Intermediate, "intermediate", 2.5), // 1.87
];

fn fnv1a(bytes: &[u8]) -> u32 {
    bytes.iter().fold(0x811c_9dc5u32, |h, &b| {
        (h ^ b as u32).wrapping_mul(0x0100_0193)
    })
}

fn render_sum<N: Num>(s: &Scene, vol: Volume) -> (u32, hisplat_host::Rendered) {
    let r = render_tiles::<N>(s, vol, &[full_frame(s)]);
    (fnv1a(&r.image.rgb), r)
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
    let mut lines = Vec::new();
    let mut checked = 0;
    for (method, name, bound) in METHODS {
        for (view, az, el) in [
            ("axis", 0.0, 0.0),
            ("diagonal", 45.0, 35.264_389_682_754_654),
        ] {
            for mode in ["shaded", "unshaded", "xray"] {
                for (samples, vol) in [
                    ("u8", Volume::new(Samples::U8(&u8s), ph.dims).unwrap()),
                    ("u16", Volume::new(Samples::U16(&u16s), ph.dims).unwrap()),
                    ("f32", Volume::new(Samples::F32(&ph.data), ph.dims).unwrap()),
                ] {
                    let mut s = ripples_scene(method, 32, 32);
                    s.transfer = parse_tf(SMOOTH_SURFACE_TF).unwrap();
                    s.camera = Camera {
                        azimuth: az,
                        elevation: el,
                        zoom: 1.3,
                    };
                    s.step = 0.5;
                    s.slices = 2;
                    match mode {
                        "unshaded" => s.shading = None,
                        "xray" => s.absorption_only = true,
                        _ => {}
                    }
                    let reference = render_tiles::<f64>(&reference_of(&s), vol, &[full_frame(&s)]);
                    for numeric in ["f32", "fixed"] {
                        let (sum, r) = if numeric == "f32" {
                            render_sum::<f32>(&s, vol)
                        } else {
                            render_sum::<Q16>(&s, vol)
                        };
                        let e = error(&r, &reference).mean_abs;
                        assert!(
                            e <= bound,
                            "{name} {view} {mode} {samples} {numeric}: error {e} > {bound}"
                        );
                        checked += 1;
                        lines.push(format!(
                            "{name} {view} {mode} {samples} {numeric} {sum:08x}"
                        ));
                    }
                }
            }
        }
    }
    assert_eq!(checked, 5 * 2 * 3 * 3 * 2);
    let text = lines.join("\n") + "\n";
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/golden.txt");
    if std::env::var_os("HISPLAT_BLESS").is_some() {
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
