//! Bit-exactness across instruction sets: the host renders the firmware's
//! scenes with the same core code and must produce the checksums and
//! counters the firmware printed under QEMU (Cortex-M4F), recorded in
//! `firmware-example/expected.txt`. CI runs the firmware and compares its
//! output with the same file, so host and device are tied together.

use embedded_graphics_core::pixelcolor::raw::RawU16;
use embedded_graphics_core::pixelcolor::{Rgb565, Rgb888};
use embedded_graphics_core::prelude::RawData;
use hisplat_core::sparse::Sparse;
use hisplat_core::wavelet::Wavelet;
use hisplat_core::{to_rgb8, Fast32, Frame, Method, Num, Plan, Samples, Scene, Stats, Volume, Q16};
use hisplat_host::metrics::compare_values;
use hisplat_host::scene::reference_of;
use hisplat_host::wavelets::{compress, Drop};

#[allow(dead_code)]
mod scenes {
    include!("../firmware-example/src/scenes.rs");
}

/// The line the firmware prints for a scene (without the device-only
/// instruction count).
fn render<N: Num>(name: &str) -> String {
    let scene = if name.starts_with("c ") {
        scenes::wavelet_scene()
    } else {
        scenes::ripples_scene()
    };
    render_image::<N>(&format!("scene {name}"), &scene).0
}

/// What the firmware prints for `scene` under `label` (checksum of the
/// framebuffer it leaves, counters), and the scene's 8-bit image.
fn render_image<N: Num>(label: &str, scene: &Scene) -> (String, Vec<u8>) {
    let mut volume = vec![0u8; scenes::N * scenes::N * scenes::N];
    scenes::ripples_u8(&mut volume);
    let vol = Volume::new(Samples::U8(&volume), [scenes::N; 3]).unwrap();
    let wavelet = scene.method == Method::Wavelet;
    let plan = Plan::new(scene, vol.dims(), vol.spacing()).unwrap();
    let m = plan.memory(scenes::TILE[0], scenes::TILE[1]).unwrap();
    let mut tables = vec![N::ZERO; m.tables()];
    let mut work = vec![N::ZERO; m.work()];
    let frame = if wavelet {
        Frame::wavelet(&plan, Sparse::parse(scenes::HWV).unwrap(), &mut tables).unwrap()
    } else {
        Frame::new(&plan, vol, &mut tables).unwrap()
    };
    let mut fb = vec![0u16; (scenes::SIZE * scenes::SIZE) as usize];
    let (w, h) = (scene.width, scene.height);
    let mut rgb = vec![0u8; 3 * (w * h) as usize];
    let mut stats = Stats {
        saturations: frame.setup_saturations() as u64,
        ..Stats::default()
    };
    for tile in scenes::tiles(scene) {
        stats += frame
            .render_tile(tile, &mut work, |x, y, c| {
                let [r, g, b] = to_rgb8(c);
                rgb[3 * (y * w + x) as usize..][..3].copy_from_slice(&[r, g, b]);
                let px = Rgb565::from(Rgb888::new(r, g, b));
                fb[(y * scenes::SIZE + x) as usize] = RawU16::from(px).into_inner();
            })
            .unwrap();
    }
    let line = format!(
        "{label}: fnv1a {:08x} splats {} sheet_samples {} saturations {}",
        scenes::fnv1a(fb.iter().flat_map(|p| p.to_le_bytes())),
        stats.splats,
        stats.sheet_samples,
        stats.saturations
    );
    (line, rgb)
}

#[test]
fn host_renders_the_bytes_the_firmware_printed() {
    let expected: Vec<&str> = include_str!("../firmware-example/expected.txt")
        .lines()
        .collect();
    // Every firmware scene, in the order the firmware prints them.
    let host = [
        render::<Q16>("a (complete, tent, fixed)"),
        render::<f32>("b (complete, tent, f32)"),
        render::<Fast32>("b' (complete, tent, f32 + micromath)"),
        render::<Q16>("c (wavelet from flash, fixed)"),
    ];
    assert_eq!(expected, host);
}

/// Scene (c)'s flash image is what the host's `compress` writes, so the
/// committed bytes cannot drift from the code.
#[test]
fn the_flash_volume_is_the_hosts_compression() {
    let p = hisplat_host::phantom::ripples(32);
    let data: Vec<f64> = p.data.iter().map(|&v| v as f64).collect();
    let (bytes, r) = compress(p.dims, &data, Wavelet::BSpline2, 3, Drop::Keep(0.05)).unwrap();
    assert!(r.retained <= 0.05);
    assert!(
        bytes == scenes::HWV,
        "re-run the command in scenes::HWV's docs"
    );
}

/// Mean error (0–255) of `rgb`, an image of `scene`, against the f64
/// ray-cast reference of the scene.
fn error_against_reference(scene: &Scene, rgb: &[u8]) -> f64 {
    let mut volume = vec![0u8; scenes::N * scenes::N * scenes::N];
    scenes::ripples_u8(&mut volume);
    let vol = Volume::new(Samples::U8(&volume), [scenes::N; 3]).unwrap();
    let s = reference_of(scene);
    let plan = Plan::new(&s, vol.dims(), vol.spacing()).unwrap();
    let reference = hisplat_host::render::<f64>(&plan, vol, &[plan.full_frame()], 2)
        .unwrap()
        .image
        .rgb;
    let grey = |v: &u8| *v as f64;
    compare_values(rgb.iter().map(grey), reference.iter().map(grey)).mean_abs
}

/// The math-backend trade of the firmware scene, measured on the host (the
/// device renders the same bytes): mean error of each numeric type against
/// the f64 ray-cast reference.
#[test]
fn math_backends_against_the_f64_reference() {
    let a = scenes::ripples_scene();
    let err = |rgb: Vec<u8>| error_against_reference(&a, &rgb);
    let (fixed, f32_, fast) = (
        err(render_image::<Q16>("a", &a).1),
        err(render_image::<f32>("b", &a).1),
        err(render_image::<Fast32>("b'", &a).1),
    );
    eprintln!(
        "mean error vs f64 reference: fixed {fixed:.3}, f32 {f32_:.3}, f32 + micromath {fast:.3}"
    );
    assert!(
        (fixed - f32_).abs() < 0.05,
        "fixed point tracks f32: {fixed} vs {f32_}"
    );
    assert!(
        fast >= f32_ - 0.05 && fast < f32_ + 5.0,
        "micromath: {fast} vs {f32_}"
    );
}

/// The device's knob table (firmware built with `knobs`; `knobs.sh`, CI):
/// the firmware's frames are the host's (`firmware-example/knobs.txt`), and
/// what each knob costs in accuracy — the mean error against the f64
/// ray-cast reference of the same scene — measured here.
#[test]
fn knob_frames_are_the_firmwares_and_cost_what_they_say() {
    let expected: Vec<&str> = include_str!("../firmware-example/knobs.txt")
        .lines()
        .collect();
    let mut lines = Vec::new();
    let mut images = Vec::new();
    for (name, scene) in scenes::knobs() {
        let (line, rgb) = render_image::<Q16>(&format!("knob {name}"), &scene);
        let e = error_against_reference(&scene, &rgb);
        eprintln!("knob {name}: mean error {e:.3} against its f64 reference");
        lines.push(line);
        images.push(rgb);
    }
    assert_eq!(expected, lines);
    // Early termination leaves less than `t` of the light behind a pixel,
    // and no sample is brighter than ambient + diffuse + specular: the
    // terminated frame is within that much (and the rounding) of (a).
    let [(_, a), (_, early), ..] = scenes::knobs();
    let sh = a.shading.unwrap();
    let bound = early.early_termination * (sh.ambient + sh.diffuse + sh.specular) * 255.0 + 1.0;
    let worst = images[0]
        .iter()
        .zip(&images[1])
        .map(|(&x, &y)| x.abs_diff(y))
        .max();
    assert!(
        worst.is_some_and(|w| (w as f32) <= bound),
        "early termination moved a pixel by {worst:?} > {bound}"
    );
}
