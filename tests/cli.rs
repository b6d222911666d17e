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
