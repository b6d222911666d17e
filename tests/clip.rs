//! Clips partition the samples: a volume rendered slab by slab
//! (`Scene::clip`, black background) and composited front to back along
//! the view (`hisplat_host::slabs`) is the unclipped render — for every
//! method (wavelet splatting too), view, clip axis against the slicing
//! axis, kernel, classification order, shading, warp, numeric type, tile
//! shape and number of slabs; a summary built from a slab's slices alone
//! skips as the whole one does; and where nothing is transparent the
//! high-resolution methods visit every pixel sample exactly once over the
//! slabs.

mod common;

use common::*;
use hisplat_core::sparse::Sparse;
use hisplat_core::wavelet::Wavelet;
use hisplat_core::{
    Bricks, Camera, Classify, Clip, ControlPoint, Error, Input, Kernel, Levels, Method, Num,
    Parameter, Plan, Rect, Samples, Scene, Shading, TransferFunction, Volume, Warp, Q16,
};
use hisplat_host::slabs::{finish, order, over, partial, split};
use hisplat_host::wavelets::{compress, Drop};
use hisplat_host::{render, Rendered};

const DIMS: [usize; 3] = [22, 18, 26];

/// Soft blobs and a dense corner: bricks empty, full and in between, and
/// different along every axis.
fn blobs() -> Vec<f32> {
    grid(DIMS, |p| {
        let p = p.map(|c| c as f32);
        let blob = |c: [f32; 3], r: f32, d: f32| {
            let q: f32 = (0..3).map(|a| (p[a] - c[a]).powi(2)).sum::<f32>() / (r * r);
            d * (1.0 - q).max(0.0)
        };
        let corner = if p[0] > 0.8 && p[2] < 0.25 { 0.85 } else { 0.0 };
        blob([0.35, 0.4, 0.45], 0.3, 1.0)
            .max(blob([0.7, 0.6, 0.7], 0.2, 0.7))
            .max(corner)
    })
}

fn tf() -> TransferFunction {
    tf_of([(0.0, 0.0), (0.2, 0.0), (0.5, 0.5), (1.0, 0.8)])
}

/// Nothing transparent: no plane, brick or pixel is skipped for showing
/// nothing, so the pixel visits count every sample.
fn fog() -> TransferFunction {
    tf_of([(0.0, 0.05), (0.2, 0.1), (0.5, 0.5), (1.0, 0.8)])
}

fn tf_of(points: [(f32, f32); 4]) -> TransferFunction {
    let p = points.map(|(density, alpha)| ControlPoint {
        density,
        rgb: [density, 1.0 - density, 0.4],
        alpha,
    });
    TransferFunction::new(&p).unwrap()
}

fn frame<N: Num>(s: &Scene, input: Input, tiles: &[Rect]) -> Rendered {
    let (dims, spacing) = match input {
        Input::Samples(v) => (v.dims(), v.spacing()),
        _ => (DIMS, [1.0; 3]),
    };
    let plan = Plan::new(s, dims, spacing).unwrap();
    render::<N>(&plan, input, tiles, THREADS).unwrap()
}

/// `data` with every voxel whose index along `axis` lies outside `slices`
/// set to a visible density.
fn outside(data: &[f32], axis: usize, slices: std::ops::Range<usize>) -> Vec<f32> {
    let mut held = data.to_vec();
    for (i, v) in held.iter_mut().enumerate() {
        let p = [i % DIMS[0], i / DIMS[0] % DIMS[1], i / (DIMS[0] * DIMS[1])];
        if !slices.contains(&p[axis]) {
            *v = 0.77;
        }
    }
    held
}

/// `vol` with a brick summary (of the z slices `rows` alone, when given)
/// when `bricks`.
fn summarised<'a>(
    vol: Volume<'a>,
    bricks: bool,
    rows: Option<std::ops::Range<usize>>,
    buf: &'a mut Vec<[f32; 2]>,
) -> Volume<'a> {
    if !bricks {
        return vol;
    }
    buf.resize(Bricks::len(vol.dims()), [0.0; 2]);
    let b = match rows {
        Some(rows) => Bricks::build_rows(&vol, rows, buf),
        None => Bricks::build(&vol, buf),
    };
    vol.with_bricks(b.unwrap()).unwrap()
}

/// A frame's linear colours and its pixel visits.
type Seen = (Vec<[f32; 3]>, u64);

/// The full render and the slabs' composite, and the pixel visits of each.
fn both<N: Num>(
    s: &Scene,
    data: &[f32],
    coded: &[u8],
    (axis, parts, bricks): (usize, usize, bool),
    tiles: &[Rect],
) -> (Seen, Seen) {
    let wavelet = matches!(s.method, Method::Wavelet(_));
    let render_one = |scene: &Scene, clip: Option<&hisplat_host::slabs::Slab>| {
        let mut buf = Vec::new();
        if wavelet {
            return frame::<N>(scene, Sparse::parse(coded).unwrap().into(), tiles);
        }
        // A slab holds its slices alone: everything else is a visible
        // density here, which shows if the slab reads past its reach.
        let held = match clip {
            Some(c) => outside(data, axis, c.slices.clone()),
            None => data.to_vec(),
        };
        let vol = Volume::new(Samples::F32(&held), DIMS).unwrap();
        let rows = clip.filter(|_| axis == 2).map(|c| c.slices.clone());
        frame::<N>(scene, summarised(vol, bricks, rows, &mut buf).into(), tiles)
    };
    let full = render_one(s, None);
    let plan = Plan::new(s, DIMS, [1.0; 3]).unwrap();
    let mut slabs = split(DIMS[axis], parts, plan.reach(axis));
    for sl in &mut slabs {
        sl.clip.axis = axis;
    }
    let eye = s.camera.basis().unwrap().eye;
    let mut black = s.clone();
    black.background = [0.0; 3];
    let colour = !s.absorption_only;
    let mut image: Option<Vec<[f32; 4]>> = None;
    let mut visits = 0;
    for r in order(parts, [0.0, 0.0, eye[axis]]) {
        black.clip = Some(slabs[r].clip);
        let part = render_one(&black, Some(&slabs[r]));
        visits += part.stats.pixel_visits;
        let p = partial(&part, colour);
        match &mut image {
            None => image = Some(p),
            Some(front) => over(front, &p),
        }
    }
    let (linear, _) = finish(&image.unwrap(), colour, s.background);
    ((full.linear, full.stats.pixel_visits), (linear, visits))
}

#[test]
fn slabs_composite_into_the_unclipped_frame() {
    let data = blobs();
    let padded: Vec<f64> = data.iter().map(|&v| v as f64).collect();
    let (coded, _) = compress(DIMS, &padded, Wavelet::BSpline2, 1, Drop::Threshold(0.0)).unwrap();
    let methods = [
        Method::Raycast { step: 0.6 },
        Method::Standard { footprint_res: 8 },
        Method::Fast,
        Method::Complete,
        Method::Intermediate { slices: 3 },
        Method::Wavelet(Levels::all(Wavelet::BSpline2, 1)),
    ];
    let kernels = [Kernel::Tent, Kernel::Quadratic, Kernel::Cubic];
    let mut bits = seed();
    let mut next = |m: u32| {
        bits ^= bits << 13;
        bits ^= bits >> 17;
        bits ^= bits << 5;
        bits % m
    };
    let (mut worst, mut cases) = ([0f32; 3], 0);
    for case in 0..144 {
        let method = methods[case % methods.len()];
        let foggy = next(3) == 0;
        let mut s = Scene::new(method, if foggy { fog() } else { tf() });
        (s.width, s.height) = (33, 27);
        if !matches!(method, Method::Wavelet(_) | Method::Standard { .. }) {
            s.kernel = kernels[next(3) as usize];
        }
        s.camera = Camera {
            azimuth: next(360) as f64 - 180.0,
            elevation: next(170) as f64 - 85.0,
            zoom: 0.9 + next(4) as f64 * 0.1,
            pan: [0.0; 2],
            roll: 0.0,
        };
        s.background = [0.2, 0.3, 0.9];
        s.shading = (next(2) == 0).then(|| Shading {
            offset: [1.0, 2.0][next(2) as usize],
            ..Shading::default()
        });
        s.absorption_only = next(7) == 0;
        let axis = next(3) as usize;
        let parts = 1 + next(3) as usize;
        if method.name() != "standard" && method.name() != "raycast" {
            s.classify = if next(4) == 0 {
                Classify::Sheet
            } else {
                Classify::Pixel
            };
            // Warping once resamples each slab's composited intermediate
            // image into the output: slabs would have to composite before
            // the warp (the bilinear weights of T times C are not T times
            // those of C), so it is checked on one slab only.
            s.warp = if next(4) == 0 && parts == 1 {
                Warp::Once
            } else {
                Warp::PerPlane
            };
            s.sheet_res = [0, 1, 2][next(3) as usize];
        }
        let bricks = next(2) == 0 && !matches!(method, Method::Wavelet(_));
        let tiles: Vec<Rect> = if case % 2 == 0 {
            vec![Rect::new(0, 0, 33, 27)]
        } else {
            Rect::new(0, 0, 33, 27).tiles(10, 7).collect()
        };
        let how = (axis, parts, bricks);
        let numeric = case / methods.len() % 3;
        let ((full, v_full), (slabs, v_slabs)) = match numeric {
            0 => both::<f32>(&s, &data, &coded, how, &tiles),
            1 => both::<Q16>(&s, &data, &coded, how, &tiles),
            _ => both::<f64>(&s, &data, &coded, how, &tiles),
        };
        let diff = full
            .iter()
            .zip(&slabs)
            .flat_map(|(a, b)| (0..3).map(move |c| (a[c] - b[c]).abs()))
            .fold(0f32, f32::max);
        // The regrouped over operator rounds in f32 (and the fixed-point
        // partials carry their own rounding of the same sums).
        let tol = [2e-6, 4e-4, 2e-6][numeric];
        assert!(
            diff <= tol,
            "case {case}: {parts} slabs across axis {axis}, bricks {bricks}: {diff} > {tol}: {s:?}"
        );
        worst[numeric] = worst[numeric].max(diff);
        let sheets = !matches!(method, Method::Raycast { .. } | Method::Standard { .. });
        if sheets && foggy && !bricks {
            assert_eq!(v_full, v_slabs, "case {case}: pixel samples visited {s:?}");
        }
        cases += 1;
    }
    assert_eq!(cases, 144);
    eprintln!("largest difference (f32, Q15.16, f64): {worst:?}");
}

/// The test's pseudo-random seed.
fn seed() -> u32 {
    0x1B87_3593
}

/// A clip that keeps everything changes no bit; one that keeps nothing
/// leaves the background; NaN bounds, a fourth axis and a clip with
/// pre-integration are refused.
#[test]
fn whole_and_empty_clips_and_bad_ones() {
    let data = blobs();
    let vol = Volume::new(Samples::F32(&data), DIMS).unwrap();
    let tiles = [Rect::new(0, 0, 24, 20)];
    for method in Method::ON_SAMPLES {
        let mut s = Scene::new(method, tf());
        (s.width, s.height) = (24, 20);
        s.camera.azimuth = 30.0;
        s.camera.elevation = 20.0;
        s.background = [0.5, 0.25, 0.0];
        let plain = frame::<f32>(&s, vol.into(), &tiles);
        for axis in 0..3 {
            s.clip = Some(Clip {
                axis,
                lo: f64::NEG_INFINITY,
                hi: f64::INFINITY,
            });
            let whole = frame::<f32>(&s, vol.into(), &tiles);
            assert_eq!(whole.linear, plain.linear, "{method:?} axis {axis}");
            s.clip = Some(Clip {
                axis,
                lo: 5.0,
                hi: 5.0,
            });
            let none = frame::<f32>(&s, vol.into(), &tiles);
            assert!(
                none.linear.iter().all(|c| *c == [0.5, 0.25, 0.0]),
                "{method:?} axis {axis}"
            );
        }
        s.clip = None;
    }
    let mut s = Scene::new(Method::Complete, tf());
    for (axis, lo, pre) in [(3, 0.0, None), (0, f64::NAN, None), (1, 0.0, Some(64))] {
        s.clip = Some(Clip { axis, lo, hi: 9.0 });
        s.preintegration = pre;
        assert_eq!(
            Plan::new(&s, DIMS, [1.0; 3]),
            Err(Error::OutOfRange(Parameter::Clip))
        );
    }
}

/// A bright voxel just past a slab's clip, within its kernels' reach: the
/// slab's summary, built from its slices alone (the clip grown by the
/// plan's reach), still sees it, and the slabs composite into the full
/// frame — from the side (the clip across a sheet axis) and from above
/// (across the slicing axis), for every method on samples.
#[test]
fn a_voxel_beside_a_slab_shows_in_it() {
    let dims = [12, 12, 24];
    let mut data = vec![0f32; 12 * 12 * 24];
    // Slice 14: the first slab (z < 11.5) reads it through ray samples
    // near 11.5 whose gradient looks 1 further, cubic kernels 2 more.
    for (x, y) in [(5, 6), (6, 6), (6, 5)] {
        data[x + 12 * (y + 12 * 14)] = 1.0;
    }
    let vol = Volume::new(Samples::F32(&data), dims).unwrap();
    let tiles = [Rect::new(0, 0, 32, 32)];
    let mut checked = 0;
    for method in Method::ON_SAMPLES {
        for (azimuth, elevation) in [(90.0, 0.0), (0.0, 90.0), (35.0, 40.0)] {
            let mut s = Scene::new(method, tf());
            (s.width, s.height) = (32, 32);
            s.kernel = Kernel::Cubic;
            s.camera.azimuth = azimuth;
            s.camera.elevation = elevation;
            s.shading = Some(Shading::default());
            let plan = Plan::new(&s, dims, [1.0; 3]).unwrap();
            let slabs = split(24, 2, plan.reach(2));
            assert_eq!(slabs[0].clip.hi, 11.5);
            let mut buf = Vec::new();
            let full = frame::<f32>(&s, summarised(vol, true, None, &mut buf).into(), &tiles);
            let mut black = s.clone();
            black.background = [0.0; 3];
            let mut image: Option<Vec<[f32; 4]>> = None;
            for r in order(2, s.camera.basis().unwrap().eye) {
                black.clip = Some(slabs[r].clip);
                let rows = Some(slabs[r].slices.clone());
                let mut buf = Vec::new();
                let part =
                    frame::<f32>(&black, summarised(vol, true, rows, &mut buf).into(), &tiles);
                let p = partial(&part, true);
                match &mut image {
                    None => image = Some(p),
                    Some(front) => over(front, &p),
                }
            }
            let (linear, _) = finish(&image.unwrap(), true, [0.0; 3]);
            let diff = full
                .linear
                .iter()
                .zip(&linear)
                .flat_map(|(a, b)| (0..3).map(move |c| (a[c] - b[c]).abs()))
                .fold(0f32, f32::max);
            assert!(
                diff < 1e-6,
                "{method:?} at ({azimuth}, {elevation}): {diff}"
            );
            assert!(
                full.alpha.iter().any(|&a| a > 0.05),
                "{method:?}: nothing shows"
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 15);
}
