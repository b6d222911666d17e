//! hisplat-core on a Cortex-M4F: renders the ripples phantom tile by tile
//! into an Rgb565 framebuffer from static buffers sized by the core's plan at
//! compile time, prints each frame's checksum and statistics over
//! semihosting, and exits with success.
//!
//! Run with `cargo run --release` in this folder (QEMU `mps2-an386`).

#![no_std]
#![no_main]

use core::sync::atomic::{AtomicU32, Ordering};

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::debug;
use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::{OriginDimensions, Size};
use embedded_graphics_core::pixelcolor::raw::RawU16;
use embedded_graphics_core::pixelcolor::Rgb565;
#[cfg(feature = "scene-m")]
use embedded_graphics_core::pixelcolor::Rgb888;
use embedded_graphics_core::prelude::RawData;
use embedded_graphics_core::Pixel;
#[cfg(any(feature = "scene-a", feature = "scene-b", feature = "scene-c"))]
use hisplat_core::draw_tile;
#[cfg(feature = "scene-c")]
use hisplat_core::sparse::Sparse;
#[cfg(feature = "scene-b")]
use hisplat_core::Fast32;
#[cfg(any(feature = "scene-a", feature = "scene-c", feature = "scene-m"))]
use hisplat_core::Q16;
#[cfg(feature = "scene-m")]
use hisplat_core::{magnify, to_rgb8};
use hisplat_core::{Error, Frame, Input, Num, Plan, Rect, Samples, Scene, Stats, Volume};
#[cfg(feature = "text")]
use panic_semihosting as _;

/// `hprintln!` with the `text` feature; nothing without (defmt carries the
/// same facts).
macro_rules! say {
    ($($t:tt)*) => {
        #[cfg(feature = "text")]
        cortex_m_semihosting::hprintln!($($t)*);
    };
}

/// Without text output a panic is logged through defmt and ends the run
/// with failure.
#[cfg(not(feature = "text"))]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    defmt::error!("panic");
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

mod log;
// Shared with the host's test; a build of some scenes leaves some unused.
#[allow(dead_code)]
mod scenes;
mod sizes {
    include!(concat!(env!("OUT_DIR"), "/sizes.rs"));
}

use scenes::{N as N_SIDE, SIZE};

/// A framebuffer display: the same `DrawTarget` a real panel driver offers.
struct Framebuffer {
    px: &'static mut [u16; (SIZE * SIZE) as usize],
}

impl OriginDimensions for Framebuffer {
    fn size(&self) -> Size {
        Size::new(SIZE, SIZE)
    }
}

impl DrawTarget for Framebuffer {
    type Color = Rgb565;
    type Error = core::convert::Infallible;
    fn draw_iter<I: IntoIterator<Item = Pixel<Rgb565>>>(
        &mut self,
        pixels: I,
    ) -> Result<(), Self::Error> {
        for Pixel(p, c) in pixels {
            if let (Ok(x), Ok(y)) = (u32::try_from(p.x), u32::try_from(p.y)) {
                if x < SIZE && y < SIZE {
                    self.px[(y * SIZE + x) as usize] = RawU16::from(c).into_inner();
                }
            }
        }
        Ok(())
    }
}

impl Framebuffer {
    /// FNV-1a of the pixels as little-endian Rgb565 bytes.
    fn checksum(&self) -> u32 {
        scenes::fnv1a(self.px.iter().flat_map(|p| p.to_le_bytes()))
    }
}

/// SysTick wraps (24-bit counter at the processor clock).
static WRAPS: AtomicU32 = AtomicU32::new(0);

#[exception]
fn SysTick() {
    WRAPS.fetch_add(1, Ordering::Relaxed);
}

/// Processor-clock ticks since start (SysTick counts down from 2^24 - 1).
fn ticks() -> u64 {
    loop {
        let w = WRAPS.load(Ordering::Relaxed);
        let v = cortex_m::peripheral::SYST::get_current();
        if WRAPS.load(Ordering::Relaxed) == w {
            return w as u64 * (1 << 24) + (0x00FF_FFFF - v) as u64;
        }
    }
}

// Log lines carry the processor-clock tick they were written at.
defmt::timestamp!("{=u64}", ticks());

const PAINT: u32 = 0x5AFE_C0DE;

extern "C" {
    static mut __sheap: u32;
    static _stack_start: u32;
}

/// Fills the unused stack below the current frame with a pattern.
fn paint_stack() {
    let lo = core::ptr::addr_of_mut!(__sheap) as usize;
    let sp = cortex_m::register::msp::read() as usize - 256;
    let mut a = (lo + 3) & !3;
    while a < sp {
        // SAFETY: [__sheap, sp) is RAM that no static and no live stack
        // frame uses (the stack grows down towards __sheap).
        unsafe { core::ptr::write_volatile(a as *mut u32, PAINT) };
        a += 4;
    }
}

/// Bytes of stack used so far: from the top of RAM down to the deepest
/// word that no longer holds the pattern.
fn stack_high_water() -> usize {
    let lo = core::ptr::addr_of_mut!(__sheap) as usize;
    let top = core::ptr::addr_of!(_stack_start) as usize;
    let mut a = (lo + 3) & !3;
    // SAFETY: reads of painted, word-aligned RAM below the stack.
    while a < top && unsafe { core::ptr::read_volatile(a as *const u32) } == PAINT {
        a += 4;
    }
    top - a
}

/// One scene's static tables and work buffers in `N`, sized by the build
/// script (each use is its own pair of statics, taken once).
macro_rules! buffers {
    ($n:ty) => {
        (
            cortex_m::singleton!(: [$n; sizes::TABLES] = [<$n as Num>::ZERO; sizes::TABLES])
                .unwrap(),
            cortex_m::singleton!(: [$n; sizes::WORK] = [<$n as Num>::ZERO; sizes::WORK]).unwrap(),
        )
    };
}

/// The value, or a reported failure of `what`.
fn ok<T>(what: &str, r: Result<T, Error>) -> T {
    r.unwrap_or_else(|e| fail(what, e))
}

/// Renders one frame of `scene` tile by tile — over the volume samples, or
/// the compressed coefficients read in place from flash; returns statistics
/// and ticks (planning and tables included).
#[cfg(any(feature = "scene-a", feature = "scene-b", feature = "scene-c"))]
fn render<N: Num>(
    scene: &Scene,
    input: Input,
    tables: &mut [N],
    work: &mut [N],
    fb: &mut Framebuffer,
) -> (Stats, u64) {
    // Each frame's stack high-water mark is its own.
    paint_stack();
    let start = ticks();
    let stats = each_tile(
        scene,
        input,
        tables,
        scenes::tiles(scene),
        |frame, tile| match draw_tile(frame, tile, work, fb) {
            Ok(s) => s,
            Err(e) => fail("tile", e),
        },
    );
    (stats, ticks() - start)
}

/// Plans `scene`, builds its tables and hands every tile of `tiles` to
/// `draw`; the statistics of the frame (the tables' saturations included).
fn each_tile<N: Num>(
    scene: &Scene,
    input: Input,
    tables: &mut [N],
    tiles: impl Iterator<Item = Rect>,
    mut draw: impl FnMut(&Frame<N>, Rect) -> Stats,
) -> Stats {
    let plan = ok("plan", Plan::new(scene, [N_SIDE; 3], [1.0; 3]));
    let frame = ok("tables", Frame::from_input(&plan, input, tables));
    let mut stats = Stats {
        saturations: frame.setup_saturations() as u64,
        ..Stats::default()
    };
    for tile in tiles {
        stats += draw(&frame, tile);
    }
    stats
}

/// Renders `scene` (at its own, smaller size) into `coarse` (8-bit RGB), then
/// magnifies it into the framebuffer; statistics and ticks (planning,
/// tables and the magnification included).
#[cfg(feature = "scene-m")]
fn render_magnified<N: Num>(
    scene: &Scene,
    input: Input,
    (tables, work): (&mut [N], &mut [N]),
    coarse: &mut [u8],
    fb: &mut Framebuffer,
) -> (Stats, u64) {
    paint_stack();
    let start = ticks();
    let w = scene.width;
    let stats = each_tile(
        scene,
        input,
        tables,
        scenes::coarse_tiles(scene),
        |frame, tile| {
            let drawn = frame.render_tile(tile, work, |x, y, c| {
                let i = 3 * (y * w + x) as usize;
                if let Some(px) = coarse.get_mut(i..i + 3) {
                    px.copy_from_slice(&to_rgb8(c));
                }
            });
            ok("tile", drawn)
        },
    );
    let shown = magnify(
        coarse,
        (w, scene.height),
        (SIZE, SIZE),
        |x, y, [r, g, b]| {
            let px = Rgb565::from(Rgb888::new(r, g, b));
            fb.px[(y * SIZE + x) as usize] = RawU16::from(px).into_inner();
        },
    );
    ok("magnify", shown);
    (stats, ticks() - start)
}

fn fail(what: &str, e: impl core::fmt::Display + defmt::Format) -> ! {
    defmt::error!("{=str}: {}", what, e);
    say!("error: {}: {}", what, e);
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

/// One frame's result line: `kind` is "scene" (a firmware scene) or
/// "knob" (scene (a) with a knob turned).
fn report(kind: &str, name: &str, fb: &Framebuffer, s: Stats, instructions: u64) {
    defmt::info!(
        "{=str} {=str}: fnv1a {=u32:08x}, {=u64} splats, {=u64} sheet samples, {=u64} saturations, {=u64} instructions, stack high-water {=usize} bytes",
        kind,
        name,
        fb.checksum(),
        s.splats,
        s.sheet_samples,
        s.saturations,
        instructions,
        stack_high_water()
    );
    say!(
        "{} {}: fnv1a {:08x} splats {} sheet_samples {} saturations {} instructions {}",
        kind,
        name,
        fb.checksum(),
        s.splats,
        s.sheet_samples,
        s.saturations,
        instructions
    );
}

#[entry]
fn main() -> ! {
    paint_stack();
    let mut cp = cortex_m::Peripherals::take().unwrap();
    cp.SYST.set_clock_source(SystClkSource::Core);
    cp.SYST.set_reload(0x00FF_FFFF);
    cp.SYST.clear_current();
    cp.SYST.enable_interrupt();
    cp.SYST.enable_counter();
    // The counter starts at 0 and reloads on its first tick.
    while cortex_m::peripheral::SYST::get_current() == 0 {}

    // Calibration: a loop of exactly two instructions per iteration.
    let t0 = ticks();
    let n: u32 = 1_000_000;
    // SAFETY: a register-only countdown loop.
    unsafe { core::arch::asm!("1:", "subs {0}, {0}, #1", "bne 1b", inout(reg) n => _) };
    let per_tick = (2 * n as u64 + (ticks() - t0) / 2) / (ticks() - t0);
    say!("calibration: {} instructions per SysTick tick", per_tick);
    defmt::info!(
        "calibration: {=u64} instructions per SysTick tick",
        per_tick
    );

    let volume =
        cortex_m::singleton!(: [u8; N_SIDE * N_SIDE * N_SIDE] = [0; N_SIDE * N_SIDE * N_SIDE])
            .unwrap();
    let fb = cortex_m::singleton!(: [u16; (SIZE * SIZE) as usize] = [0; (SIZE * SIZE) as usize])
        .unwrap();
    let mut fb = Framebuffer { px: fb };
    let t0 = ticks();
    scenes::ripples_u8(volume);
    let gen = ticks() - t0;
    #[cfg_attr(not(any(feature = "scene-a", feature = "scene-b")), allow(unused))]
    let vol = ok("volume", Volume::new(Samples::U8(volume), [N_SIDE; 3]));
    say!(
        "hisplat firmware: ripples {}^3 generated in {} instructions; tables {} + work {} elements",
        N_SIDE,
        gen * per_tick,
        sizes::TABLES,
        sizes::WORK
    );
    defmt::info!(
        "ripples {=usize}^3 generated in {=u64} instructions; buffers: tables {=usize} + work {=usize} elements",
        N_SIDE,
        gen * per_tick,
        sizes::TABLES,
        sizes::WORK
    );

    // The fixed-point scenes share one pair of buffers.
    #[cfg(any(feature = "scene-a", feature = "scene-c", feature = "scene-m"))]
    let (tables, work) = buffers!(Q16);

    #[cfg(feature = "scene-a")]
    {
        let scene = scenes::ripples_scene();
        let (s, t) = render::<Q16>(&scene, vol.into(), tables, work, &mut fb);
        report("scene", "a (complete, tent, fixed)", &fb, s, t * per_tick);
    }

    #[cfg(feature = "knobs")]
    for (name, scene) in scenes::knobs() {
        fb.px.fill(0);
        let (s, t) = render::<Q16>(&scene, vol.into(), tables, work, &mut fb);
        report("knob", name, &fb, s, t * per_tick);
    }
    #[cfg(feature = "scene-m")]
    {
        const LEN: usize = (3 * scenes::COARSE * scenes::COARSE) as usize;
        let coarse = cortex_m::singleton!(: [u8; LEN] = [0; LEN]).unwrap();
        let (name, scene) = scenes::magnified();
        let (s, t) = render_magnified::<Q16>(&scene, vol.into(), (tables, work), coarse, &mut fb);
        report("knob", name, &fb, s, t * per_tick);
    }

    #[cfg(feature = "scene-b")]
    {
        let scene = scenes::ripples_scene();
        let (tables, work) = buffers!(f32);
        let (s, t) = render::<f32>(&scene, vol.into(), tables, work, &mut fb);
        report("scene", "b (complete, tent, f32)", &fb, s, t * per_tick);

        let (tables, work) = buffers!(Fast32);
        let (s, t) = render::<Fast32>(&scene, vol.into(), tables, work, &mut fb);
        report(
            "scene",
            "b' (complete, tent, f32 + micromath)",
            &fb,
            s,
            t * per_tick,
        );
    }

    #[cfg(feature = "scene-c")]
    {
        let coeffs = ok("flash volume", Sparse::parse(scenes::HWV));
        let wavelet = scenes::wavelet_scene();
        let (s, t) = render::<Q16>(&wavelet, coeffs.into(), tables, work, &mut fb);
        report(
            "scene",
            "c (wavelet from flash, fixed)",
            &fb,
            s,
            t * per_tick,
        );
    }

    // Since the last frame began (each frame repaints the stack).
    say!(
        "stack high-water mark of the last frame: {} bytes",
        stack_high_water()
    );
    defmt::info!(
        "done; stack high-water mark of the last frame {=usize} bytes",
        stack_high_water()
    );
    debug::exit(debug::EXIT_SUCCESS);
    loop {
        cortex_m::asm::wfi();
    }
}
