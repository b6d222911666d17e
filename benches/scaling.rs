//! Multi-core scaling: a 256³ ripples volume rendered to 512² with
//! `complete` splatting (tent, f32, shaded) on 1 and 2 threads, through the
//! host's tiled renderer (rayon). Tiles are bands of rows: one per thread
//! (the CLI's default) and eight (the same tiles for every thread count).
//! The images are bit-identical across thread counts (`tests/tiles.rs`).

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use hisplat_core::{Method, Plan, Samples, Volume};
use hisplat_host::phantom;
use hisplat_host::scene::ripples_scene;
use hisplat_host::{bands, frame};

fn scaling(c: &mut Criterion) {
    let n = 256;
    let big = phantom::ripples(n);
    let vol = Volume::new(Samples::F32(&big.data), big.dims).unwrap();
    let scene = ripples_scene(Method::Complete, 512, 512);
    let plan = Plan::new(&scene, vol.dims(), vol.spacing()).unwrap();
    let mut g = c.benchmark_group("ripples256-512");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(8))
        .warm_up_time(Duration::from_secs(1));
    for threads in [1usize, 2] {
        for (name, rows) in [("band-per-thread", 512 / threads as u32), ("8-bands", 64)] {
            let tiles = bands(512, 512, rows);
            let id = format!("complete/{name}/threads{threads}");
            g.bench_function(BenchmarkId::from_parameter(id), |b| {
                b.iter(|| black_box(frame::render::<f32>(&plan, vol, &tiles, threads).unwrap()))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, scaling);
criterion_main!(benches);
