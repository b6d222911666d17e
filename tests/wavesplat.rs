//! Wavelet splatting (ch 5) against `complete` splatting of the same
//! function, both splat paths, tiles, levels of detail and bands.

mod common;

use common::*;
use hisplat_core::coarse::Coarse;
use hisplat_core::order::{Entry, Order};
use hisplat_core::sparse::encode;
use hisplat_core::sparse::Sparse;
use hisplat_core::wavelet::Wavelet;
use hisplat_core::wavelet::{decompose, scratch_len};
use hisplat_core::{
    Boundary, Bricks, Frame, Kernel, Levels, Method, Num, Plan, Samples, Scene, Splat, Stats,
    Volume, Q16,
};
use hisplat_host::phantom::Phantom;
use hisplat_host::wavelets::{compress, decode, reconstruction_bricks, Drop};
use hisplat_host::{bands, render, Rendered};

/// The ripples phantom (32³) compressed with `w` over `levels` levels.
fn coded(w: Wavelet, levels: u32, how: Drop) -> (Phantom, Vec<u8>) {
    let p = ripples(32);
    let data: Vec<f64> = p.data.iter().map(|&v| v as f64).collect();
    let (bytes, _) = compress(p.dims, &data, w, levels, how).unwrap();
    (p, bytes)
}

fn scene(method: Method, kernel: Kernel, view: (f64, f64, f64)) -> Scene {
    let mut s = smooth_scene(method, 128, 128, view);
    s.kernel = kernel;
    s
}

fn wavelet_render<N: Num>(s: &Scene, bytes: &[u8], lv: Levels, tiles: u32) -> Rendered {
    let c = Sparse::parse(bytes).unwrap();
    let mut s = s.clone();
    s.method = Method::Wavelet(lv);
    let plan = Plan::new(&s, c.dims(), [1.0; 3]).unwrap();
    render::<N>(&plan, c, &bands(s.width, s.height, tiles), THREADS).unwrap()
}

fn complete_render<N: Num>(s: &Scene, p: &Phantom) -> Rendered {
    let mut s = s.clone();
    s.method = Method::Complete;
    let vol = Volume::new(Samples::F32(&p.data), p.dims)
        .unwrap()
        .with_boundary(Boundary::Periodic);
    render_tiles::<N>(&s, vol, &bands(s.width, s.height, 32))
}

#[test]
fn uncompressed_bspline_wavelets_equal_complete_splatting() {
    for (w, kernel) in [
        (Wavelet::BSpline2, Kernel::Tent),
        (Wavelet::BSpline3, Kernel::Quadratic),
        (Wavelet::BSpline4, Kernel::Cubic),
    ] {
        let (p, bytes) = coded(w, 3, Drop::Threshold(0.0));
        for view in [(10.0, 5.0, 1.0), (30.0, 30.0, 1.0), (100.0, -20.0, 1.0)] {
            let s = scene(Method::Complete, kernel, view);
            let reference = complete_render::<f32>(&s, &p);
            for splat in [Splat::Separable, Splat::PerVoxel] {
                let mut s = s.clone();
                s.splat = splat;
                let wr = wavelet_render::<f32>(&s, &bytes, Levels::all(w, 3), 32);
                let e = error(&wr, &reference);
                assert!(e.mean_abs <= 0.1, "{w:?} {view:?} {splat:?}: {e:?}");
            }
        }
    }
}

/// A non-cubic test volume (smooth plus detail), its coefficients.
fn mallat(dims: [usize; 3], w: Wavelet, levels: u32) -> (Vec<f32>, Vec<f64>) {
    let mut v = Vec::new();
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let (fx, fy, fz) = (x as f64, y as f64, z as f64);
                let d = 0.5
                    + 0.3 * (fx * 0.4).sin() * (fy * 0.3).cos()
                    + 0.15 * ((fz + fx) * 0.9).sin();
                v.push(d.clamp(0.0, 1.0) as f32);
            }
        }
    }
    let mut c: Vec<f64> = v.iter().map(|&d| d as f64).collect();
    let mut scratch = vec![0.0; scratch_len(dims)];
    decompose(w, &mut c, dims, levels, &mut scratch, &mut 0).unwrap();
    (v, c)
}

fn encoded(c: &[f64], dims: [usize; 3], w: Wavelet, levels: u32) -> Vec<u8> {
    let c32: Vec<f32> = c.iter().map(|&v| v as f32).collect();
    let mut bytes = vec![0u8; hisplat_core::sparse::encoded_len(&c32)];
    encode(&c32, dims, w, levels, &mut bytes).unwrap();
    bytes
}

fn sized(s: &Scene, dims: [usize; 3], bytes: &[u8], lv: Levels, rows: u32) -> Rendered {
    let c = Sparse::parse(bytes).unwrap();
    assert_eq!(c.dims(), dims);
    wavelet_render::<f32>(s, bytes, lv, rows)
}

#[test]
fn every_family_and_kernel_on_non_cubic_volumes_equals_complete() {
    let dims = [32, 16, 24];
    for (w, kernel) in [
        (Wavelet::Haar, Kernel::Box),
        (Wavelet::Daub4, Kernel::Tent),
        (Wavelet::BSpline3, Kernel::CatmullRom),
    ] {
        let (v, c) = mallat(dims, w, 3);
        let bytes = encoded(&c, dims, w, 3);
        // Slicing along z, x and y.
        for view in [(5.0, 10.0, 1.2), (80.0, 10.0, 1.2), (20.0, 75.0, 1.2)] {
            let mut s = scene(Method::Complete, kernel, view);
            s.shading = Some(Default::default());
            let vol = Volume::new(Samples::F32(&v), dims)
                .unwrap()
                .with_boundary(Boundary::Periodic);
            let reference = render_tiles::<f32>(&s, vol, &bands(128, 128, 32));
            for splat in [Splat::Separable, Splat::PerVoxel] {
                s.splat = splat;
                let wr = sized(&s, dims, &bytes, Levels::all(w, 3), 32);
                let e = error(&wr, &reference);
                assert!(
                    e.mean_abs <= 0.1,
                    "{w:?} {kernel:?} {view:?} {splat:?}: {e:?}"
                );
            }
        }
    }
}

#[test]
fn tiles_threads_and_paths_agree() {
    let (_, bytes) = coded(Wavelet::BSpline4, 3, Drop::Keep(0.05));
    let lv = Levels::all(Wavelet::BSpline4, 3);
    let mut s = scene(Method::Wavelet(lv), Kernel::Cubic, (30.0, 20.0, 1.3));
    s.shading = Some(Default::default());
    for splat in [Splat::Separable, Splat::PerVoxel] {
        s.splat = splat;
        let whole = wavelet_render::<f32>(&s, &bytes, lv, 128);
        for rows in [1, 7, 33] {
            let tiled = wavelet_render::<f32>(&s, &bytes, lv, rows);
            assert_eq!(whole.linear, tiled.linear, "{splat:?} rows {rows}");
        }
        let fixed = wavelet_render::<Q16>(&s, &bytes, lv, 32);
        let e = error(&fixed, &whole);
        assert!(
            e.mean_abs < 0.05 && e.max_abs <= 2.0,
            "{splat:?} fixed: {e:?}"
        );
        assert_eq!(fixed.stats.saturations, 0);
    }
    s.splat = Splat::Separable;
    let a = wavelet_render::<f32>(&s, &bytes, lv, 16);
    s.splat = Splat::PerVoxel;
    let b = wavelet_render::<f32>(&s, &bytes, lv, 16);
    assert!(max_linear_diff(&a, &b) < 1e-4);
    // The direct path splats only what is stored: 5 % of the coefficients.
    assert!(b.stats.splats > 0 && b.stats.splats < a.stats.splats);
    // Early termination: square tiles stop where their pixels have
    // finished (the live rectangle), and still give the whole frame's bits.
    s.transfer = hisplat_host::scene::parse_tf("0,0,0,0,0;0.3,0.9,0.6,0.3,0.9;1,1,1,1,1").unwrap();
    s.early_termination = 0.01;
    let c = Sparse::parse(&bytes).unwrap();
    for splat in [Splat::Separable, Splat::PerVoxel] {
        s.splat = splat;
        let plan = Plan::new(&s, c.dims(), [1.0; 3]).unwrap();
        let squares: Vec<_> = plan.full_frame().tiles(16, 16).collect();
        let whole = render::<f32>(&plan, c, &[plan.full_frame()], THREADS).unwrap();
        let tiled = render::<f32>(&plan, c, &squares, THREADS).unwrap();
        assert_eq!(
            whole.linear, tiled.linear,
            "{splat:?} 16 x 16 tiles, termination"
        );
        let mut all = s.clone();
        all.early_termination = 0.0;
        let plan_all = Plan::new(&all, c.dims(), [1.0; 3]).unwrap();
        let full = render::<f32>(&plan_all, c, &squares, THREADS).unwrap();
        assert!(
            tiled.stats.sheet_samples * 10 < full.stats.sheet_samples * 9,
            "{splat:?}: {} sheet samples with termination, {} without",
            tiled.stats.sheet_samples,
            full.stats.sheet_samples
        );
    }
}

#[test]
fn compressed_volumes_render_as_their_reconstruction() {
    let (_, bytes) = coded(Wavelet::BSpline2, 3, Drop::Keep(0.05));
    let (dims, back) = decode(&bytes).unwrap();
    let back: Vec<f32> = back.iter().map(|&v| v as f32).collect();
    let s = scene(Method::Complete, Kernel::Tent, (30.0, 30.0, 1.0));
    let vol = Volume::new(Samples::F32(&back), dims)
        .unwrap()
        .with_boundary(Boundary::Periodic);
    let reference = render_tiles::<f32>(&s, vol, &bands(128, 128, 32));
    let wr = wavelet_render::<f32>(&s, &bytes, Levels::all(Wavelet::BSpline2, 3), 32);
    let e = error(&wr, &reference);
    assert!(e.mean_abs <= 0.1, "{e:?}");
}

/// Zeroes every coefficient outside the bands `keep` (0 approximation,
/// 1 + g detail level g).
fn only_bands(c: &[f64], dims: [usize; 3], levels: u32, keep: &[usize]) -> Vec<f64> {
    let s0 = dims.map(|d| d >> levels);
    let mut out = c.to_vec();
    for (i, v) in out.iter_mut().enumerate() {
        let p = [
            i % dims[0],
            (i / dims[0]) % dims[1],
            i / (dims[0] * dims[1]),
        ];
        let band = (0..3)
            .map(|a| {
                let q = p[a] / s0[a];
                if q == 0 {
                    0
                } else {
                    1 + q.ilog2() as usize
                }
            })
            .max()
            .unwrap();
        if !keep.contains(&band) {
            *v = 0.0;
        }
    }
    out
}

#[test]
fn levels_of_detail_and_bands_equal_renders_of_the_kept_coefficients() {
    let dims = [32, 32, 32];
    let w = Wavelet::BSpline3;
    let (_, c) = mallat(dims, w, 3);
    let bytes = encoded(&c, dims, w, 3);
    let mut s = scene(
        Method::Wavelet(Levels::all(w, 3)),
        Kernel::Quadratic,
        (25.0, 15.0, 1.0),
    );
    for splat in [Splat::Separable, Splat::PerVoxel] {
        s.splat = splat;
        for drop in 1..=3 {
            let lv = Levels {
                lod_drop: drop,
                ..Levels::all(w, 3)
            };
            let coarse = wavelet_render::<f32>(&s, &bytes, lv, 32);
            // The same function through every level, finest details zero.
            let kept: Vec<usize> = (0..=(3 - drop) as usize).collect();
            let zeroed = encoded(&only_bands(&c, dims, 3, &kept), dims, w, 3);
            let full = wavelet_render::<f32>(&s, &zeroed, Levels::all(w, 3), 32);
            let e = error(&coarse, &full);
            assert!(e.mean_abs <= 0.1, "{splat:?} drop {drop}: {e:?}");
        }
        // A band's field is small and signed: a table that shows its
        // positive part from 0.005 up (with the scene's own the frames
        // would both be black, and equal).
        let mut sb = s.clone();
        sb.transfer =
            hisplat_host::scene::parse_tf("0,0,0,0,0;0.005,1,0.8,0.5,0.6;1,1,0.8,0.5,0.9").unwrap();
        for band in 0..3 {
            let lv = Levels {
                band: Some(band),
                ..Levels::all(w, 3)
            };
            let b = wavelet_render::<f32>(&sb, &bytes, lv, 32);
            let only = encoded(&only_bands(&c, dims, 3, &[1 + band as usize]), dims, w, 3);
            let full = wavelet_render::<f32>(&sb, &only, Levels::all(w, 3), 32);
            assert!(
                b.alpha.iter().any(|&a| a > 0.05),
                "{splat:?} band {band}: black"
            );
            let e = error(&b, &full);
            assert!(e.mean_abs <= 0.1, "{splat:?} band {band}: {e:?}");
        }
    }
    // A band windowed onto a diverging table (the command line's default
    // for --band): the same frame as every level of the coefficients of
    // (v - lo) / (hi - lo) — the band's scaled by 1 / (hi - lo) and the
    // approximation of the constant -lo / (hi - lo) — an independent route
    // to the window's affine map.
    let mut sd = s.clone();
    sd.transfer = hisplat_host::scene::parse_tf(hisplat_host::transfer::BAND_TF).unwrap();
    let n: usize = dims.iter().product();
    for band in 0..3u32 {
        let [w0, w1] =
            hisplat_host::wavelets::band_window(&Sparse::parse(&bytes).unwrap(), band).unwrap();
        // Off centre, so the offset is not 0.5 by symmetry.
        let (lo, hi) = (f64::from(w0) * 0.8, f64::from(w1) * 1.3);
        let lv = Levels {
            band: Some(band),
            band_window: [lo as f32, hi as f32],
            ..Levels::all(w, 3)
        };
        let windowed = wavelet_render::<f32>(&sd, &bytes, lv, 32);
        let (g, o) = (1.0 / (hi - lo), -lo / (hi - lo));
        let mut constant = vec![o; n];
        decompose(
            w,
            &mut constant,
            dims,
            3,
            &mut vec![0.0; scratch_len(dims)],
            &mut 0,
        )
        .unwrap();
        let only = only_bands(&c, dims, 3, &[1 + band as usize]);
        let mapped: Vec<f64> = only.iter().zip(&constant).map(|(b, k)| b * g + k).collect();
        let full = wavelet_render::<f32>(&sd, &encoded(&mapped, dims, w, 3), Levels::all(w, 3), 32);
        let shown = windowed.alpha.iter().filter(|&&a| a > 0.05).count();
        assert!(
            shown * 10 > windowed.alpha.len(),
            "band {band}: {shown} pixels show"
        );
        let e = error(&windowed, &full);
        assert!(e.mean_abs <= 0.1, "band {band} windowed: {e:?}");
        // The window is applied: without it the diverging table sees the
        // band's values near 0, its blue end.
        let raw = wavelet_render::<f32>(
            &sd,
            &bytes,
            Levels {
                band: Some(band),
                ..Levels::all(w, 3)
            },
            32,
        );
        assert!(
            error(&raw, &windowed).mean_abs > 1.0,
            "band {band}: the window changed nothing"
        );
    }
    // Plans refuse what the volume cannot give.
    for lv in [
        Levels {
            lod_drop: 4,
            ..Levels::all(w, 3)
        },
        Levels {
            band: Some(3),
            ..Levels::all(w, 3)
        },
        Levels {
            band: Some(2),
            lod_drop: 1,
            ..Levels::all(w, 3)
        },
        // (Six levels of a 32³ box are a plan over 64³ coefficients now:
        // any size is padded; no levels, or more than the format holds, are not.)
        Levels::all(w, 0),
        Levels::all(w, 17),
        // A band's window must be finite and ascending.
        Levels {
            band: Some(1),
            band_window: [0.2, 0.2],
            ..Levels::all(w, 3)
        },
        Levels {
            band: Some(1),
            band_window: [f32::NAN, 1.0],
            ..Levels::all(w, 3)
        },
    ] {
        s.method = Method::Wavelet(lv);
        assert!(Plan::new(&s, dims, [1.0; 3]).is_err(), "{lv:?}");
    }
}

/// The wavelet extremes: one level and the most levels a 32³ volume has
/// (five: a 1³ approximation) render the uncompressed volume like
/// `complete`; a threshold above every detail keeps only the approximation,
/// which renders like the full coefficients with every detail level left
/// out (`--lod-drop L`).
#[test]
fn one_level_most_levels_and_a_threshold_above_every_detail() {
    let p = ripples(32);
    let data: Vec<f64> = p.data.iter().map(|&v| v as f64).collect();
    let s = scene(Method::Complete, Kernel::Tent, (30.0, 30.0, 1.0));
    let reference = complete_render::<f32>(&s, &p);
    for levels in [1, 5] {
        let (bytes, r) = compress(
            p.dims,
            &data,
            Wavelet::BSpline2,
            levels,
            Drop::Threshold(0.0),
        )
        .unwrap();
        assert!(r.mean_abs_error < 1e-7, "levels {levels}: {r:?}");
        let wr = wavelet_render::<f32>(&s, &bytes, Levels::all(Wavelet::BSpline2, levels), 32);
        let e = error(&wr, &reference);
        assert!(e.mean_abs <= 0.1, "levels {levels}: {e:?}");
    }
    let levels = 3;
    let (_, all) = coded(Wavelet::BSpline2, levels, Drop::Threshold(0.0));
    let (_, approx) = coded(Wavelet::BSpline2, levels, Drop::Threshold(1e9));
    let kept = Sparse::parse(&approx).unwrap().len();
    assert_eq!(
        kept,
        (32usize >> levels).pow(3),
        "only the approximation remains"
    );
    let only_approx =
        wavelet_render::<f32>(&s, &approx, Levels::all(Wavelet::BSpline2, levels), 32);
    let mut lod = Levels::all(Wavelet::BSpline2, levels);
    lod.lod_drop = levels;
    let coarse = wavelet_render::<f32>(&s, &all, lod, 32);
    let e = error(&only_approx, &coarse);
    assert!(e.mean_abs <= 0.1, "{e:?}");
}

/// The command line's wavelet splatting uses each family's own scaling
/// function when no kernel is given, and its uncompressed image is then
/// `complete` with that kernel over the periodic volume (24³: divisible by
/// 2^3, not a power of two).
#[test]
fn the_command_line_splats_with_each_familys_own_kernel() {
    let d = dir("matched");
    let png = |name: &str, args: &[&str]| {
        render_png(
            &d.join(name),
            &[&["--phantom", "ripples:24"], args].concat(),
        )
    };
    for (w, kernel) in [
        ("haar", "box"),
        ("bspline2", "tent"),
        ("bspline3", "quadratic"),
        ("bspline4", "cubic"),
    ] {
        let wave = png(
            &format!("{w}.png"),
            &["--method", "wavelet", "--wavelet", w, "--levels", "3"],
        );
        let comp = png(
            &format!("{w}-c.png"),
            &[
                "--method",
                "complete",
                "--kernel",
                kernel,
                "--boundary",
                "periodic",
            ],
        );
        let mean = mean_abs_u8(&wave, &comp);
        eprintln!("{w}: {mean:.4} grey levels from complete with {kernel}");
        assert!(mean <= 0.1, "{w}: {mean}");
    }
    // A kernel given is used (and differs).
    let tent = png(
        "t.png",
        &[
            "--method",
            "wavelet",
            "--wavelet",
            "bspline3",
            "--levels",
            "3",
            "--kernel",
            "tent",
        ],
    );
    let own = png(
        "o.png",
        &[
            "--method",
            "wavelet",
            "--wavelet",
            "bspline3",
            "--levels",
            "3",
        ],
    );
    assert_ne!(tent, own);
    std::fs::remove_dir_all(&d).ok();
}

/// Any size: a volume whose sides are not multiples of 2^levels (the
/// default 41³ phantom, a 13×9×11 box) is transformed padded with zeros,
/// its box recorded in the `.hwv`; wavelet splatting renders exactly that
/// box — uncompressed it is `complete` with the zero boundary (the pad is
/// wider than the kernels' reach, so the periodic wrap brings only zeros).
#[test]
fn volumes_of_any_size_compress_and_render_their_own_box() {
    use hisplat_host::wavelets::volume_box;
    let d = dir("anysize");
    let png = |name: &str, args: &[&str]| render_png(&d.join(name), args);
    for (w, kernel) in [("bspline2", "tent"), ("bspline3", "quadratic")] {
        let wave = png(
            "w.png",
            &["--method", "wavelet", "--wavelet", w, "--levels", "3"],
        );
        let comp = png(
            "c.png",
            &[
                "--method",
                "complete",
                "--kernel",
                kernel,
                "--boundary",
                "zero",
            ],
        );
        let mean = mean_abs_u8(&wave, &comp);
        eprintln!("41³ {w}: {mean:.4} grey levels from complete with {kernel}, zero boundary");
        assert!(mean <= 0.1, "{w}: {mean}");
    }
    // The box travels in the file; decoding gives the volume back.
    let dims = [13usize, 9, 11];
    let data: Vec<f64> = (0..13 * 9 * 11)
        .map(|i| ((i * 37) % 101) as f64 / 100.0)
        .collect();
    let (bytes, r) = compress(dims, &data, Wavelet::BSpline2, 3, Drop::Threshold(0.0)).unwrap();
    assert_eq!(volume_box(&bytes).unwrap(), dims);
    assert_eq!(
        Sparse::parse(&bytes).unwrap().dims(),
        [16, 16, 16],
        "readers without the box see the padded volume"
    );
    let (back_dims, back) = decode(&bytes).unwrap();
    assert_eq!(back_dims, dims);
    let worst = back
        .iter()
        .zip(&data)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-5 && r.max_abs_error < 1e-5, "{worst} {r:?}");
    // A file of divisible dimensions has no box trailer and reads as before.
    let p = ripples(16);
    let flat: Vec<f64> = p.data.iter().map(|&v| v as f64).collect();
    let (b16, _) = compress(p.dims, &flat, Wavelet::Haar, 2, Drop::Threshold(0.0)).unwrap();
    assert_eq!(b16.len(), Sparse::parse(&b16).unwrap().entries_end());
    assert!(
        bytes.len() > Sparse::parse(&bytes).unwrap().entries_end(),
        "the padded one has its trailer"
    );
    assert_eq!(volume_box(&b16).unwrap(), [16, 16, 16]);
    std::fs::remove_dir_all(&d).ok();
}

/// `hisplat render ARGS` at 64², one thread, into `out`; its pixels.
fn render_png(out: &std::path::Path, args: &[&str]) -> Vec<u8> {
    let mut all = vec!["render", "--size", "64x64", "--threads", "1"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["-o", s(out)]);
    assert!(hisplat(&all), "{all:?}");
    png_pixels(out)
}

/// A `.hwv` keeps its volume's spacing: compressed from an anisotropic
/// NIfTI (box and spacing trailers both), it renders the image the file
/// renders compressed on the fly — not the unit-spacing one — and the box
/// still comes first for readers that know only it.
#[test]
fn compressed_volumes_keep_their_spacing() {
    use hisplat_host::wavelets::{volume_box, volume_spacing, with_spacing};
    let d = dir("spacing");
    let p = ripples(21);
    let nii = d.join("aniso.nii");
    hisplat_host::files::save(&nii, p.dims, [2.0, 1.0, 0.5], &p.data).unwrap();
    let hwv = d.join("aniso.hwv");
    let how = [
        "--wavelet",
        "bspline2",
        "--levels",
        "2",
        "--keep",
        "0.2",
        "--window",
        "0,1",
    ];
    let mut compress = vec!["compress", "--input", s(&nii), "-o", s(&hwv)];
    compress.extend_from_slice(&how);
    assert!(hisplat(&compress));
    let bytes = std::fs::read(&hwv).unwrap();
    assert_eq!(volume_spacing(&bytes).unwrap(), [2.0, 1.0, 0.5]);
    assert_eq!(volume_box(&bytes).unwrap(), [21, 21, 21]);
    let png = |name: &str, args: &[&str]| render_png(&d.join(name), args);
    // One transfer function for both (a file's default is fitted to it).
    let tf = "0,0,0,0,0;0.3,0.2,0.3,0.8,0;0.6,1,0.7,0.3,0.6;1,1,1,1,0.8";
    let stored = png(
        "stored.png",
        &["--method", "wavelet", "--input", s(&hwv), "--tf-points", tf],
    );
    let mut fly = vec!["--method", "wavelet", "--input", s(&nii), "--tf-points", tf];
    fly.extend_from_slice(&how);
    let on_the_fly = png("fly.png", &fly);
    let same = mean_abs_u8(&stored, &on_the_fly);
    assert!(same == 0.0, "the .hwv renders its own proportions: {same}");
    // Without the trailer the same coefficients render at unit spacing.
    let unit = d.join("unit.hwv");
    let end = Sparse::parse(&bytes).unwrap().entries_end();
    std::fs::write(&unit, &bytes[..end + 16]).unwrap();
    let flat = png(
        "unit.png",
        &[
            "--method",
            "wavelet",
            "--input",
            s(&unit),
            "--tf-points",
            tf,
        ],
    );
    assert!(
        mean_abs_u8(&flat, &stored) > 1.0,
        "spacing changes the image"
    );
    // Unit spacing writes nothing.
    let mut b = bytes[..end + 16].to_vec();
    with_spacing(&mut b, [1.0; 3]);
    assert_eq!(b.len(), end + 16);
    std::fs::remove_dir_all(&d).ok();
}

/// A frame's linear colours and opacities rendered by the core alone, in
/// bands of `rows` (the host's `render` attaches its caches itself).
fn core_frame<N: Num>(plan: &Plan, c: Sparse, rows: u32) -> Vec<[f32; 4]> {
    core_frame_stats::<N>(plan, c, rows).0
}

fn core_frame_stats<N: Num>(plan: &Plan, c: Sparse, rows: u32) -> (Vec<[f32; 4]>, Stats) {
    let s = plan.scene();
    let mut stats = Stats::default();
    let mut tables = vec![N::ZERO; plan.memory(1, 1).unwrap().tables()];
    let frame = Frame::wavelet(plan, c, &mut tables).unwrap();
    let mut out = vec![[0f32; 4]; (s.width * s.height) as usize];
    for tile in bands(s.width, s.height, rows) {
        let mut work = vec![N::ZERO; plan.memory(tile.w, tile.h).unwrap().work()];
        stats += frame
            .render_tile_observed(
                tile,
                &mut work,
                |x, y, px| out[(y * s.width + x) as usize] = px,
                |_| {},
            )
            .unwrap();
    }
    (out, stats)
}

/// Three-level B-spline (m = 3) coefficients below `cut` dropped, encoded.
fn encoded_above(c: &[f64], dims: [usize; 3], cut: f64) -> Vec<u8> {
    let kept: Vec<f64> = c
        .iter()
        .map(|&v| if v.abs() < cut { 0.0 } else { v })
        .collect();
    encoded(&kept, dims, Wavelet::BSpline3, 3)
}

fn largest_diff(a: &[[f32; 4]], b: &[[f32; 4]]) -> f32 {
    let d = a.iter().flatten().zip(b.iter().flatten());
    d.map(|(x, y)| (x - y).abs()).fold(0.0, f32::max)
}

/// The caller's caches of a wavelet volume change no byte (the sorted
/// order) or only the rounding (a coarse grid synthesised once), for
/// planes across each axis, every tile height and level of detail, in f32
/// and Q15.16.
#[test]
fn sorted_coefficients_and_coarse_grids_render_the_same_frame() {
    let dims = [32, 16, 24];
    let (_, c) = mallat(dims, Wavelet::BSpline3, 3);
    // Thresholded: most detail coefficients gone, as a compressed file.
    let bytes = encoded_above(&c, dims, 0.02);
    let plain = Sparse::parse(&bytes).unwrap();
    let mut checked = 0;
    // Views whose slicing axis is x, y and z, one oblique.
    for (case, view) in [
        (90.0, 0.0, 1.0),
        (0.0, 80.0, 1.2),
        (10.0, 5.0, 0.8),
        (35.0, 30.0, 1.0),
    ]
    .into_iter()
    .enumerate()
    {
        let mut s = scene(Method::Complete, Kernel::Quadratic, view);
        (s.width, s.height) = (48, 40);
        for lod_drop in [0, 1, 2] {
            s.method = Method::Wavelet(Levels {
                lod_drop,
                ..Levels::all(Wavelet::BSpline3, 3)
            });
            let plan = Plan::new(&s, dims, [1.0; 3]).unwrap();
            let axis = plan.axes().a;
            let (ne, ns) = Order::lens(&plain, axis);
            let (mut e, mut st) = (vec![Entry::default(); ne], vec![0; ns]);
            let sorted = plain
                .with_order(Order::build(&plain, axis, &mut e, &mut st).unwrap())
                .unwrap();
            for rows in [7, 1, 40] {
                let reference = core_frame::<f32>(&plan, plain, rows);
                let top = reference.iter().map(|p| p[3]).fold(0.0, f32::max);
                assert!(top > 0.05, "case {case}: blank ({top})");
                let same = core_frame::<f32>(&plan, sorted, rows);
                assert_eq!(same, reference, "case {case} rows {rows}: the order");
                let q = core_frame::<Q16>(&plan, plain, rows);
                assert_eq!(
                    core_frame::<Q16>(&plan, sorted, rows),
                    q,
                    "case {case}: Q16"
                );
                for grid in 0..=3 {
                    let (nv, nsc) = Coarse::lens(&plain, grid).unwrap();
                    let (mut v, mut sc) = (vec![0.0; nv], vec![0.0; nsc]);
                    let coarse = Coarse::build(&plain, grid, axis, &mut v, &mut sc).unwrap();
                    let both = sorted.with_coarse(coarse).unwrap();
                    let d = largest_diff(&core_frame::<f32>(&plan, both, rows), &reference);
                    assert!(d < 2e-5, "case {case} grid {grid} rows {rows}: {d}");
                    let dq = largest_diff(&core_frame::<Q16>(&plan, both, rows), &q);
                    assert!(dq < 2e-3, "case {case} grid {grid} rows {rows}: Q16 {dq}");
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 4 * 3 * 3 * 4);
    // Caches of other bytes are refused; an order serves its axis only.
    let other = bytes.clone();
    let foreign = Sparse::parse(&other).unwrap();
    let (ne, ns) = Order::lens(&foreign, 0);
    let (mut e, mut st) = (vec![Entry::default(); ne], vec![0; ns]);
    let order = Order::build(&foreign, 0, &mut e, &mut st).unwrap();
    assert!(plain.with_order(order).is_err());
    assert!(plain.order(0).is_none() && foreign.with_order(order).unwrap().order(0).is_some());
    assert!(foreign.with_order(order).unwrap().order(1).is_none());
}

/// A brick summary of the reconstruction skips what the transfer function
/// makes transparent and changes no byte, in f32 and Q15.16, for planes
/// across each axis, on a padded volume thresholded (ringing around the
/// empty half).
#[test]
fn a_reconstructions_brick_summary_skips_without_changing_a_byte() {
    // 29 × 13 × 21 pads to 32 × 16 × 24 (three levels): the far faces are
    // padded, the near faces see them through the periodic wrap.
    let (dims, padded) = ([29, 13, 21], [32, 16, 24]);
    let mut v = grid(padded, |f| {
        let [x, y, z] = [0, 1, 2].map(|a| f[a] * padded[a] as f64);
        let inside = (0..3).all(|a| f[a] * (padded[a] as f64) < dims[a] as f64);
        // An empty half along x, a dense slab at the far x face.
        if !inside || x < 16.0 {
            0.0
        } else if x > 25.0 {
            0.9
        } else {
            0.5 + 0.3 * (y * 0.5).sin() * (z * 0.4).cos()
        }
    });
    let mut scratch = vec![0.0; scratch_len(padded)];
    decompose(Wavelet::BSpline3, &mut v, padded, 3, &mut scratch, &mut 0).unwrap();
    let bytes = encoded_above(&v, padded, 0.01);
    let plain = Sparse::parse(&bytes).unwrap();
    let summary = reconstruction_bricks(&plain, dims).unwrap();
    // Transparent up to 0.2: the empty half, ringing included.
    const TF: &str = "0,0,0,0,0;0.2,0,0,0,0;0.5,1,0.7,0.3,0.5;1,1,1,1,0.8";
    let mut skipped = 0;
    for view in [
        (90.0, 0.0, 1.0),
        (-90.0, 10.0, 1.0),
        (0.0, 80.0, 1.2),
        (10.0, 5.0, 0.8),
        (35.0, 30.0, 1.0),
    ] {
        let mut s = scene(
            Method::Wavelet(Levels::all(Wavelet::BSpline3, 3)),
            Kernel::Quadratic,
            view,
        );
        (s.width, s.height) = (48, 40);
        s.transfer =
            hisplat_host::scene::parse_tf("0,0,0,0,0;0.2,0,0,0,0;0.5,1,0.7,0.3,0.5;1,1,1,1,0.8")
                .unwrap();
        let plan = Plan::new(&s, dims, [1.0; 3]).unwrap();
        let with = plain.with_bricks(Bricks::view(&summary, dims).unwrap());
        for rows in [5, 40] {
            let (a, sa) = core_frame_stats::<f32>(&plan, plain, rows);
            let (b, sb) = core_frame_stats::<f32>(&plan, with, rows);
            assert!(a.iter().any(|p| p[3] > 0.05), "{view:?}: blank");
            assert_eq!(a, b, "{view:?} rows {rows}: f32");
            assert_eq!(
                core_frame::<Q16>(&plan, plain, rows),
                core_frame::<Q16>(&plan, with, rows),
                "{view:?}: Q16"
            );
            assert!(sb.pixel_visits <= sa.pixel_visits);
            skipped += sa.pixel_visits - sb.pixel_visits;
        }
    }
    assert!(skipped > 1000, "nothing was skipped ({skipped})");
    // It bounds the whole reconstruction: a render that drops a level or
    // keeps one band reconstructs something else and ignores it (the same
    // scene with every level skips: the control).
    let all = Levels::all(Wavelet::BSpline3, 3);
    for (lv, skips) in [
        (all, true),
        (Levels { lod_drop: 1, ..all }, false),
        (
            Levels {
                band: Some(2),
                ..all
            },
            false,
        ),
    ] {
        let mut s = scene(Method::Wavelet(lv), Kernel::Quadratic, (0.0, 80.0, 1.2));
        (s.width, s.height) = (48, 40);
        s.transfer = hisplat_host::scene::parse_tf(TF).unwrap();
        let plan = Plan::new(&s, dims, [1.0; 3]).unwrap();
        let with = plain.with_bricks(Bricks::view(&summary, dims).unwrap());
        let (a, sa) = core_frame_stats::<f32>(&plan, plain, 40);
        let (b, sb) = core_frame_stats::<f32>(&plan, with, 40);
        assert_eq!(a, b, "{lv:?}");
        assert_eq!(sb.pixel_visits < sa.pixel_visits, skips, "{lv:?}");
    }
}

/// `--sparse-levels` trades memory for speed, not the image: the phantom
/// compressed to 5 %, every level synthesised once, all but the finest,
/// or none, renders within rounding of the others (and with empty-space
/// skipping on and off).
#[test]
fn sparse_levels_change_the_memory_not_the_image() {
    let d = dir("sparse-levels");
    let png = |name: &str, n: &str, skip: &str| {
        render_png(
            &d.join(name),
            &[
                "--method",
                "wavelet",
                "--wavelet",
                "bspline3",
                "--levels",
                "2",
                "--keep",
                "0.05",
                "--sparse-levels",
                n,
                "--skip-empty",
                skip,
            ],
        )
    };
    let reference = png("ref.png", "2", "off");
    assert!(reference.iter().any(|&v| v > 40), "blank");
    for (n, skip) in [
        ("0", "on"),
        ("1", "on"),
        ("2", "on"),
        ("0", "off"),
        ("1", "off"),
    ] {
        let mean = mean_abs_u8(&png("p.png", n, skip), &reference);
        assert!(
            mean <= 0.01,
            "--sparse-levels {n} --skip-empty {skip}: {mean}"
        );
    }
}

/// `compress` stores the brick summary of what the file reconstructs; a
/// render reads it instead of synthesising the volume for it: the same
/// image as without it, and a summary that says nothing shows makes the
/// frame black (so it is read).
#[test]
fn a_compressed_file_stores_its_brick_summary() {
    use hisplat_host::wavelets::{stored_bricks, volume_box};
    let d = dir("stored-bricks");
    let hwv = d.join("r.hwv");
    let args = ["--wavelet", "bspline3", "--levels", "2", "--keep", "0.05"];
    let mut compress = vec!["compress", "--phantom", "ripples:29", "-o", s(&hwv)];
    compress.extend_from_slice(&args);
    assert!(hisplat(&compress));
    let bytes = std::fs::read(&hwv).unwrap();
    let c = Sparse::parse(&bytes).unwrap();
    assert_eq!(volume_box(&bytes).unwrap(), [29; 3]);
    let stored = stored_bricks(&bytes).unwrap().expect("a summary");
    assert_eq!(stored, reconstruction_bricks(&c, [29; 3]).unwrap());
    let png = |name: &str, file: &std::path::Path, skip: &str| {
        render_png(
            &d.join(name),
            &[
                "--method",
                "wavelet",
                "--input",
                s(file),
                "--skip-empty",
                skip,
            ],
        )
    };
    let with = png("with.png", &hwv, "on");
    assert!(with.iter().any(|&v| v > 40), "blank");
    assert_eq!(with, png("off.png", &hwv, "off"));
    // Cut off, the render builds the summary itself: the same image.
    let cut = d.join("cut.hwv");
    let at = bytes.len() - 8 - 8 * stored.len();
    std::fs::write(&cut, &bytes[..at]).unwrap();
    assert_eq!(stored_bricks(&bytes[..at]).unwrap(), None);
    assert_eq!(with, png("cut.png", &cut, "on"));
    // A summary that says every brick is empty is believed.
    let mut lie = bytes[..at + 8].to_vec();
    for _ in &stored {
        lie.extend_from_slice(&0f32.to_le_bytes());
        lie.extend_from_slice(&0f32.to_le_bytes());
    }
    let liar = d.join("lie.hwv");
    std::fs::write(&liar, &lie).unwrap();
    let black = png("lie.png", &liar, "on");
    assert!(
        black.iter().all(|&v| v < 8),
        "the stored summary was not read"
    );
    std::fs::remove_dir_all(&d).ok();
}

/// Every detail band of the default phantom shows something from the
/// command line alone: windowed symmetrically onto the diverging table
/// (zero at 0.5), both signs visible; a window given by hand moves it, and
/// a band past the levels names the valid range.
#[test]
fn bands_show_from_the_command_line() {
    let d = dir("bands");
    let band = |b: &str, extra: &[&str]| {
        let mut args = vec!["--method", "wavelet", "--levels", "2", "--band", b];
        args.extend_from_slice(extra);
        render_png(&d.join(format!("band{b}.png")), &args)
    };
    for b in ["0", "1"] {
        let px = band(b, &[]);
        // Blue (negative) and red (positive) pixels both appear.
        let (mut blue, mut red) = (0, 0);
        for p in px.chunks_exact(3) {
            let (r, b) = (i32::from(p[0]), i32::from(p[2]));
            blue += usize::from(b > r + 20);
            red += usize::from(r > b + 20);
        }
        let n = px.len() / 3;
        assert!(
            blue * 50 > n && red * 50 > n,
            "band {b}: {blue} blue, {red} red of {n}"
        );
        let shifted = band(b, &["--band-window", "-0.01,0.05"]);
        assert!(
            mean_abs_u8(&px, &shifted) > 1.0,
            "band {b}: the window changed nothing"
        );
    }
    let out = d.join("band2.png");
    assert!(!hisplat(&[
        "render",
        "--method",
        "wavelet",
        "--levels",
        "2",
        "--band",
        "2",
        "-o",
        s(&out),
    ]));
}
