//! Bit-exactness across instruction sets: the host renders the firmware's
//! scenes with the same core code and must produce the checksums and
//! counters the firmware printed under QEMU (Cortex-M4F), recorded in
//! `firmware-example/expected.txt`. CI runs the firmware and compares its
//! output with the same file, so host and device are tied together.

use embedded_graphics_core::pixelcolor::raw::RawU16;
use embedded_graphics_core::pixelcolor::{Rgb565, Rgb888};
use embedded_graphics_core::prelude::RawData;
use hisplat_core::{to_rgb8, Frame, Num, Plan, Rect, Samples, Stats, Volume, Q16};

#[allow(dead_code)]
mod scenes {
    include!("../firmware-example/src/scenes.rs");
}

/// The line the firmware prints for a scene (without the device-only
/// instruction count).
fn render<N: Num>(name: &str) -> String {
    let mut volume = vec![0u8; scenes::N * scenes::N * scenes::N];
    scenes::ripples_u8(&mut volume);
    let vol = Volume::new(Samples::U8(&volume), [scenes::N; 3]).unwrap();
    let scene = scenes::ripples_scene();
    let plan = Plan::new(&scene, vol.dims(), vol.spacing()).unwrap();
    let m = plan.memory(scenes::SIZE, scenes::TILE_ROWS).unwrap();
    let mut tables = vec![N::ZERO; m.tables()];
    let mut work = vec![N::ZERO; m.work()];
    let frame = Frame::new(&plan, vol, &mut tables).unwrap();
    let mut fb = vec![0u16; (scenes::SIZE * scenes::SIZE) as usize];
    let mut stats = Stats {
        saturations: frame.setup_saturations() as u64,
        ..Stats::default()
    };
    for y in (0..scenes::SIZE).step_by(scenes::TILE_ROWS as usize) {
        let tile = Rect::new(0, y, scenes::SIZE, scenes::TILE_ROWS.min(scenes::SIZE - y));
        stats += frame
            .render_tile(tile, &mut work, |x, y, c| {
                let [r, g, b] = to_rgb8(c);
                let px = Rgb565::from(Rgb888::new(r, g, b));
                fb[(y * scenes::SIZE + x) as usize] = RawU16::from(px).into_inner();
            })
            .unwrap();
    }
    format!(
        "scene {name}: fnv1a {:08x} splats {} sheet_samples {} saturations {}",
        scenes::fnv1a(fb.iter().flat_map(|p| p.to_le_bytes())),
        stats.splats,
        stats.sheet_samples,
        stats.saturations
    )
}

#[test]
fn host_renders_the_bytes_the_firmware_printed() {
    let expected = include_str!("../firmware-example/expected.txt");
    let mut lines = expected.lines();
    assert_eq!(
        lines.next(),
        Some(render::<Q16>("a (complete, tent, fixed)").as_str())
    );
    assert_eq!(
        lines.next(),
        Some(render::<f32>("b (complete, tent, f32)").as_str())
    );
}
