//! The host's readers under a small memory budget: volume files of every
//! format, PNG images and `.hwv` volumes (decoded, and planned for a
//! render). Whatever a header claims, nothing may allocate past the budget
//! before refusing: libFuzzer's `-malloc_limit_mb` (fuzz/smoke.sh) turns
//! any single allocation beyond it into a failure, and overflow checks are
//! on (this crate's release profile).
#![no_main]

mod common;

use hisplat_core::sparse::Sparse;
use hisplat_core::{Method, Plan};
use hisplat_host::files::load;
use hisplat_host::scene::ripples_scene;
use hisplat_host::{budget, wavelets, Image};
use libfuzzer_sys::fuzz_target;

/// The budget the readers are held to (smoke.sh allows 4× per allocation).
const BUDGET: u64 = 64 << 20;

const EXTENSIONS: [&str; 6] = ["nii.gz", "nii", "nrrd", "mha", "npy", "png"];

fuzz_target!(|data: &[u8]| {
    budget::set(BUDGET);
    let Some((&pick, rest)) = data.split_first() else {
        return;
    };
    if pick as usize % (EXTENSIONS.len() + 1) == EXTENSIONS.len() {
        // A .hwv volume: decoded whole, and planned for wavelet splatting.
        let Ok(coeffs) = Sparse::parse(rest) else {
            return;
        };
        let _ = wavelets::decode(rest);
        let lv = hisplat_core::Levels::all(coeffs.wavelet(), coeffs.levels());
        let s = ripples_scene(Method::Wavelet(lv), 16, 16);
        if let Ok(plan) = Plan::new(&s, coeffs.dims(), [1.0; 3]) {
            let _ = hisplat_host::render::<f32>(&plan, coeffs, &[plan.full_frame()], 1);
        }
        return;
    }
    let ext = EXTENSIONS[pick as usize % (EXTENSIONS.len() + 1)];
    let path = common::scratch(&format!("b.{ext}"), rest);
    if ext == "png" {
        let _ = Image::read_png(&path);
    } else if let Ok(v) = load(&path, None) {
        let _ = v.densities(None);
    }
});
