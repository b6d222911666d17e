//! Criterion benchmarks: every method on the ripples phantom (41³ → 256²),
//! kernels, f32 against fixed point, per-voxel against separable splatting,
//! a 128³ phantom → 512², and the floor: one multiply-add per sheet sample
//! per plane over the same sheet sizes; the MNI head (`data/mni.nii.gz`)
//! with and without its brick summary, and the summary's own cost. All
//! single-threaded, full frame, tables included.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use hisplat_core::{Bricks, Frame, Kernel, Method, Num, Plan, Samples, Scene, Splat, Volume, Q16};
use hisplat_host::phantom;
use hisplat_host::scene::ripples_scene;

fn frame<N: Num>(scene: &Scene, vol: Volume, tables: &mut Vec<N>, work: &mut Vec<N>) -> f32 {
    let plan = Plan::new(scene, vol.dims(), vol.spacing()).unwrap();
    let m = plan.memory(scene.width, scene.height).unwrap();
    tables.resize(m.tables(), N::ZERO);
    work.resize(m.work(), N::ZERO);
    let f = Frame::new(&plan, vol, tables).unwrap();
    let mut sum = 0.0;
    f.render_tile(plan.full_frame(), work, |_, _, c| sum += c[0])
        .unwrap();
    sum
}

fn bench_frame<N: Num>(c: &mut Criterion, group: &str, id: String, scene: &Scene, vol: Volume) {
    let mut g = c.benchmark_group(group);
    g.sample_size(10)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_millis(500));
    let (mut tables, mut work) = (Vec::<N>::new(), Vec::<N>::new());
    g.bench_function(BenchmarkId::from_parameter(id), |b| {
        b.iter(|| black_box(frame::<N>(scene, vol, &mut tables, &mut work)))
    });
    g.finish();
}

/// One multiply-add per sheet sample per plane (the sheet size of `scene`).
fn bench_floor(c: &mut Criterion, id: &str, scene: &Scene, dims: [usize; 3]) {
    let plan = Plan::new(scene, dims, [1.0; 3]).unwrap();
    let [w, h] = plan.sheet_size();
    let planes = plan.planes();
    let src = vec![0.5f32; w * h];
    let mut acc = vec![0f32; w * h];
    let mut g = c.benchmark_group("floor");
    g.sample_size(10).measurement_time(Duration::from_secs(2));
    g.bench_function(BenchmarkId::from_parameter(id), |b| {
        b.iter(|| {
            for p in 0..planes {
                let wgt = black_box(p as f32 * 1e-3);
                for (a, s) in acc.iter_mut().zip(&src) {
                    *a += wgt * *s;
                }
                black_box(&mut acc);
            }
        })
    });
    g.finish();
}

/// About one sheet sample per pixel: `ceil(voxel / pixel)`.
fn pixel_matched_k(scene: &Scene, dims: [usize; 3]) -> u32 {
    let plan = Plan::new(scene, dims, [1.0; 3]).unwrap();
    (1.0 / plan.pixel_size()).ceil() as u32
}

fn benches(c: &mut Criterion) {
    let ripples = phantom::ripples(41);
    let vol = Volume::new(Samples::F32(&ripples.data), ripples.dims).unwrap();
    let methods = [
        ("raycast", Method::RAYCAST),
        ("standard", Method::STANDARD),
        ("fast", Method::Fast),
        ("complete", Method::Complete),
        ("intermediate", Method::INTERMEDIATE),
    ];
    for (name, m) in methods {
        for (kname, k) in [("tent", Kernel::Tent), ("cubic", Kernel::Cubic)] {
            let mut s = ripples_scene(m, 256, 256);
            s.kernel = k;
            bench_frame::<f32>(c, "ripples41-256", format!("{name}/{kname}/f32"), &s, vol);
            if k == Kernel::Tent {
                bench_frame::<Q16>(c, "ripples41-256", format!("{name}/{kname}/fixed"), &s, vol);
            }
        }
    }
    for (name, m) in &methods[2..] {
        let mut s = ripples_scene(*m, 256, 256);
        s.splat = Splat::PerVoxel;
        bench_frame::<f32>(
            c,
            "ripples41-256",
            format!("{name}/tent/f32/per-voxel"),
            &s,
            vol,
        );
    }
    let mut unshaded = ripples_scene(Method::Complete, 256, 256);
    unshaded.shading = None;
    bench_frame::<f32>(
        c,
        "ripples41-256",
        "complete/tent/f32/unshaded".into(),
        &unshaded,
        vol,
    );
    // The floor at the sheet size of about one sample per pixel (the
    // thesis's sizing, k = 5 here); with the tent kernel and per-pixel
    // classification the automatic k is 1, so compare at that k too.
    let mut matched = unshaded.clone();
    matched.sheet_res = pixel_matched_k(&unshaded, ripples.dims);
    for shading in [false, true] {
        let mut s = matched.clone();
        s.shading = shading.then(Default::default);
        let id = format!(
            "complete/tent/f32/k{}/{}",
            s.sheet_res,
            if shading { "shaded" } else { "unshaded" }
        );
        bench_frame::<f32>(c, "ripples41-256", id, &s, vol);
    }
    bench_floor(c, "ripples41-256", &matched, ripples.dims);

    let big = phantom::ripples(128);
    let vol = Volume::new(Samples::F32(&big.data), big.dims).unwrap();
    for m in [Method::Complete, Method::Fast] {
        let mut s = ripples_scene(m, 512, 512);
        s.shading = None;
        bench_frame::<f32>(
            c,
            "ripples128-512",
            format!("{m:?}/tent/f32/unshaded").to_lowercase(),
            &s,
            vol,
        );
    }
    let mut s = ripples_scene(Method::Complete, 512, 512);
    s.shading = None;
    s.sheet_res = pixel_matched_k(&s, big.dims);
    bench_frame::<f32>(
        c,
        "ripples128-512",
        format!("complete/tent/f32/k{}/unshaded", s.sheet_res),
        &s,
        vol,
    );
    bench_floor(c, "ripples128-512", &s, big.dims);
}

/// The MNI head, lateral, unshaded, 256², early termination at 2^-10:
/// `fast` without and with the brick summary (the same image), and the
/// summary's build (once per volume) and the frame's classification of it.
fn head(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/mni.nii.gz");
    let Ok(loaded) = hisplat_host::files::load(&path, None) else {
        return;
    };
    let plain = loaded.volume(None).unwrap();
    let mut summary = vec![[0f32; 2]; Bricks::len(plain.dims())];
    Bricks::build(&plain, &mut summary).unwrap();
    let mut g = c.benchmark_group("mni-256");
    g.sample_size(10).measurement_time(Duration::from_secs(3));
    let mut scratch = summary.clone();
    g.bench_function("bricks/build", |b| {
        b.iter(|| black_box(Bricks::build(&plain, &mut scratch).is_ok()))
    });
    g.finish();
    let skipping = plain
        .with_bricks(Bricks::view(&summary, plain.dims()).unwrap())
        .unwrap();
    let mut s = ripples_scene(Method::Fast, 256, 256);
    s.transfer = hisplat_host::scene::parse_tf(
        "0,0,0,0,0;0.35,0,0,0,0;0.45,0.8,0.55,0.45,0.05;0.6,0.95,0.85,0.75,0.4;1,1,1,1,0.8",
    )
    .unwrap();
    s.shading = None;
    s.camera.azimuth = 90.0;
    s.camera.elevation = 0.0;
    s.camera.zoom = 1.0;
    s.early_termination = hisplat_host::scene::DEFAULT_EARLY_TERMINATION;
    bench_frame::<f32>(c, "mni-256", "fast/unshaded/plain".into(), &s, plain);
    bench_frame::<f32>(c, "mni-256", "fast/unshaded/bricks".into(), &s, skipping);
}

criterion_group!(render, benches, head);
criterion_main!(render);
