//! The core's entry points with arbitrary scenes, volumes and buffer
//! lengths: `Plan::new`, `Plan::memory`, `Frame::new` and `render_tile`
//! return a typed error or an image whose colours are finite — no panic,
//! whatever the numbers (NaN, infinities, zero sizes, short buffers) — and
//! the volume's brick summary changes no bit of it (empty-space skipping
//! is exact).
#![no_main]

use arbitrary::Arbitrary;
use hisplat_core::{
    Bricks, Camera, Classify, ControlPoint, Frame, Kernel, Method, Num, Plan, Rect, Samples, Scene,
    Shading, Splat, TransferFunction, Volume, Warp, Q16,
};
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
struct Case {
    method: u8,
    kernel: u8,
    fixed: bool,
    dims: [u8; 3],
    spacing: [f64; 3],
    samples: Vec<u16>,
    camera: (f64, f64, f64),
    size: (u8, u8),
    tile: (u8, u8, u8, u8),
    step: f64,
    slices: u8,
    sheet_res: u8,
    points: Vec<(f32, [f32; 3], f32)>,
    shaded: bool,
    offset: f32,
    absorption_only: bool,
    per_voxel: bool,
    classify_sheet: bool,
    preintegration: u8,
    early_termination: f32,
    lut_len: u16,
    footprint_res: u8,
    short_tables: u16,
    short_work: u16,
    warp_once: bool,
    stride: u8,
}

/// The tile's colours with `vol` (`None` when a buffer or a plan refuses).
fn colours<N: Num>(c: &Case, scene: &Scene, vol: Volume) -> Option<Vec<[u32; 3]>> {
    let plan = Plan::new(scene, vol.dims(), vol.spacing()).ok()?;
    let (x, y, w, h) = c.tile;
    let tile = Rect::new(x as u32, y as u32, w as u32, h as u32);
    let m = plan.memory(tile.w.max(1), tile.h.max(1)).ok()?;
    if m.tables() + m.work() > 1 << 22 {
        return None;
    }
    // Buffers as needed, or short by an arbitrary amount.
    let mut tables = vec![N::ZERO; m.tables().saturating_sub(c.short_tables as usize % 3)];
    let mut work = vec![N::ZERO; m.work().saturating_sub(c.short_work as usize % 3)];
    let frame = Frame::new(&plan, vol, &mut tables).ok()?;
    let mut out = Vec::new();
    frame
        .render_tile(tile, &mut work, |_, _, rgb| {
            assert!(rgb.iter().all(|v| v.is_finite()), "colour {rgb:?}");
            out.push(rgb.map(f32::to_bits));
        })
        .ok()?;
    Some(out)
}

fn run<N: Num>(c: &Case, scene: &Scene, vol: Volume) {
    let plain = colours::<N>(c, scene, vol);
    let mut summary = vec![[0f32; 2]; Bricks::len(vol.dims())];
    let Ok(bricks) = Bricks::build(&vol, &mut summary) else {
        return;
    };
    let Ok(skipping) = vol.with_bricks(bricks) else {
        return;
    };
    assert_eq!(
        plain,
        colours::<N>(c, scene, skipping),
        "bricks changed the image"
    );
}

fuzz_target!(|c: Case| {
    // Up to three bricks a side.
    let dims = c.dims.map(|d| d as usize % 19);
    let n: usize = dims.iter().product();
    // Short sample lists repeat, so most inputs reach the renderer.
    let samples: Vec<u16> = (0..n)
        .map(|i| {
            c.samples
                .get(i % c.samples.len().max(1))
                .copied()
                .unwrap_or(0)
        })
        .collect();
    let Ok(vol) = Volume::new(Samples::U16(&samples), dims) else {
        return;
    };
    let Ok(vol) = vol.with_spacing(c.spacing) else {
        return;
    };
    let pts: Vec<ControlPoint> = c
        .points
        .iter()
        .take(8)
        .map(|&(density, rgb, alpha)| ControlPoint {
            density,
            rgb,
            alpha,
        })
        .collect();
    // An invalid list is refused (that is tested); fall back to a valid
    // ramp with the first point's colour and opacity to go on.
    let tf = TransferFunction::new(&pts).unwrap_or_else(|_| {
        let (rgb, alpha) = c.points.first().map_or(([1.0; 3], 0.5), |p| (p.1, p.2));
        let at = |density, alpha| ControlPoint {
            density,
            rgb,
            alpha,
        };
        TransferFunction::new(&[at(0.0, 0.0), at(1.0, alpha)])
            .or_else(|_| TransferFunction::new(&[at(0.0, 0.0), at(1.0, 0.5)]))
            .unwrap_or_else(|_| {
                let plain = |density, alpha| ControlPoint {
                    density,
                    rgb: [1.0; 3],
                    alpha,
                };
                TransferFunction::new(&[plain(0.0, 0.0), plain(1.0, 0.5)]).expect("a valid ramp")
            })
    });
    let methods = Method::ON_SAMPLES;
    let method = match methods[c.method as usize % methods.len()] {
        Method::Raycast { .. } => Method::Raycast { step: c.step },
        Method::Intermediate { .. } => Method::Intermediate {
            slices: c.slices as u32,
        },
        Method::Standard { .. } => Method::Standard {
            footprint_res: c.footprint_res as u32,
        },
        m => m,
    };
    let mut s = Scene::new(method, tf);
    s.kernel = Kernel::ALL[c.kernel as usize % Kernel::ALL.len()];
    s.camera = Camera {
        azimuth: c.camera.0,
        elevation: c.camera.1,
        zoom: c.camera.2,
        pan: [0.0; 2],
        roll: 0.0,
    };
    s.width = c.size.0 as u32;
    s.height = c.size.1 as u32;
    s.sheet_res = c.sheet_res as u32;
    // Scene::new is unshaded: the input decides (and every shaded path
    // is reachable).
    s.shading = c.shaded.then(|| Shading {
        offset: c.offset,
        ..Shading::default()
    });
    s.absorption_only = c.absorption_only;
    if c.per_voxel {
        s.splat = Splat::PerVoxel;
    }
    if c.classify_sheet {
        s.classify = Classify::Sheet;
    }
    s.preintegration = (c.preintegration > 0).then_some(c.preintegration as u32);
    s.early_termination = c.early_termination;
    s.lut_len = c.lut_len as u32;
    // 0 and 9 are refused, as a stride for a method without slabs is.
    s.stride = (c.stride % 10) as u32;
    if c.warp_once {
        s.warp = Warp::Once;
    }
    if c.fixed {
        run::<Q16>(&c, &s, vol);
    } else {
        run::<f32>(&c, &s, vol);
    }
});
