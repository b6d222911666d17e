//! The command line's outputs beyond an 8-bit PNG: 16-bit PNGs and the
//! turntable (`--orbit N`: numbered frames and an animated PNG), checked
//! against plain renders.

mod common;

use common::{dir, hisplat, s};
use hisplat_host::Image;

/// Decodes a PNG's first image as 16-bit samples (8-bit ones widened).
fn samples16(path: &std::path::Path) -> (png::BitDepth, Vec<u16>) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    let v = match info.bit_depth {
        png::BitDepth::Sixteen => buf[..info.buffer_size()]
            .chunks_exact(2)
            .map(|c| u16::from_be_bytes([c[0], c[1]]))
            .collect(),
        _ => buf[..info.buffer_size()]
            .iter()
            .map(|&b| b as u16 * 257)
            .collect(),
    };
    (info.bit_depth, v)
}

#[test]
fn sixteen_bit_pngs_refine_the_eight_bit_image() {
    let d = dir("bits");
    let (p8, p16) = (d.join("a.png"), d.join("b.png"));
    assert!(hisplat(&["render", "--size", "24x16", "-o", s(&p8)]));
    assert!(hisplat(&[
        "render",
        "--size",
        "24x16",
        "--bits",
        "16",
        "-o",
        s(&p16)
    ]));
    let ((d8, v8), (d16, v16)) = (samples16(&p8), samples16(&p16));
    assert_eq!((d8, d16), (png::BitDepth::Eight, png::BitDepth::Sixteen));
    // Both quantise the same linear colours: within one 8-bit step.
    let worst = v8
        .iter()
        .zip(&v16)
        .map(|(&a, &b)| (a as i32 - b as i32).abs())
        .max()
        .unwrap();
    assert!(worst <= 257, "{worst}");
    assert!(
        v16.iter().any(|v| v % 257 != 0),
        "16 bits carry finer steps"
    );
    assert!(!hisplat(&[
        "render",
        "--bits",
        "12",
        "-o",
        s(&d.join("c.png"))
    ]));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn the_orbits_first_frame_is_the_plain_render() {
    let d = dir("orbit");
    let plain = d.join("plain.png");
    let turn = d.join("turn.png");
    let view = ["--size", "20x20", "--azimuth", "30"];
    assert!(hisplat(
        &[&["render"][..], &view, &["-o", s(&plain)]].concat()
    ));
    assert!(hisplat(
        &[&["render"][..], &view, &["--orbit", "4", "-o", s(&turn)]].concat()
    ));
    let frame = |k: u32| Image::read_png(&d.join(format!("turn-{k:03}.png"))).unwrap();
    let first = Image::read_png(&plain).unwrap();
    assert_eq!(frame(0), first);
    // A quarter turn further is the plain render at azimuth 120.
    let quarter = d.join("q.png");
    assert!(hisplat(&[
        "render",
        "--size",
        "20x20",
        "--azimuth",
        "120",
        "-o",
        s(&quarter)
    ]));
    assert_eq!(frame(1), Image::read_png(&quarter).unwrap());
    assert_ne!(frame(1), frame(0));
    // The animation holds the four frames; its first one is frame 0.
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&turn).unwrap()));
    let r = dec.read_info().unwrap();
    assert_eq!(r.info().animation_control().map(|a| a.num_frames), Some(4));
    assert_eq!(Image::read_png(&turn).unwrap(), first);
    std::fs::remove_dir_all(&d).ok();
}

/// The opacity a frame reports is `1 - T`, measured independently: the
/// background shows through by `T`, so the same frame over white minus
/// over black is `T` in every channel. The RGBA PNG carries it as alpha.
#[test]
fn rgba_alpha_is_the_frames_opacity() {
    use hisplat_core::{Plan, Samples, Volume};
    let ph = hisplat_host::phantom::ripples(16);
    let vol = Volume::new(Samples::F32(&ph.data), ph.dims).unwrap();
    let over = |bg: [f32; 3]| {
        let mut s = hisplat_host::scene::ripples_scene(hisplat_core::Method::Complete, 24, 20);
        s.background = bg;
        let plan = Plan::new(&s, vol.dims(), vol.spacing()).unwrap();
        hisplat_host::render::<f32>(&plan, vol, &[plan.full_frame()], 2).unwrap()
    };
    let (black, white) = (over([0.0; 3]), over([1.0; 3]));
    assert_eq!(black.alpha, white.alpha);
    for ((b, w), a) in black.linear.iter().zip(&white.linear).zip(&black.alpha) {
        for c in 0..3 {
            assert!(((w[c] - b[c]) - (1.0 - a)).abs() < 1e-6, "{b:?} {w:?} {a}");
        }
    }
    assert!(black.alpha.iter().any(|&a| a > 0.5) && black.alpha.iter().any(|&a| a < 0.01));
    // The PNG's alpha channel against the command line's own frames over
    // black and over white (16 bits: quantisation well below the check).
    let d = dir("alpha");
    let png_of = |extra: &[&str], name: &str| {
        let p = d.join(name);
        let base = ["render", "--size", "24x20", "--bits", "16", "-o", s(&p)];
        assert!(hisplat(&[&base[..], extra].concat()));
        samples16(&p).1
    };
    let rgba = png_of(&["--alpha"], "a.png");
    let black = png_of(&["--background", "0,0,0"], "b.png");
    let white = png_of(&["--background", "1,1,1"], "w.png");
    assert_eq!(rgba.len(), 4 * 24 * 20);
    let mut checked = 0;
    for (i, px) in rgba.chunks_exact(4).enumerate() {
        // T in 16-bit units, from a channel that over white did not clip.
        let Some(c) = (0..3).find(|&c| white[3 * i + c] < 65535) else {
            continue;
        };
        let t = white[3 * i + c] as i32 - black[3 * i + c] as i32;
        let want = 65535 - t;
        let got = px[3] as i32;
        assert!((got - want).abs() <= 2, "pixel {i}: {got} vs {want}");
        checked += 1;
    }
    assert!(checked > 150, "{checked}");
    assert!(rgba.chunks_exact(4).any(|p| p[3] > 40000) && rgba.chunks_exact(4).any(|p| p[3] == 0));
    std::fs::remove_dir_all(&d).ok();
}

/// `--pan X,Y` moves the picture by whole pixels: ray casting's pixels
/// are exactly the unpanned ones shifted (the same ray positions), the
/// splatting methods' within rounding of the warp.
#[test]
fn pan_shifts_the_picture() {
    let d = dir("pan");
    for (method, tolerance) in [("raycast", 0), ("complete", 1)] {
        let (p0, p1) = (d.join("p0.png"), d.join("p1.png"));
        let args = ["render", "--size", "40x30", "--method", method];
        assert!(hisplat(&[&args[..], &["-o", s(&p0)]].concat()));
        assert!(hisplat(
            &[&args[..], &["--pan", "5,-3", "-o", s(&p1)]].concat()
        ));
        let (a, b) = (Image::read_png(&p0).unwrap(), Image::read_png(&p1).unwrap());
        assert_ne!(a, b);
        let mut worst = 0;
        for y in 3..30 {
            for x in 0..35 {
                let (i, j) = (3 * (y * 40 + x), 3 * ((y - 3) * 40 + x + 5));
                for c in 0..3 {
                    worst = worst.max((a.rgb[i + c] as i32 - b.rgb[j + c] as i32).abs());
                }
            }
        }
        assert!(worst <= tolerance, "{method}: {worst}");
    }
    assert!(!hisplat(&[
        "render",
        "--pan",
        "nan,0",
        "-o",
        s(&d.join("x.png"))
    ]));
    std::fs::remove_dir_all(&d).ok();
}

/// A scene file written with flags that stand in for others (`--view`
/// for `--azimuth`/`--elevation`; `--tf`, whose rival `--tf-points` has no
/// default) replays to the same image: no default is written beside them.
#[test]
fn scene_files_with_superseding_flags_replay() {
    let d = dir("replay");
    let (a, b, json) = (d.join("a.png"), d.join("b.png"), d.join("s.json"));
    assert!(hisplat(&[
        "render",
        "--view",
        "left",
        "--tf",
        "mri-head",
        "--size",
        "24x24",
        "-o",
        s(&a),
        "--write-json",
        s(&json),
    ]));
    let text = std::fs::read_to_string(&json).unwrap();
    assert!(
        !text.contains("tf-points") && !text.contains("azimuth"),
        "{text}"
    );
    assert!(hisplat(&["render", "--json", s(&json), "-o", s(&b)]));
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    std::fs::remove_dir_all(&d).ok();
}

/// `--render-size` renders the scene at the smaller size (with `--pan`
/// scaled to it) and writes its bilinear magnification: the bytes of the
/// small render magnified by `Image::magnified`, whose geometry the core's
/// `magnify` tests check against f64 interpolation. The orbit's frames are
/// magnified too, and the flags it cannot serve are refused.
#[test]
fn render_size_magnifies_the_smaller_render() {
    let d = dir("render-size");
    let (small, big) = (d.join("small.png"), d.join("big.png"));
    // A render of this view at `size` with `extra` flags into `out`.
    let render = |size: &str, extra: &[&str], out: &std::path::Path| {
        let view = ["--azimuth", "40", "--elevation", "25", "--size", size];
        hisplat(&[&["render"][..], &view, extra, &["-o", s(out)]].concat())
    };
    let magnified = ["--render-size", "30x20", "--pan", "7.5,-5"];
    assert!(render("30x20", &["--pan", "3,-2"], &small));
    assert!(render("75x50", &magnified, &big));
    let (small, big) = (
        Image::read_png(&small).unwrap(),
        Image::read_png(&big).unwrap(),
    );
    assert_eq!((big.width, big.height), (75, 50));
    assert_eq!(big, small.magnified((75, 50), 1).unwrap());
    // In bands on several threads: the same bytes.
    for threads in [2, 3, 7, 64] {
        assert_eq!(small.magnified((75, 50), threads).unwrap(), big);
    }
    // Sizes the core refuses are errors, not panics, on any thread count.
    for (size, threads) in [((0, 50), 2), ((75, 0), 1), ((75, 0), 3)] {
        assert!(small.magnified(size, threads).is_err());
    }
    // The panned volume is off centre: a wrong pan scale would move it.
    let unpanned = d.join("unpanned.png");
    assert!(render("75x50", &magnified[..2], &unpanned));
    assert_ne!(Image::read_png(&unpanned).unwrap(), big);
    // An orbit's frames are the magnified renders of its views.
    let turn = d.join("turn.png");
    assert!(render(
        "75x50",
        &[&magnified[..], &["--orbit", "2"]].concat(),
        &turn
    ));
    assert_eq!(Image::read_png(&d.join("turn-000.png")).unwrap(), big);
    let refused = |extra: &[&str]| {
        let x = d.join("x.png");
        let args = [&["render", "--size", "16x16"][..], extra, &["-o", s(&x)]].concat();
        !hisplat(&args) && !x.exists()
    };
    assert!(!refused(&["--render-size", "8x8"]));
    std::fs::remove_file(d.join("x.png")).unwrap();
    assert!(refused(&["--render-size", "8x8", "--bits", "16"]));
    assert!(refused(&["--render-size", "8x8", "--alpha"]));
    assert!(refused(&["--render-size", "0x8"]));
    // An output past the largest side is refused before any work (a
    // 40000² image from an 8² render was an abort); the largest renders,
    // so the side is what refuses. (Its memory budget: tests/reliability.rs,
    // where a budget set for one run cannot reach other tests.)
    let x = d.join("x.png");
    let wide = |size: &str| {
        let args = [
            "render",
            "--size",
            size,
            "--render-size",
            "8x8",
            "-o",
            s(&x),
        ];
        let written = hisplat(&args) && x.exists();
        std::fs::remove_file(&x).ok();
        written
    };
    assert!(wide("32768x8"));
    assert!(!wide("32769x8"));
    assert!(!wide("40000x40000"));
    assert!(!hisplat(&[
        "tradeoff",
        "--render-size",
        "8x8",
        "-o",
        s(&d.join("sweep"))
    ]));
    std::fs::remove_dir_all(&d).ok();
}
