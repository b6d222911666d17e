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
use hisplat_core::{to_rgb8, Fast32, Frame, Num, Plan, Samples, Stats, Volume, Q16};
use hisplat_host::metrics::compare_values;
use hisplat_host::scene::reference_of;
use hisplat_host::wavelets::{compress, Drop};

#[allow(dead_code)]
mod scenes {
    include!("../firmware-example/src/scenes.rs");
}

/// The line the firmware prints for a scene (without the device-only
/// instruction count), and the 8-bit image.
fn render<N: Num>(name: &str) -> String {
    render_image::<N>(name).0
}

fn render_image<N: Num>(name: &str) -> (String, Vec<u8>) {
    let mut volume = vec![0u8; scenes::N * scenes::N * scenes::N];
    scenes::ripples_u8(&mut volume);
    let vol = Volume::new(Samples::U8(&volume), [scenes::N; 3]).unwrap();
    let wavelet = name.starts_with("c ");
    let scene = if wavelet {
        scenes::wavelet_scene()
    } else {
        scenes::ripples_scene()
    };
    let plan = Plan::new(&scene, vol.dims(), vol.spacing()).unwrap();
    let m = plan.memory(scenes::TILE[0], scenes::TILE[1]).unwrap();
    let mut tables = vec![N::ZERO; m.tables()];
    let mut work = vec![N::ZERO; m.work()];
    let frame = if wavelet {
        Frame::wavelet(&plan, Sparse::parse(scenes::HWV).unwrap(), &mut tables).unwrap()
    } else {
        Frame::new(&plan, vol, &mut tables).unwrap()
    };
    let mut fb = vec![0u16; (scenes::SIZE * scenes::SIZE) as usize];
    let mut rgb = vec![0u8; 3 * fb.len()];
    let mut stats = Stats {
        saturations: frame.setup_saturations() as u64,
        ..Stats::default()
    };
    for tile in scenes::tiles() {
        stats += frame
            .render_tile(tile, &mut work, |x, y, c| {
                let [r, g, b] = to_rgb8(c);
                rgb[3 * (y * scenes::SIZE + x) as usize..][..3].copy_from_slice(&[r, g, b]);
                let px = Rgb565::from(Rgb888::new(r, g, b));
                fb[(y * scenes::SIZE + x) as usize] = RawU16::from(px).into_inner();
            })
            .unwrap();
    }
    let line = format!(
        "scene {name}: fnv1a {:08x} splats {} sheet_samples {} saturations {}",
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

/// The math-backend trade of the firmware scene, measured on the host (the
/// device renders the same bytes): mean error of each numeric type against
/// the f64 ray-cast reference.
#[test]
fn math_backends_against_the_f64_reference() {
    let mut volume = vec![0u8; scenes::N * scenes::N * scenes::N];
    scenes::ripples_u8(&mut volume);
    let vol = Volume::new(Samples::U8(&volume), [scenes::N; 3]).unwrap();
    let reference = {
        let s = reference_of(&scenes::ripples_scene());
        let plan = Plan::new(&s, vol.dims(), vol.spacing()).unwrap();
        hisplat_host::render::<f64>(&plan, vol, &[plan.full_frame()], 2)
            .unwrap()
            .image
            .rgb
    };
    let err = |rgb: &[u8]| {
        let grey = |v: &u8| *v as f64;
        compare_values(rgb.iter().map(grey), reference.iter().map(grey)).mean_abs
    };
    let (fixed, f32_, fast) = (
        err(&render_image::<Q16>("a").1),
        err(&render_image::<f32>("b").1),
        err(&render_image::<Fast32>("b'").1),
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
