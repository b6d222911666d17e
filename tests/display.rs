//! The simulated display (embedded-graphics-simulator, headless) drawn tile
//! by tile with `draw_tile` holds exactly the core's image converted to
//! Rgb565.

mod common;

use common::*;
use embedded_graphics::pixelcolor::{Rgb565, Rgb888};
use embedded_graphics::prelude::{Point, Size};
use embedded_graphics_simulator::SimulatorDisplay;
use hisplat_core::{draw_tile, Frame, Method, Plan, Rect, Samples, Volume};
use hisplat_host::scene::ripples_scene;

#[test]
fn simulated_display_equals_the_image_in_rgb565() {
    let ph = ripples(25);
    let vol = Volume::new(Samples::F32(&ph.data), ph.dims).unwrap();
    let scene = ripples_scene(Method::Complete, 60, 48);
    let image = render_tiles::<f32>(&scene, vol, &[Rect::new(0, 0, 60, 48)]).image;
    let plan = Plan::new(&scene, vol.dims(), vol.spacing()).unwrap();
    let m = plan.memory(60, 5).unwrap();
    let mut tables = vec![0f32; m.tables()];
    let mut work = vec![0f32; m.work()];
    let frame = Frame::new(&plan, vol, &mut tables).unwrap();
    let mut display = SimulatorDisplay::<Rgb565>::new(Size::new(60, 48));
    for y in (0..48).step_by(5) {
        draw_tile(
            &frame,
            Rect::new(0, y, 60, 5u32.min(48 - y)),
            &mut work,
            &mut display,
        )
        .unwrap();
    }
    let mut lit = 0;
    for y in 0..48 {
        for x in 0..60 {
            let i = 3 * (y * 60 + x) as usize;
            let want = Rgb565::from(Rgb888::new(
                image.rgb[i],
                image.rgb[i + 1],
                image.rgb[i + 2],
            ));
            assert_eq!(display.get_pixel(Point::new(x, y)), want, "({x}, {y})");
            lit += (image.rgb[i] > 0) as usize;
        }
    }
    assert!(lit > 100, "the scene shows something");
}
