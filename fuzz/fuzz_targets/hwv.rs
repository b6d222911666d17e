//! The `.hwv` reader on arbitrary bytes, and, when they parse, wavelet
//! splatting of them in place (both paths, f32 and Q15.16, a tiny image):
//! corrupt coefficients must give an error or an image, never a panic.
#![no_main]

use hisplat_core::sparse::Sparse;
use hisplat_core::{Frame, Levels, Method, Num, Plan, Rect, Splat, Q16};
use hisplat_host::scene::ripples_scene;
use libfuzzer_sys::fuzz_target;

fn render<N: Num>(plan: &Plan, coeffs: Sparse) {
    let Ok(m) = plan.memory(8, 4) else { return };
    if m.tables() + m.work() > 1 << 22 {
        return; // a legitimately huge plan; not what this target is for
    }
    let mut tables = vec![N::ZERO; m.tables()];
    let mut work = vec![N::ZERO; m.work()];
    if let Ok(f) = Frame::wavelet(plan, coeffs, &mut tables) {
        for tile in [Rect::new(0, 0, 8, 3), Rect::new(0, 3, 8, 1)] {
            let _ = f.render_tile(tile, &mut work, |_, _, c| {
                assert!(c.iter().all(|v| v.is_finite()), "colour {c:?}");
            });
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(coeffs) = Sparse::parse(data) else {
        return;
    };
    let dims = coeffs.dims();
    if dims.iter().product::<usize>() > 1 << 15 {
        return;
    }
    for (i, splat) in [Splat::Separable, Splat::PerVoxel].into_iter().enumerate() {
        let lv = Levels {
            wavelet: coeffs.wavelet(),
            levels: coeffs.levels(),
            lod_drop: data.len() as u32 % 3,
            band: data.len().is_multiple_of(5).then_some(0),
            // A window, some of them degenerate (the plan must refuse those).
            band_window: [
                -((data.len() % 7) as f32) * 0.1,
                (data.len() % 4) as f32 * 0.1,
            ],
        };
        let mut s = ripples_scene(Method::Wavelet(lv), 8, 4);
        s.splat = splat;
        let Ok(plan) = Plan::new(&s, dims, [1.0; 3]) else {
            return;
        };
        if i == 0 {
            render::<f32>(&plan, coeffs);
        } else {
            render::<Q16>(&plan, coeffs);
        }
    }
});
