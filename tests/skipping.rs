//! Empty-space skipping is exact: with the volume's brick summary attached a
//! frame renders the same bits as without it — for every high-resolution
//! method and ray casting, both warps, every kernel, classification order,
//! pre-integrated segments, shading, numeric type, tile shape
//! and transfer function (transparent at the bottom, at the top, nowhere,
//! everywhere) — and it does skip work.

mod common;

use common::*;
use hisplat_core::{
    Bricks, Camera, Classify, ControlPoint, Kernel, Method, Num, Rect, Samples, Scene, Shading,
    TransferFunction, Volume, Warp, Q16,
};

/// Blobs of several densities in empty space, and a dense slab of the
/// last brick layer: bricks that are empty, full, and in between.
fn blobs(n: usize) -> Vec<f32> {
    let c = |i: usize| i as f32 / (n - 1) as f32;
    let mut v = vec![0f32; n * n * n];
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let (fx, fy, fz) = (c(x), c(y), c(z));
                let blob = |cx: f32, cy: f32, cz: f32, r: f32, d: f32| {
                    let q = ((fx - cx).powi(2) + (fy - cy).powi(2) + (fz - cz).powi(2)) / (r * r);
                    if q < 1.0 {
                        d * (1.0 - q)
                    } else {
                        0.0
                    }
                };
                // Its face on a brick face: nothing hides a point leaving it.
                let slab = if z >= n - 8 { 0.9 } else { 0.0 };
                v[x + n * (y + n * z)] = blob(0.3, 0.3, 0.4, 0.15, 1.0)
                    .max(blob(0.7, 0.65, 0.5, 0.12, 0.6))
                    .max(slab);
            }
        }
    }
    v
}

fn tf(points: &[(f32, f32)]) -> TransferFunction {
    let p: Vec<ControlPoint> = points
        .iter()
        .map(|&(density, alpha)| ControlPoint {
            density,
            rgb: [density, 1.0 - density, 0.5],
            alpha,
        })
        .collect();
    TransferFunction::new(&p).unwrap()
}

/// `plain` with its brick summary (built in `buf`).
fn summarised<'a>(plain: Volume<'a>, buf: &'a mut Vec<[f32; 2]>) -> Volume<'a> {
    *buf = vec![[0f32; 2]; Bricks::len(plain.dims())];
    plain
        .with_bricks(Bricks::build(&plain, buf).unwrap())
        .unwrap()
}

/// The frame's bits and its work: sheet samples and pixel visits.
fn frame<N: Num>(scene: &Scene, vol: Volume, tiles: &[Rect]) -> (Vec<u32>, u64) {
    let r = render_tiles::<N>(scene, vol, tiles);
    let bits = r
        .linear
        .iter()
        .flatten()
        .chain(&r.alpha)
        .map(|v| v.to_bits())
        .collect();
    (bits, r.stats.sheet_samples + r.stats.pixel_visits)
}

#[test]
fn skipping_changes_no_bit_and_saves_work() {
    let n = 48;
    let data = blobs(n);
    let plain = Volume::new(Samples::F32(&data), [n; 3]).unwrap();
    let mut buf = Vec::new();
    let skipping = summarised(plain, &mut buf);

    let tfs = [
        tf(&[(0.0, 0.0), (0.3, 0.0), (0.5, 0.8), (1.0, 0.9)]),
        tf(&[
            (0.0, 0.0),
            (0.25, 0.0),
            (0.45, 0.7),
            (0.65, 0.0),
            (1.0, 0.0),
        ]),
        tf(&[(0.0, 0.2), (1.0, 0.6)]),
        tf(&[(0.0, 0.0), (1.0, 0.0)]),
        tf(&[(0.0, 0.0), (0.499, 0.0), (0.5, 1.0), (1.0, 1.0)]),
    ];
    let kernels = [
        Kernel::Tent,
        Kernel::Box,
        Kernel::Quadratic,
        Kernel::Cubic,
        Kernel::CatmullRom,
        Kernel::Gaussian {
            radius: 2.0,
            sigma: 0.45,
        },
    ];
    let methods = [
        Method::Fast,
        Method::Complete,
        Method::Intermediate { slices: 3 },
        Method::Raycast { step: 0.7 },
    ];
    let mut bits = 0x2545_F491u32;
    let mut next = |m: u32| {
        bits ^= bits << 13;
        bits ^= bits >> 17;
        bits ^= bits << 5;
        bits % m
    };
    let (mut cases, mut saved, mut total) = (0, 0u64, 0u64);
    for case in 0..240 {
        let mut s = Scene::new(methods[case % 4], tfs[case % tfs.len()].clone());
        s.kernel = kernels[next(kernels.len() as u32) as usize];
        (s.width, s.height) = (37, 29);
        s.camera = Camera {
            azimuth: next(360) as f64 - 180.0,
            elevation: next(170) as f64 - 85.0,
            zoom: 0.8 + next(10) as f64 * 0.1,
            pan: [next(7) as f64 - 3.0, 0.0],
            roll: 0.0,
        };
        s.classify = if next(3) == 0 {
            Classify::Sheet
        } else {
            Classify::Pixel
        };
        s.sheet_res = [0, 0, 1, 2, 3][next(5) as usize];
        s.shading = (next(2) == 0).then(|| Shading {
            offset: [1.0, 2.0][next(2) as usize],
            ..Shading::default()
        });
        s.absorption_only = next(6) == 0;
        s.early_termination = [0.0, 0.0, 0.05][next(3) as usize];
        s.warp = if next(3) == 0 {
            Warp::Once
        } else {
            Warp::PerPlane
        };
        // Pre-integrated segments pass over points only below the range.
        let sheets = !matches!(s.method, Method::Raycast { .. });
        if sheets && s.classify == Classify::Pixel && next(2) == 0 {
            s.preintegration = Some([8, 64][next(2) as usize]);
        }
        let tiles: Vec<Rect> = if case % 2 == 0 {
            vec![Rect::new(0, 0, 37, 29)]
        } else {
            Rect::new(0, 0, 37, 29).tiles(11, 6).collect()
        };
        let (a, b) = match case % 3 {
            0 => (
                frame::<f32>(&s, plain, &tiles),
                frame::<f32>(&s, skipping, &tiles),
            ),
            1 => (
                frame::<Q16>(&s, plain, &tiles),
                frame::<Q16>(&s, skipping, &tiles),
            ),
            _ => (
                frame::<f64>(&s, plain, &tiles),
                frame::<f64>(&s, skipping, &tiles),
            ),
        };
        assert!(a.0 == b.0, "case {case}: {s:?}: the bits differ");
        assert!(b.1 <= a.1, "case {case}: more work with bricks");
        if case % tfs.len() == 3 {
            // Nothing can show: nothing is reconstructed.
            assert_eq!(
                b.1, 0,
                "case {case}: a transparent table still reconstructs"
            );
        }
        saved += a.1 - b.1;
        total += a.1;
        cases += 1;
    }
    assert_eq!(cases, 240);
    // The blobs leave most bricks empty: a good part of the sheets goes.
    assert!(
        saved * 5 > total,
        "skipped {saved} of {total} sheet samples and pixel visits"
    );
}

/// A summary of another volume's dimensions is refused.
#[test]
fn bricks_of_another_volume_are_refused() {
    let a = vec![0u8; 16 * 16 * 16];
    let b = vec![0u8; 8 * 8 * 8];
    let va = Volume::new(Samples::U8(&a), [16; 3]).unwrap();
    let vb = Volume::new(Samples::U8(&b), [8; 3]).unwrap();
    let mut buf = vec![[0f32; 2]; Bricks::len(vb.dims())];
    let bricks = Bricks::build(&vb, &mut buf).unwrap();
    assert!(va.with_bricks(bricks).is_err());
}

/// Bricks whose densities sit just above and below the first visible row
/// of the table: the bound's margins decide, and must keep every bit.
#[test]
fn bricks_at_the_visibility_threshold_keep_every_bit() {
    let n = 48;
    // Blocks of 24³ (three bricks a side: the middle ones hold one value
    // with their reach) of densities 75..=77 / 255 and empty ones: one
    // block shows, so every plane's region shrinks to it only if the bound
    // finds 76 transparent.
    let values = [75u8, 76, 77, 0, 76, 75, 76, 0];
    let data: Vec<u8> = (0..n * n * n)
        .map(|i| {
            let (x, y, z) = (i % n, (i / n) % n, i / (n * n));
            values[x / 24 + 2 * (y / 24) + 4 * (z / 24)]
        })
        .collect();
    let plain = Volume::new(Samples::U8(&data), [n; 3]).unwrap();
    let mut buf = Vec::new();
    let skipping = summarised(plain, &mut buf);
    // Transparent up to 0.3 = 76.5 / 255 (the table's `lo` is row 306 of
    // 1024, 0.2991): 76 / 255 = 0.2980 is just below it, 77 just above.
    let table = tf(&[(0.0, 0.0), (0.3, 0.0), (0.31, 0.9), (1.0, 0.9)]);
    for (case, method) in [
        Method::Fast,
        Method::Complete,
        Method::Intermediate { slices: 2 },
    ]
    .into_iter()
    .enumerate()
    {
        let mut s = Scene::new(method, table.clone());
        (s.width, s.height) = (40, 40);
        s.camera.azimuth = 20.0 + 25.0 * case as f64;
        s.camera.elevation = 10.0;
        let tiles = [Rect::new(0, 0, 40, 40)];
        let (a, b) = (
            frame::<f32>(&s, plain, &tiles),
            frame::<f32>(&s, skipping, &tiles),
        );
        assert!(a.0 == b.0, "{method:?}, f32: the bits differ");
        let (a, b) = (
            frame::<Q16>(&s, plain, &tiles),
            frame::<Q16>(&s, skipping, &tiles),
        );
        assert!(a.0 == b.0, "{method:?}, Q16: the bits differ");
        assert!(b.1 < a.1, "{method:?}: nothing skipped");
    }
}

/// Pre-integrated segments reach from one plane to the next: a point
/// entering the slab must read back the density it was passed over with,
/// and a row must keep the points that saw the slab at the plane before
/// (steep views, the box and the cubic B-spline kernels). (The regions'
/// growth by the points' move is not exercised: the bricks' ranges reach
/// three voxels around, which covers it on every scene built here.)
#[test]
fn segments_keep_what_crosses_a_brick_face() {
    let n = 48;
    // A slab of the middle brick layers, its faces on brick faces.
    let data: Vec<u8> = (0..n * n * n)
        .map(|i| {
            if (16..32).contains(&(i / (n * n))) {
                230
            } else {
                0
            }
        })
        .collect();
    let plain = Volume::new(Samples::U8(&data), [n; 3]).unwrap();
    let mut buf = Vec::new();
    let skipping = summarised(plain, &mut buf);
    // A band the slab's ramps cross: transparent below and above.
    let table = tf(&[(0.0, 0.0), (0.3, 0.0), (0.5, 0.9), (0.7, 0.0), (1.0, 0.0)]);
    let mut skipped = 0;
    // Views slicing across the slab, and along it (x-slicing, the rays
    // climbing in z up to 0.84 voxels a plane).
    for (case, azimuth) in [0.0, 30.0, 50.0, 130.0, 230.0, 310.0]
        .into_iter()
        .enumerate()
    {
        for (sheet_res, kernel) in [(1, Kernel::Box), (3, Kernel::Box), (2, Kernel::Cubic)] {
            let mut s = Scene::new(Method::Fast, table.clone());
            (s.width, s.height) = (40, 40);
            s.kernel = kernel;
            s.sheet_res = sheet_res;
            s.preintegration = Some(32);
            s.camera.azimuth = azimuth;
            s.camera.elevation = [44.0, -40.0, 0.0, 5.0, -5.0, 0.0][case];
            let tiles = [Rect::new(0, 0, 40, 40)];
            let (a, b) = (
                frame::<f32>(&s, plain, &tiles),
                frame::<f32>(&s, skipping, &tiles),
            );
            assert!(
                a.0 == b.0,
                "az {azimuth}, sheet-res {sheet_res}: the bits differ"
            );
            skipped += a.1 - b.1;
        }
    }
    assert!(skipped > 0, "nothing skipped");
}
