//! Criterion benchmarks of the wavelet side: the 3D transforms (MB/s of
//! f64 samples) for every family, and wavelet splatting of the ripples
//! phantom (64³ → 256², tent kernel, B-spline m = 2, three levels) at
//! several retained fractions, both splat paths, against `complete`
//! splatting of the same periodic volume. Single-threaded, full frame,
//! tables included.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use hisplat_core::sparse::Sparse;
use hisplat_core::wavelet::{decompose, recompose, scratch_len, Wavelet};
use hisplat_core::{Boundary, Frame, Levels, Method, Plan, Samples, Splat, Volume};
use hisplat_host::phantom;
use hisplat_host::scene::ripples_scene;
use hisplat_host::wavelets::{compress, Drop};

fn transforms(c: &mut Criterion) {
    let p = phantom::ripples(64);
    let data: Vec<f64> = p.data.iter().map(|&v| v as f64).collect();
    let mut g = c.benchmark_group("transform 64³");
    g.sample_size(10).measurement_time(Duration::from_secs(2));
    g.throughput(Throughput::Bytes((data.len() * 8) as u64));
    let mut scratch = vec![0.0; scratch_len(p.dims)];
    for (name, w) in [
        ("haar", Wavelet::Haar),
        ("daub4", Wavelet::Daub4),
        ("bspline2", Wavelet::BSpline2),
        ("bspline4", Wavelet::BSpline4),
    ] {
        let mut buf = data.clone();
        g.bench_function(BenchmarkId::new("decompose", name), |b| {
            b.iter(|| {
                buf.copy_from_slice(&data);
                decompose(w, &mut buf, p.dims, 3, &mut scratch, &mut 0).unwrap();
                black_box(&buf);
            })
        });
        g.bench_function(BenchmarkId::new("recompose", name), |b| {
            b.iter(|| {
                buf.copy_from_slice(&data);
                recompose(w, &mut buf, p.dims, 3, &mut scratch, &mut 0).unwrap();
                black_box(&buf);
            })
        });
    }
    g.finish();
}

fn splatting(c: &mut Criterion) {
    let p = phantom::ripples(64);
    let data: Vec<f64> = p.data.iter().map(|&v| v as f64).collect();
    let mut g = c.benchmark_group("wavelet splatting 64³");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_millis(500));
    let base = ripples_scene(Method::Complete, 256, 256);
    let vol = Volume::new(Samples::F32(&p.data), p.dims)
        .unwrap()
        .with_boundary(Boundary::Periodic);
    let plan = Plan::new(&base, p.dims, [1.0; 3]).unwrap();
    let m = plan.memory(256, 256).unwrap();
    let (mut tables, mut work) = (vec![0f32; m.tables()], vec![0f32; m.work()]);
    g.bench_function(BenchmarkId::from_parameter("complete"), |b| {
        b.iter(|| {
            let f = Frame::new(&plan, vol, &mut tables).unwrap();
            let mut sum = 0.0;
            f.render_tile(plan.full_frame(), &mut work, |_, _, c| sum += c[0])
                .unwrap();
            black_box(sum)
        })
    });
    for keep in [1.0, 0.2, 0.05] {
        let (bytes, _) = compress(p.dims, &data, Wavelet::BSpline2, 3, Drop::Keep(keep)).unwrap();
        let coeffs = Sparse::parse(&bytes).unwrap();
        for (name, splat) in [("separable", Splat::Separable), ("direct", Splat::PerVoxel)] {
            let mut s = base.clone();
            s.method = Method::Wavelet(Levels::all(Wavelet::BSpline2, 3));
            s.splat = splat;
            let plan = Plan::new(&s, p.dims, [1.0; 3]).unwrap();
            let m = plan.memory(256, 256).unwrap();
            let (mut tables, mut work) = (vec![0f32; m.tables()], vec![0f32; m.work()]);
            let id = format!("{name} keep {keep}");
            g.bench_function(BenchmarkId::from_parameter(id), |b| {
                b.iter(|| {
                    let f = Frame::wavelet(&plan, coeffs, &mut tables).unwrap();
                    let mut sum = 0.0;
                    f.render_tile(plan.full_frame(), &mut work, |_, _, c| sum += c[0])
                        .unwrap();
                    black_box(sum)
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, transforms, splatting);
criterion_main!(benches);
