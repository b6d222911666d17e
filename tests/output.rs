//! Drawing tiles into embedded-graphics displays, and the thesis's counters.

mod common;

use common::*;
use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::{OriginDimensions, Size};
use embedded_graphics_core::pixelcolor::{Gray8, Rgb565, Rgb888};
use embedded_graphics_core::Pixel;
use hisplat_core::*;
use hisplat_host::scene::ripples_scene;

/// A framebuffer display that counts how often each pixel is drawn.
struct Framebuffer<C> {
    w: u32,
    h: u32,
    px: Vec<Option<C>>,
    draws: Vec<u32>,
}

impl<C: PixelColor> Framebuffer<C> {
    fn new(w: u32, h: u32) -> Self {
        Framebuffer {
            w,
            h,
            px: vec![None; (w * h) as usize],
            draws: vec![0; (w * h) as usize],
        }
    }
}

use embedded_graphics_core::pixelcolor::PixelColor;

impl<C: PixelColor> OriginDimensions for Framebuffer<C> {
    fn size(&self) -> Size {
        Size::new(self.w, self.h)
    }
}

impl<C: PixelColor> DrawTarget for Framebuffer<C> {
    type Color = C;
    type Error = core::convert::Infallible;
    fn draw_iter<I: IntoIterator<Item = Pixel<C>>>(
        &mut self,
        pixels: I,
    ) -> Result<(), Self::Error> {
        for Pixel(p, c) in pixels {
            let i = (p.y as u32 * self.w + p.x as u32) as usize;
            self.px[i] = Some(c);
            self.draws[i] += 1;
        }
        Ok(())
    }
}

fn draw_all<C: PixelColor + From<Rgb888>>(
    s: &Scene,
    vol: Volume,
    tile_rows: u32,
) -> Framebuffer<C> {
    let plan = Plan::new(s, vol.dims(), vol.spacing()).unwrap();
    let m = plan.memory(s.width, tile_rows).unwrap();
    let mut tables = vec![0f32; m.tables()];
    let mut work = vec![0f32; m.work()];
    let frame = Frame::new(&plan, vol, &mut tables).unwrap();
    let mut fb = Framebuffer::new(s.width, s.height);
    for t in hisplat_host::bands(s.width, s.height, tile_rows) {
        draw_tile(&frame, t, &mut work, &mut fb).unwrap();
    }
    fb
}

#[test]
fn tiles_drawn_into_displays_equal_the_image_converted() {
    let ph = ripples(17);
    let vol = Volume::new(Samples::F32(&ph.data), ph.dims).unwrap();
    let s = ripples_scene(Method::Complete, 40, 30);
    let img = render_tiles::<f32>(&s, vol, &[Rect::new(0, 0, 40, 30)]).image;
    let expect = |i: usize| Rgb888::new(img.rgb[3 * i], img.rgb[3 * i + 1], img.rgb[3 * i + 2]);
    let fb: Framebuffer<Rgb888> = draw_all(&s, vol, 7);
    let fb565: Framebuffer<Rgb565> = draw_all(&s, vol, 4);
    let fb8: Framebuffer<Gray8> = draw_all(&s, vol, 30);
    for i in 0..(40 * 30) {
        assert_eq!(fb.draws[i], 1, "every pixel drawn exactly once");
        assert_eq!(fb.px[i], Some(expect(i)));
        assert_eq!(fb565.px[i], Some(Rgb565::from(expect(i))));
        assert_eq!(fb8.px[i], Some(Gray8::from(expect(i))));
    }
    assert!(img.rgb.iter().any(|&v| v > 0), "the scene shows something");
}

#[test]
fn counters_follow_the_thesis_definitions() {
    // A constant 8³ volume: every voxel is non-zero and is splatted.
    let n = 8usize;
    let samples = vec![100u8; n * n * n];
    let vol = Volume::new(Samples::U8(&samples), [n; 3]).unwrap();
    let mut s = ripples_scene(Method::Fast, 64, 64);
    s.camera.azimuth = 0.0;
    s.camera.elevation = 0.0;
    s.camera.zoom = 0.5; // the sheet lies well inside one full-frame tile
    s.shading = None;
    s.splat = Splat::PerVoxel;
    s.sheet_res = 2;
    let run = |s: &Scene| render_tiles::<f32>(s, vol, &[Rect::new(0, 0, 64, 64)]).stats;
    let fast = run(&s);
    // Fast: one projection per voxel (N_splat = n³).
    assert_eq!(fast.splats, (n * n * n) as u64);
    // Each tent footprint covers 2k+1 samples per axis, clipped to the sheet
    // (the thesis's (2 r k)² up to the zero-weight rims).
    let k = 2i64;
    let sheet = (n as i64 - 1) * k + 1;
    let per_axis: i64 = (0..n as i64)
        .map(|i| (i * k + k).min(sheet - 1) - (i * k - k).max(0) + 1)
        .sum();
    assert_eq!(fast.sheet_samples, (per_axis * per_axis) as u64 * n as u64);
    // Complete with the tent kernel: three slices per interior plane, two at
    // the ends, so N_splat = n² (3 (n - 2) + 2 · 2).
    s.method = Method::Complete;
    assert_eq!(run(&s).splats, (n * n * (3 * (n - 2) + 4)) as u64);
    // Ray casting counts samples instead.
    s.method = Method::RAYCAST;
    let rc = run(&s);
    assert_eq!((rc.splats, rc.sheet_samples), (0, 0));
    assert!(rc.ray_samples > 0);
}

/// Progress comes in the steps the plan announces — every plane of every
/// tile, every row for ray casting — and observing a tile changes none of
/// its bits.
#[test]
fn progress_counts_the_announced_steps_and_changes_nothing() {
    let ph = ripples(12);
    let vol = Volume::new(Samples::F32(&ph.data), ph.dims).unwrap();
    for method in Method::ON_SAMPLES {
        let scene = ripples_scene(method, 24, 17);
        let plan = Plan::new(&scene, vol.dims(), vol.spacing()).unwrap();
        let m = plan.memory(24, 5).unwrap();
        let mut tables = vec![0f32; m.tables()];
        let frame = Frame::new(&plan, vol, &mut tables).unwrap();
        let mut work = vec![0f32; m.work()];
        for tile in plan.full_frame().tiles(24, 5) {
            let (mut plain, mut observed, mut steps) = (Vec::new(), Vec::new(), 0);
            frame
                .render_tile(tile, &mut work, |_, _, c| plain.push(c))
                .unwrap();
            frame
                .render_tile_observed(
                    tile,
                    &mut work,
                    |_, _, c| observed.push([c[0], c[1], c[2]]),
                    |n| steps += n,
                )
                .unwrap();
            assert_eq!(plain, observed, "{method:?}");
            assert_eq!(steps, plan.progress_steps(tile), "{method:?} {tile:?}");
            assert!(steps > 1);
        }
    }
}

/// The host's renderer hands on every step a tile takes, the planes a
/// finished tile skips included: an opaque scene whose tiles stop early
/// still counts what the plan announced (the progress bar's total).
#[test]
fn the_host_counts_the_steps_of_tiles_that_stop_early() {
    use std::sync::atomic::{AtomicU64, Ordering};
    let ph = ripples(20);
    let vol = Volume::new(Samples::F32(&ph.data), ph.dims).unwrap();
    let mut scene = ripples_scene(Method::Fast, 32, 32);
    scene.transfer = hisplat_host::scene::parse_tf("0,0,0,0,0;0.2,1,1,1,1;1,1,1,1,1").unwrap();
    scene.early_termination = 0.01;
    let plan = Plan::new(&scene, vol.dims(), vol.spacing()).unwrap();
    let tiles: Vec<_> = plan.full_frame().tiles(8, 8).collect();
    let steps = AtomicU64::new(0);
    let calls = AtomicU64::new(0);
    let on_step = |n: u32| {
        steps.fetch_add(u64::from(n), Ordering::Relaxed);
        calls.fetch_add(1, Ordering::Relaxed);
    };
    hisplat_host::frame::render_with::<f32>(&plan, vol, &tiles, 2, &on_step).unwrap();
    let announced: u64 = tiles
        .iter()
        .map(|&t| u64::from(plan.progress_steps(t)))
        .sum();
    assert_eq!(steps.into_inner(), announced);
    // Some tile stopped before its last plane, or this proves nothing.
    assert!(calls.into_inner() < announced);
}
