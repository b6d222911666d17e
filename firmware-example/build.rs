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
    // Buffers sized for the scenes built (cargo features): the larger of each.
    let on = |f: &str| env::var_os(format!("CARGO_FEATURE_{f}")).is_some();
    let mut built = Vec::new();
    if on("SCENE_A") || on("SCENE_B") {
        built.push(scenes::ripples_scene());
    }
    if on("KNOBS") {
        built.extend(scenes::knobs().map(|(_, scene)| scene));
    }
    if on("SCENE_C") {
        built.push(scenes::wavelet_scene());
    }
    let mut built: Vec<_> = built.into_iter().map(|s| (s, scenes::TILE)).collect();
    if on("SCENE_M") {
        built.push((scenes::magnified().1, scenes::COARSE_TILE));
    }
    let mem = built.iter().map(|(scene, tile)| {
        let plan = hisplat_core::Plan::new(scene, [scenes::N; 3], [1.0; 3]).expect("scene plans");
        plan.memory(tile[0], tile[1]).expect("memory")
    });
    let (tables, work) = mem.fold((0, 0), |(t, w), m| (t.max(m.tables()), w.max(m.work())));
    fs::write(
        out.join("sizes.rs"),
        format!(
            "/// Shared tables of the largest scene built (elements).\npub const TABLES: usize = {};\n\
             /// One tile's work buffer (elements).\npub const WORK: usize = {};\n",
            tables, work
        ),
    )
    .unwrap();
}
