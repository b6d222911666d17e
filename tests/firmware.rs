//! Bit-exactness across instruction sets: the host renders the firmware's
//! scenes with the same core code and must produce the checksums and
//! counters the firmware printed under QEMU (Cortex-M4F), recorded in
//! `firmware-example/expected.txt`. CI runs the firmware and compares its
//! output with the same file, so host and device are tied together.

use embedded_graphics_core::pixelcolor::raw::RawU16;
use embedded_graphics_core::pixelcolor::{Rgb565, Rgb888};
use embedded_graphics_core::prelude::RawData;
use hisplat_core::sparse::Sparse;
use hisplat_core::wavelet::Wavelet;
use hisplat_core::{
    magnify, to_rgb8, Fast32, Frame, Method, Num, Plan, Samples, Scene, Stats, Volume, Q16,
};
use hisplat_host::metrics::compare_values;
use hisplat_host::scene::reference_of;
use hisplat_host::wavelets::{compress, Drop};

#[allow(dead_code)]
mod scenes {
    include!("../firmware-example/src/scenes.rs");
}

/// The line the firmware prints for a scene (without the device-only
/// instruction count).
fn render<N: Num>(name: &str) -> String {
    let scene = if name.starts_with("c ") {
        scenes::wavelet_scene()
    } else {
        scenes::ripples_scene()
    };
    render_image::<N>(&format!("scene {name}"), &scene).0
}

/// What the firmware prints for `scene` under `label` (checksum of the
/// framebuffer it leaves, counters), and the scene's 8-bit image.
fn render_image<N: Num>(label: &str, scene: &Scene) -> (String, Vec<u8>) {
    let (rgb, stats) = render_rgb::<N>(scene, scenes::TILE, scenes::tiles(scene));
    // Drawn into the framebuffer's corner.
    let mut fb = vec![0u16; (scenes::SIZE * scenes::SIZE) as usize];
    for (i, px) in rgb.chunks_exact(3).enumerate() {
        let (x, y) = (i as u32 % scene.width, i as u32 / scene.width);
        fb[(y * scenes::SIZE + x) as usize] = rgb565(px);
    }
    (line(label, &fb, stats), rgb)
}

#[test]
fn host_renders_the_bytes_the_firmware_printed() {
    let expected: Vec<&str> = include_str!("../firmware-example/expected.txt")
        .lines()
        .collect();
    // Every firmware scene, in the order the firmware prints them.
    let host = [
        render::<Q16>("a (complete, tent, fixed)"),
        render::<f32>("b (complete, tent, f32)"),
        render::<Fast32>("b' (complete, tent, f32 + micromath)"),
        render::<Q16>("c (wavelet from flash, fixed)"),
    ];
    assert_eq!(expected, host);
}

/// Scene (c)'s flash image is what the host's `compress` writes, so the
/// committed bytes cannot drift from the code.
#[test]
fn the_flash_volume_is_the_hosts_compression() {
    let p = hisplat_host::phantom::ripples(32);
    let data: Vec<f64> = p.data.iter().map(|&v| v as f64).collect();
    let (bytes, r) = compress(p.dims, &data, Wavelet::BSpline2, 3, Drop::Keep(0.05)).unwrap();
    assert!(r.retained <= 0.05);
    assert!(
        bytes == scenes::HWV,
        "re-run the command in scenes::HWV's docs"
    );
}

/// What the firmware prints for the magnified knob (its framebuffer:
/// `scene` rendered in Q15.16 at its own size, magnified to the display's),
/// and the displayed 8-bit image.
fn render_magnified(label: &str, scene: &Scene) -> (String, Vec<u8>) {
    let (w, h) = (scene.width, scene.height);
    let (coarse, stats) =
        render_rgb::<Q16>(scene, scenes::COARSE_TILE, scenes::coarse_tiles(scene));
    let side = scenes::SIZE;
    let mut fb = vec![0u16; (side * side) as usize];
    let mut rgb = vec![0u8; 3 * (side * side) as usize];
    magnify(&coarse, (w, h), (side, side), |x, y, c| {
        rgb[3 * (y * side + x) as usize..][..3].copy_from_slice(&c);
        fb[(y * side + x) as usize] = rgb565(&c);
    })
    .unwrap();
    (line(label, &fb, stats), rgb)
}

/// `scene`'s 8-bit image rendered in `N` over `tiles` (buffers for tiles of
/// `tile`), as the firmware renders it, and the frame's counters.
fn render_rgb<N: Num>(
    scene: &Scene,
    tile: [u32; 2],
    tiles: impl Iterator<Item = hisplat_core::Rect>,
) -> (Vec<u8>, Stats) {
    let volume = ripples();
    let vol = Volume::new(Samples::U8(&volume), [scenes::N; 3]).unwrap();
    let plan = Plan::new(scene, vol.dims(), vol.spacing()).unwrap();
    let m = plan.memory(tile[0], tile[1]).unwrap();
    let mut tables = vec![N::ZERO; m.tables()];
    let mut work = vec![N::ZERO; m.work()];
    let frame = if matches!(scene.method, Method::Wavelet(_)) {
        Frame::wavelet(&plan, Sparse::parse(scenes::HWV).unwrap(), &mut tables).unwrap()
    } else {
        Frame::new(&plan, vol, &mut tables).unwrap()
    };
    let w = scene.width;
    let mut rgb = vec![0u8; 3 * (w * scene.height) as usize];
    let mut stats = Stats {
        saturations: frame.setup_saturations() as u64,
        ..Stats::default()
    };
    for tile in tiles {
        stats += frame
            .render_tile(tile, &mut work, |x, y, c| {
                rgb[3 * (y * w + x) as usize..][..3].copy_from_slice(&to_rgb8(c));
            })
            .unwrap();
    }
    (rgb, stats)
}

/// An 8-bit RGB pixel as the framebuffer's Rgb565 word.
fn rgb565(c: &[u8]) -> u16 {
    RawU16::from(Rgb565::from(Rgb888::new(c[0], c[1], c[2]))).into_inner()
}

/// The firmware's result line for a framebuffer and the frame's counters.
fn line(label: &str, fb: &[u16], stats: Stats) -> String {
    format!(
        "{label}: fnv1a {:08x} splats {} sheet_samples {} saturations {}",
        scenes::fnv1a(fb.iter().flat_map(|p| p.to_le_bytes())),
        stats.splats,
        stats.sheet_samples,
        stats.saturations
    )
}

/// The firmware's phantom: `scenes::ripples_u8` into a fresh volume.
fn ripples() -> Vec<u8> {
    let mut volume = vec![0u8; scenes::N * scenes::N * scenes::N];
    scenes::ripples_u8(&mut volume);
    volume
}

/// The f64 ray-cast reference image of `scene` (8-bit RGB).
fn reference_image(scene: &Scene) -> Vec<u8> {
    let volume = ripples();
    let vol = Volume::new(Samples::U8(&volume), [scenes::N; 3]).unwrap();
    let s = reference_of(scene);
    let plan = Plan::new(&s, vol.dims(), vol.spacing()).unwrap();
    hisplat_host::render::<f64>(&plan, vol, &[plan.full_frame()], 2)
        .unwrap()
        .image
        .rgb
}

/// Mean absolute error (0–255) of `rgb` against `reference`.
fn mean_error(rgb: &[u8], reference: &[u8]) -> f64 {
    let grey = |v: &u8| *v as f64;
    compare_values(rgb.iter().map(grey), reference.iter().map(grey)).mean_abs
}

/// The math-backend trade of the firmware scene, measured on the host (the
/// device renders the same bytes): mean error of each numeric type against
/// the f64 ray-cast reference.
#[test]
fn math_backends_against_the_f64_reference() {
    let a = scenes::ripples_scene();
    let reference = reference_image(&a);
    let err = |rgb: Vec<u8>| mean_error(&rgb, &reference);
    let (fixed, f32_, fast) = (
        err(render_image::<Q16>("a", &a).1),
        err(render_image::<f32>("b", &a).1),
        err(render_image::<Fast32>("b'", &a).1),
    );
    eprintln!(
        "mean error vs f64 reference: fixed {fixed:.3}, f32 {f32_:.3}, f32 + micromath {fast:.3}"
    );
    assert!(
        (fixed - f32_).abs() < 0.05,
        "fixed point tracks f32: {fixed} vs {f32_}"
    );
    assert!(
        fast >= f32_ - 0.05 && fast < f32_ + 5.0,
        "micromath: {fast} vs {f32_}"
    );
}

/// The device's knob table (firmware built with `knobs`; `knobs.sh`, CI):
/// the firmware's frames are the host's (`firmware-example/knobs.txt`), and
/// what each knob costs in accuracy — the mean error against the f64
/// ray-cast reference of the same scene — measured here.
#[test]
fn knob_frames_are_the_firmwares_and_cost_what_they_say() {
    let expected: Vec<&str> = include_str!("../firmware-example/knobs.txt")
        .lines()
        .collect();
    let mut lines = Vec::new();
    let mut images = Vec::new();
    for (name, scene) in scenes::knobs() {
        let (line, rgb) = render_image::<Q16>(&format!("knob {name}"), &scene);
        let e = mean_error(&rgb, &reference_image(&scene));
        eprintln!("knob {name}: mean error {e:.3} against its f64 reference");
        lines.push(line);
        images.push(rgb);
    }
    // The magnified frame: the coarse render shown at the display's size,
    // against the reference of the 128 × 128 frame of (a) itself.
    let (name, coarse) = scenes::magnified();
    let (line, rgb) = render_magnified(&format!("knob {name}"), &coarse);
    let reference = reference_image(&scenes::ripples_scene());
    let grey = |v: &u8| *v as f64;
    let m = compare_values(rgb.iter().map(grey), reference.iter().map(grey));
    let e = m.mean_abs;
    eprintln!(
        "knob {name}: mean error {e:.3} against (a)'s f64 reference (rmse {:.3}, max {})",
        m.rmse, m.max_abs
    );
    assert!(
        e <= 8.0,
        "the magnified frame is {e} grey levels off (a)'s reference"
    );
    lines.push(line);
    assert_eq!(expected, lines);
    // Early termination leaves less than `t` of the light behind a pixel,
    // and no sample is brighter than ambient + diffuse + specular: the
    // terminated frame is within that much (and the rounding) of (a).
    let [(_, a), (_, early), ..] = scenes::knobs();
    let sh = a.shading.unwrap();
    let bound = early.early_termination * (sh.ambient + sh.diffuse + sh.specular) * 255.0 + 1.0;
    let worst = images[0]
        .iter()
        .zip(&images[1])
        .map(|(&x, &y)| x.abs_diff(y))
        .max();
    assert!(
        worst.is_some_and(|w| (w as f32) <= bound),
        "early termination moved a pixel by {worst:?} > {bound}"
    );
}

/// Q15.16 with every operation counted: the same values (each method is
/// `Q16`'s), so a frame rendered with it is the device's frame, and the
/// counts are what that frame computes.
mod counted {
    use hisplat_core::{Num, Q16};
    use std::cell::Cell;
    use std::cmp::Ordering;

    /// The operations counted.
    #[derive(Clone, Copy)]
    pub enum Op {
        AddSub,
        Mul,
        Div,
        Lerp,
        Sqrt,
        Exp,
        Table,
        Convert,
        Compare,
        FromF64,
    }

    /// Each operation's name and the instructions of its shortest Thumb-2
    /// sequence with Q15.16's rounding — bare, and with the range tests
    /// saturation needs and one instruction per comparison — in [`Op`]
    /// order. Bare: add ADDS+BVS; mul MOV (the rounding half), SMLAL, LSR,
    /// ORR; div UDIV with the magnitudes, the rounding and the sign; lerp
    /// SUB, mul's four, ADD; sqrt VMOV, VCVT, VSQRT, VMUL, VCVT, VMOV and one
    /// correction step; exp a 9-term Horner evaluation; a table position MUL
    /// and its split; a conversion one; a comparison and the frame's double
    /// precision setup nothing. With range tests: mul's and div's high-word
    /// TEQ+BNE, lerp's guard BVS+CMP, CMP for a comparison.
    pub const OPS: [(&str, u64, u64); 10] = [
        ("add/sub", 2, 2),
        ("mul", 4, 6),
        ("div", 6, 8),
        ("lerp", 6, 8),
        ("sqrt", 8, 8),
        ("exp", 20, 20),
        ("table", 2, 2),
        ("convert", 1, 1),
        ("compare", 0, 1),
        ("from f64", 0, 0),
    ];
    pub type Counts = [u64; 10];

    thread_local!(static COUNTS: Cell<Counts> = const { Cell::new([0; 10]) });

    fn count(op: Op) {
        COUNTS.with(|c| {
            let mut v = c.get();
            v[op as usize] += 1;
            c.set(v);
        });
    }

    /// The counts so far on this thread, and a fresh start.
    pub fn take() -> Counts {
        COUNTS.with(|c| c.replace([0; 10]))
    }

    #[derive(Clone, Copy, Default, Debug)]
    pub struct Counted(Q16);

    impl PartialEq for Counted {
        fn eq(&self, o: &Self) -> bool {
            count(Op::Compare);
            self.0 == o.0
        }
    }

    impl PartialOrd for Counted {
        fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
            count(Op::Compare);
            self.0.partial_cmp(&o.0)
        }
    }

    impl Num for Counted {
        const ZERO: Self = Counted(Q16::ZERO);
        const ONE: Self = Counted(Q16::ONE);
        const NAME: &'static str = "fixed (counted)";
        fn from_f64(x: f64, sat: &mut u32) -> Self {
            count(Op::FromF64);
            Counted(Q16::from_f64(x, sat))
        }
        fn from_f32(x: f32, sat: &mut u32) -> Self {
            count(Op::Convert);
            Counted(Q16::from_f32(x, sat))
        }
        fn from_fraction(x: f32, sat: &mut u32) -> Self {
            count(Op::Convert);
            Counted(Q16::from_fraction(x, sat))
        }
        fn to_f32(self) -> f32 {
            count(Op::Convert);
            self.0.to_f32()
        }
        fn add(self, o: Self, sat: &mut u32) -> Self {
            count(Op::AddSub);
            Counted(self.0.add(o.0, sat))
        }
        fn sub(self, o: Self, sat: &mut u32) -> Self {
            count(Op::AddSub);
            Counted(self.0.sub(o.0, sat))
        }
        fn mul(self, o: Self, sat: &mut u32) -> Self {
            count(Op::Mul);
            Counted(self.0.mul(o.0, sat))
        }
        fn div(self, o: Self, sat: &mut u32) -> Self {
            count(Op::Div);
            Counted(self.0.div(o.0, sat))
        }
        fn lerp(self, to: Self, t: Self, sat: &mut u32) -> Self {
            count(Op::Lerp);
            Counted(self.0.lerp(to.0, t.0, sat))
        }
        fn exp_neg(self) -> Self {
            count(Op::Exp);
            Counted(self.0.exp_neg())
        }
        fn sqrt(self) -> Self {
            count(Op::Sqrt);
            Counted(self.0.sqrt())
        }
        fn table_pos(self, last: usize) -> (usize, Self) {
            count(Op::Table);
            let (i, f) = self.0.table_pos(last);
            (i, Counted(f))
        }
        fn from_unorm8(v: u8) -> Self {
            count(Op::Convert);
            Counted(Q16::from_unorm8(v))
        }
        fn from_unorm16(v: u16) -> Self {
            count(Op::Convert);
            Counted(Q16::from_unorm16(v))
        }
        fn max(self, o: Self) -> Self {
            count(Op::Compare);
            Counted(Num::max(self.0, o.0))
        }
        fn min(self, o: Self) -> Self {
            count(Op::Compare);
            Counted(Num::min(self.0, o.0))
        }
    }
}

/// The counting type renders scene (a)'s device frame (asserted: the
/// firmware's line); what that frame computes, and the fewest Cortex-M4
/// instructions the arithmetic alone needs (no loads, stores or loop
/// control), are printed for the README's comparison with the 10 frames/s
/// budget (13.4 M instructions at 168 MHz, CPI 1.25).
#[test]
fn counted_arithmetic_of_scene_a_renders_the_devices_frame() {
    use counted::{take, Counted, OPS};
    let a = scenes::ripples_scene();
    take();
    let (line, _) = render_image::<Counted>("scene a (complete, tent, fixed)", &a);
    let counts = take();
    assert_eq!(
        line,
        include_str!("../firmware-example/expected.txt")
            .lines()
            .next()
            .unwrap()
    );
    let (mut bare, mut checked) = (0, 0);
    for (&(name, b, c), n) in OPS.iter().zip(counts) {
        eprintln!("scene a: {n:>9} {name}");
        (bare, checked) = (bare + n * b, checked + n * c);
    }
    for (what, floor) in [("bare", bare), ("with range tests", checked)] {
        eprintln!(
            "scene a: arithmetic {what}: {floor} instructions = {:.1} frames/s at 168 MHz, CPI 1.25",
            168e6 / (1.25 * floor as f64)
        );
    }
}
