//! Scene files (`--json`) and transfer-function files (`--tf F.json`) on
//! arbitrary text; a scene that reads is planned over a small volume and, if
//! its image is small, rendered.
#![no_main]

mod common;

use hisplat_core::{Frame, Plan, Samples, Volume};
use hisplat_host::cli::scene_from_json;
use hisplat_host::scene::load_tf;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = common::scratch("tf.json", data);
    let _ = load_tf(&path.to_string_lossy());
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(scene) = scene_from_json(text) else {
        return;
    };
    let samples: Vec<u8> = (0..125u32).map(|i| (i * 37 % 256) as u8).collect();
    let vol = Volume::new(Samples::U8(&samples), [5, 5, 5]).unwrap();
    let Ok(plan) = Plan::new(&scene, vol.dims(), vol.spacing()) else {
        return;
    };
    let (w, h) = (scene.width.min(16), scene.height.min(16));
    let Ok(m) = plan.memory(w, h) else { return };
    if u64::from(scene.width) * u64::from(scene.height) > 4096 || m.tables() + m.work() > 1 << 22 {
        return;
    }
    let mut tables = vec![0f32; m.tables()];
    let mut work = vec![0f32; m.work()];
    if let Ok(f) = Frame::new(&plan, vol, &mut tables) {
        let _ = f.render_tile(hisplat_core::Rect::new(0, 0, w, h), &mut work, |_, _, _| {});
    }
});
