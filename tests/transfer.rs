//! Transfer functions for real data: presets in Hounsfield units work on
//! an int16 CT whatever its window, ParaView colour maps and 3D Slicer
//! volume properties read as their authors wrote them, `--tf auto` finds
//! the object above the background, and colour maps colour it.

mod common;

use common::{dir, hisplat, mean_abs_u8, npy_file, png_pixels as pixels, s};
use hisplat_host::transfer::{Spec, Units};
use std::path::Path;

/// A 32³ int16 "CT" in HU as `.npy`: air (-1000), a soft-tissue ball
/// (40 HU) and a bone shell inside it (1200 HU).
fn ct(path: &Path) {
    let n = 32usize;
    let mut v = Vec::with_capacity(n * n * n);
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let r = [x, y, z].map(|c| c as f64 - 15.5);
                let r = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
                v.push(if r < 6.0 {
                    1200i16
                } else if r < 13.0 {
                    40
                } else {
                    -1000
                });
            }
        }
    }
    let body: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    std::fs::write(path, npy_file("<i2", false, [n; 3], &body)).unwrap();
}

#[test]
fn hounsfield_presets_work_on_a_ct_whatever_its_window() {
    let d = dir("tf-ct");
    let vol = d.join("ct.npy");
    ct(&vol);
    let render = |name: &str, extra: &[&str]| {
        let out = d.join(name);
        let mut args = vec![
            "render",
            "--input",
            s(&vol),
            "--tf",
            "ct-bone",
            "--size",
            "48x48",
            "--shading",
            "off",
        ];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["-o", s(&out)]);
        assert!(hisplat(&args));
        pixels(&out)
    };
    // The default window is the data range (-1000…1200); the preset is in
    // HU, so another window that holds the data draws the same bone.
    let default = render("a.png", &[]);
    let wide = render("b.png", &["--window", "-1024,3071"]);
    let m = mean_abs_u8(&default, &wide);
    assert!(m < 0.5, "{m}");
    // The bone shows; soft tissue (40 HU, below the preset's 327) does not:
    // the bone ball is 12 voxels across, the tissue ball 26.
    let lit = |img: &[u8]| {
        img.chunks_exact(3)
            .filter(|p| p.iter().any(|&c| c > 20))
            .count()
    };
    let n = lit(&default);
    assert!(n > 30 && n < 48 * 48 / 4, "{n} lit pixels");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn paraview_and_slicer_files_read_as_written() {
    let d = dir("tf-files");
    // A ParaView colour map (with opacity points), rescaled to the window.
    let pv = d.join("map.json");
    std::fs::write(
        &pv,
        r#"[{"Name": "test", "ColorSpace": "RGB",
             "RGBPoints": [-1, 0, 0, 1, 0, 1, 1, 1, 1, 1, 0, 0],
             "Points": [-1, 0, 0.5, 0, 1, 0.8, 0.5, 0]}]"#,
    )
    .unwrap();
    let spec = Spec::parse(s(&pv)).unwrap();
    assert_eq!(spec.units, Units::Relative);
    let p = spec.density_points((123.0, 456.0));
    assert_eq!(p.iter().map(|q| q[0]).collect::<Vec<_>>(), [0.0, 0.5, 1.0]);
    assert_eq!(p[1][1..], [1.0, 1.0, 1.0, 0.4]);
    assert_eq!(p[2][1..], [1.0, 0.0, 0.0, 0.8]);
    // A 3D Slicer volume property: opacity and colour in HU.
    let vp = d.join("bone.vp");
    std::fs::write(
        &vp,
        "1\n1\n0.1\n0.9\n0.2\n10\n6 -1000 0 200 0 1000 0.9\n4 0 1 255 1\n12 -1000 0 0 0 200 1 0.5 0.3 1000 1 1 1\n",
    )
    .unwrap();
    let spec = Spec::parse(s(&vp)).unwrap();
    assert_eq!(spec.units, Units::Data);
    assert_eq!(
        spec.points,
        vec![
            [-1000.0, 0.0, 0.0, 0.0, 0.0],
            [200.0, 1.0, 0.5, 0.3, 0.0],
            [1000.0, 1.0, 1.0, 1.0, 0.9]
        ]
    );
    // Through the window -1000…1000: 200 HU at density 0.6.
    let p = spec.density_points((-1000.0, 1000.0));
    assert!((p[1][0] - 0.6).abs() < 1e-12);
    // Both render.
    let out = d.join("x.png");
    for f in [&pv, &vp] {
        assert!(hisplat(&[
            "render",
            "--tf",
            s(f),
            "--size",
            "16x16",
            "-o",
            s(&out)
        ]));
    }
    // Damaged files say what is wrong.
    std::fs::write(
        &vp,
        "1\n1\n0.1\n0.9\n0.2\n10\n5 -1000 0 200 0 1000\n4 0 1 255 1\n4 0 0 0 0\n",
    )
    .unwrap();
    assert!(Spec::parse(s(&vp))
        .unwrap_err()
        .to_string()
        .contains("scalar opacity"));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn auto_finds_the_object_above_the_background_and_colour_maps_colour_it() {
    let d = dir("tf-auto");
    let vol = d.join("ct.npy");
    ct(&vol);
    let out = d.join("auto.png");
    let args = [
        "render",
        "--input",
        s(&vol),
        "--tf",
        "auto",
        "--size",
        "48x48",
        "--shading",
        "off",
        "--alpha",
    ];
    assert!(hisplat(&[&args[..], &["-o", s(&out)]].concat()));
    let grey = pixels(&out);
    // The air is transparent: the corners show nothing.
    assert_eq!(&grey[..4], &[0, 0, 0, 0]);
    let centre = (24 * 48 + 24) * 4;
    assert!(
        grey[centre] > 40 && grey[centre + 3] > 40,
        "the ball shows: {:?}",
        &grey[centre..centre + 4]
    );
    // A colour map changes the colours, not the opacities.
    assert!(hisplat(
        &[&args[..], &["--colormap", "hot", "-o", s(&out)]].concat()
    ));
    let hot = pixels(&out);
    let alpha = |img: &[u8]| img.chunks_exact(4).map(|p| p[3]).collect::<Vec<_>>();
    assert!(alpha(&grey) == alpha(&hot), "the opacities changed");
    assert!(hot[centre] > hot[centre + 2], "hot is red before blue");
    std::fs::remove_dir_all(&d).ok();
}

/// A file without --tf gets the fitted function: a signed statistic map
/// (mostly zero, −7.9…7.9) shows its positive blob, not a solid cube.
#[test]
fn a_file_without_a_transfer_function_gets_the_fitted_one() {
    let d = dir("tf-default");
    let n = 32usize;
    let mut v = Vec::with_capacity(n * n * n);
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let g = |cx: f64| {
                    let r2 = (x as f64 - cx).powi(2)
                        + (y as f64 - 16.0).powi(2)
                        + (z as f64 - 16.0).powi(2);
                    7.9 * (-r2 / 20.0).exp()
                };
                v.push((g(22.0) - g(10.0)) as f32);
            }
        }
    }
    let body: Vec<u8> = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    let p = d.join("stat.npy");
    std::fs::write(&p, npy_file("<f4", false, [n; 3], &body)).unwrap();
    let out = d.join("s.png");
    assert!(hisplat(&[
        "render",
        "--input",
        s(&p),
        "--size",
        "48x48",
        "--azimuth",
        "0",
        "--elevation",
        "0",
        "--zoom",
        "1",
        "--alpha",
        "-o",
        s(&out)
    ]));
    let img = pixels(&out);
    let alpha = |x: usize, y: usize| img[(y * 48 + x) * 4 + 3];
    assert_eq!(alpha(0, 0), 0, "the zero background is transparent");
    // x = 22 of 31 lies right of the centre, x = 10 left.
    assert!(
        alpha(32, 24) > 100,
        "the positive blob shows: {}",
        alpha(32, 24)
    );
    assert!(
        alpha(15, 24) < 10,
        "the negative side stays transparent: {}",
        alpha(15, 24)
    );
    std::fs::remove_dir_all(&d).ok();
}
