//! Sizes the firmware's static buffers from the core's plan, so the
//! firmware holds exactly what the scene needs, fixed at compile time.

use std::{env, fs, path::PathBuf};

#[allow(dead_code)]
mod scenes {
    include!("src/scenes.rs");
}

fn main() {
    let out = PathBuf::from(env::var("OUT_DIR").unwrap());
    // cortex-m-rt's link.x includes memory.x from the linker search path.
    fs::copy("memory.x", out.join("memory.x")).unwrap();
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=src/scenes.rs");

    println!("cargo:rerun-if-changed=src/ripples32.hwv");
    // One pair of buffers serves every scene: the larger of each.
    let mem = [scenes::ripples_scene(), scenes::wavelet_scene()].map(|scene| {
        let plan = hisplat_core::Plan::new(&scene, [scenes::N; 3], [1.0; 3]).expect("scene plans");
        plan.memory(scenes::SIZE, scenes::TILE_ROWS)
            .expect("memory")
    });
    let (tables, work) = (
        mem.iter().map(|m| m.tables()).max().unwrap(),
        mem.iter().map(|m| m.work()).max().unwrap(),
    );
    fs::write(
        out.join("sizes.rs"),
        format!(
            "/// Shared tables of the largest scene (elements).\npub const TABLES: usize = {};\n\
             /// One tile's work buffer (elements).\npub const WORK: usize = {};\n",
            tables, work
        ),
    )
    .unwrap();
}
