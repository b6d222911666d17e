//! Early termination's error bound: a pixel stops once its transmittance
//! falls below `t`, so what it misses is less than `t` times the brightest
//! colour a sample can add (1 unshaded; ambient + diffuse + specular
//! shaded). The command line's default, 2^-10, is checked on every method
//! over the ripples and a blob phantom, shaded and not.

mod common;

use common::*;
use hisplat_core::{Method, Samples, Volume};
use hisplat_host::scene::{parse_tf, DEFAULT_EARLY_TERMINATION, SMOOTH_SURFACE_TF};

#[test]
fn the_default_termination_moves_no_pixel_beyond_its_bound() {
    let ph = ripples(33);
    let vol = Volume::new(Samples::F32(&ph.data), ph.dims).unwrap();
    // An opaque preset, where termination stops rays early.
    let opaque = parse_tf("0,0,0,0,0;0.3,0.9,0.6,0.3,0;0.5,1,0.8,0.5,0.95;1,1,1,1,1").unwrap();
    let mut worst = 0.0f32;
    let mut stopped = 0;
    for (case, method) in [
        Method::Fast,
        Method::Complete,
        Method::Intermediate { slices: 2 },
        Method::Raycast { step: 0.5 },
        Method::STANDARD,
    ]
    .into_iter()
    .enumerate()
    {
        for shaded in [false, true] {
            for tf in [&opaque, &parse_tf(SMOOTH_SURFACE_TF).unwrap()] {
                let mut s = smooth_scene(method, 48, 40, (25.0 + 20.0 * case as f64, 30.0, 1.3));
                s.transfer = tf.clone();
                if !shaded {
                    s.shading = None;
                }
                let full = render_tiles::<f32>(&s, vol, &[full_frame(&s)]);
                s.early_termination = DEFAULT_EARLY_TERMINATION;
                let cut = render_tiles::<f32>(&s, vol, &[full_frame(&s)]);
                let light = s
                    .shading
                    .map_or(1.0, |sh| sh.ambient + sh.diffuse + sh.specular);
                let bound = DEFAULT_EARLY_TERMINATION * light + 1e-6;
                let d = max_linear_diff(&full, &cut);
                assert!(d <= bound, "{method:?} shaded {shaded}: {d} > {bound}");
                worst = worst.max(d / bound);
                stopped += usize::from(full.linear != cut.linear);
            }
        }
    }
    // The bound is reached in part, and termination did stop rays.
    assert!(stopped > 5, "termination changed {stopped} frames");
    eprintln!("worst pixel change: {worst:.2} of the bound");
}

/// Finished pixels cost nothing: a tile reconstructs only what its
/// unfinished pixels read and stops once all have finished, so an opaque
/// scene cut into small tiles reconstructs far fewer sheet samples with
/// termination than without — and every tiling gives the same bits.
#[test]
fn finished_tiles_stop_reconstructing() {
    let ph = ripples(33);
    let vol = Volume::new(Samples::F32(&ph.data), ph.dims).unwrap();
    let opaque = parse_tf("0,0,0,0,0;0.2,0.9,0.6,0.3,0.9;1,1,1,1,1").unwrap();
    for method in [
        Method::Fast,
        Method::Complete,
        Method::Intermediate { slices: 2 },
    ] {
        for once in [false, true] {
            let mut s = smooth_scene(method, 64, 48, (35.0, 25.0, 1.2));
            s.transfer = opaque.clone();
            s.shading = None;
            if once {
                s.warp = hisplat_core::Warp::Once;
            }
            let tiles: Vec<_> = full_frame(&s).tiles(8, 8).collect();
            let all = render_tiles::<f32>(&s, vol, &tiles);
            s.early_termination = DEFAULT_EARLY_TERMINATION;
            let cut = render_tiles::<f32>(&s, vol, &tiles);
            let whole = render_tiles::<f32>(&s, vol, &[full_frame(&s)]);
            let (a, c) = (all.stats.sheet_samples, cut.stats.sheet_samples);
            assert!(
                c * 2 < a,
                "{method:?} once {once}: {c} sheet samples with termination, {a} without"
            );
            assert!(
                cut.linear
                    .iter()
                    .zip(&whole.linear)
                    .all(|(x, y)| x.map(f32::to_bits) == y.map(f32::to_bits)),
                "{method:?} once {once}: 8 x 8 tiles differ from the whole frame"
            );
        }
    }
}
