//! Draws the ripples phantom tile by tile into a simulated 240×240 Rgb565
//! display (embedded-graphics-simulator, no SDL) with the core's
//! `draw_tile` — the drawing code the firmware uses — and saves it as PNG.
//!
//! `cargo run --release -p hisplat-host --example display -- display.png`

use embedded_graphics::pixelcolor::Rgb565;
use embedded_graphics::prelude::Size;
use embedded_graphics_simulator::{OutputSettingsBuilder, SimulatorDisplay};
use hisplat_core::{draw_tile, Frame, Method, Plan, Rect, Samples, Volume};
use hisplat_host::{phantom, scene::ripples_scene};

fn main() -> Result<(), String> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "display.png".into());
    let ph = phantom::ripples(41);
    let vol = Volume::new(Samples::F32(&ph.data), ph.dims).map_err(|e| e.to_string())?;
    let scene = ripples_scene(Method::Complete, 240, 240);
    let plan = Plan::new(&scene, vol.dims(), vol.spacing()).map_err(|e| e.to_string())?;
    let rows = 16;
    let m = plan.memory(240, rows).map_err(|e| e.to_string())?;
    let mut tables = vec![0f32; m.tables()];
    let mut work = vec![0f32; m.work()];
    let frame = Frame::new(&plan, vol, &mut tables).map_err(|e| e.to_string())?;
    let mut display = SimulatorDisplay::<Rgb565>::new(Size::new(240, 240));
    for y in (0..240).step_by(rows as usize) {
        let tile = Rect::new(0, y, 240, rows.min(240 - y));
        draw_tile(&frame, tile, &mut work, &mut display).map_err(|e| e.to_string())?;
    }
    display
        .to_rgb_output_image(&OutputSettingsBuilder::new().build())
        .save_png(&out)
        .map_err(|e| format!("{out}: {e}"))?;
    eprintln!("{out}: 240x240 Rgb565, {} tiles of {rows} rows", 240 / rows);
    Ok(())
}
