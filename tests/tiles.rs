//! A frame assembled from tiles of any shape, on any number of threads, is
//! bit-identical to the full frame, for every method and numeric type.

mod common;

use common::*;
use hisplat_core::{Camera, Classify, Method, Num, Plan, Rect, Samples, Scene, Splat, Volume, Q16};
use hisplat_host::scene::ripples_scene;
use hisplat_host::{bands, render};

fn grid(w: u32, h: u32, tw: u32, th: u32) -> Vec<Rect> {
    let mut v = Vec::new();
    for y in (0..h).step_by(th as usize) {
        for x in (0..w).step_by(tw as usize) {
            v.push(Rect::new(x, y, tw.min(w - x), th.min(h - y)));
        }
    }
    v
}

fn check<N: Num>(s: &Scene, vol: Volume) {
    let plan = Plan::new(s, vol.dims(), vol.spacing()).unwrap();
    let full = render::<N>(&plan, vol, &[plan.full_frame()], 1).unwrap();
    for (tiles, threads) in [
        (grid(s.width, s.height, 7, 5), 2),
        (bands(s.width, s.height, 1), 3),
        (grid(s.width, s.height, 1, 1), 2),
        (grid(s.width, s.height, 13, 29), 1),
    ] {
        let t = render::<N>(&plan, vol, &tiles, threads).unwrap();
        assert!(
            t.linear
                .iter()
                .zip(&full.linear)
                .all(|(a, b)| a.map(f32::to_bits) == b.map(f32::to_bits)),
            "{:?} {} {:?}: tiles differ from the full frame",
            s.method,
            N::NAME,
            tiles.len()
        );
    }
}

#[test]
fn tiles_and_threads_do_not_change_a_bit() {
    let ph = ripples(17);
    let vol = Volume::new(Samples::F32(&ph.data), ph.dims).unwrap();
    for method in METHODS {
        for variant in 0..5 {
            let mut s = ripples_scene(method, 29, 23);
            s.camera = Camera {
                azimuth: 33.0,
                elevation: -21.0,
                zoom: 1.4,
            };
            s.step = 0.7;
            s.slices = 2;
            match variant {
                0 => {}
                1 => s.shading = None,
                2 => s.absorption_only = true,
                3 if matches!(
                    method,
                    Method::Fast | Method::Complete | Method::Intermediate
                ) =>
                {
                    s.preintegration = Some(33);
                }
                3 => continue,
                _ => {
                    s.classify = Classify::Sheet;
                    if method != Method::Standard {
                        s.splat = Splat::PerVoxel;
                    }
                }
            }
            check::<f32>(&s, vol);
            check::<Q16>(&s, vol);
        }
    }
}
