//! A frame assembled from tiles of any shape, on any number of threads, is
//! bit-identical to the full frame, for every method and numeric type.

mod common;

use common::*;
use hisplat_core::{
    Camera, Classify, Method, Num, Plan, Rect, Samples, Scene, Splat, Volume, Warp, Q16,
};
use hisplat_host::scene::ripples_scene;
use hisplat_host::{bands, render};

fn grid(w: u32, h: u32, tw: u32, th: u32) -> Vec<Rect> {
    Rect::new(0, 0, w, h).tiles(tw, th).collect()
}

/// `Rect::tiles` covers its rectangle exactly once, in tiles of at most the
/// size asked for, whatever the remainders (and a zero side counts as one).
#[test]
fn tiles_cover_the_rectangle_once() {
    for (area, tw, th) in [
        (Rect::new(0, 0, 128, 128), 32, 32),
        (Rect::new(3, 5, 50, 17), 7, 4),
        (Rect::new(0, 0, 9, 1), 4, 8),
        (Rect::new(2, 2, 5, 5), 0, 0),
        (Rect::new(0, 0, 6, 6), 100, 100),
    ] {
        let mut hits = vec![0u32; (area.x + area.w) as usize * (area.y + area.h) as usize];
        let stride = (area.x + area.w) as usize;
        for t in area.tiles(tw, th) {
            assert!(
                t.w >= 1 && t.h >= 1 && t.w <= tw.max(1) && t.h <= th.max(1),
                "{t:?}"
            );
            for y in t.y..t.y + t.h {
                for x in t.x..t.x + t.w {
                    hits[y as usize * stride + x as usize] += 1;
                }
            }
        }
        for y in 0..area.y + area.h {
            for x in 0..area.x + area.w {
                let inside = x >= area.x && y >= area.y;
                assert_eq!(
                    hits[y as usize * stride + x as usize],
                    inside as u32,
                    "{area:?} {x},{y}"
                );
            }
        }
    }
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
        for variant in 0..7 {
            let mut s = ripples_scene(tuned(method, 0.7, 2), 29, 23);
            s.camera = Camera {
                azimuth: 33.0,
                elevation: -21.0,
                zoom: 1.4,
                pan: [0.0; 2],
                roll: 0.0,
            };
            match variant {
                0 => {}
                1 => s.shading = None,
                2 => s.absorption_only = true,
                3 if matches!(
                    method,
                    Method::Fast | Method::Complete | Method::Intermediate { .. }
                ) =>
                {
                    s.preintegration = Some(33);
                }
                3 => continue,
                // Finished pixels shrink each tile's live rectangle, which
                // depends on the tile: the frame must not.
                4 => s.early_termination = 0.3,
                // A plane every few slices (17 slices: `fast` at 0, 3, …,
                // 15, its last slab reaching 16; `complete` at 0, 2, …, 16).
                5 if matches!(method, Method::Fast | Method::Complete) => {
                    s.stride = if method == Method::Fast { 3 } else { 2 };
                    s.early_termination = 0.3;
                    s.preintegration = (method == Method::Fast).then_some(33);
                }
                5 => continue,
                _ => {
                    s.classify = Classify::Sheet;
                    if !matches!(method, Method::Standard { .. }) {
                        s.splat = Splat::PerVoxel;
                    }
                }
            }
            check::<f32>(&s, vol);
            check::<Q16>(&s, vol);
            if !matches!(method, Method::Raycast { .. } | Method::Standard { .. }) {
                // Composited in sheet space and warped once: the tiles'
                // intermediate samples overlap, and agree.
                s.warp = Warp::Once;
                check::<f32>(&s, vol);
                check::<Q16>(&s, vol);
            }
        }
    }
}
