//! # hisplat-core
//!
//! A `#![no_std]`, heap-free volume renderer built on high-resolution
//! splatting (the thesis on high-resolution and wavelet splatting, chapter 4). The same code runs in
//! a Cortex-M4F firmware, in bit-exact test benches and on a desktop.
//!
//! ## Architecture
//!
//! One frame flows through stages, each a folder of the source whose
//! module documentation says what enters and what leaves it (docs/DESIGN.md
//! has the table):
//!
//! 1. **What** (`scene`): the [`Scene`] — [`Method`] with the parameters
//!    only it reads, kernel, camera, transfer function, shading, knobs.
//!    The data (`input`, [`wavelet`]): a [`Volume`] of the caller's samples,
//!    a closed-form [`Field`], or compressed coefficients read in place —
//!    one [`Input`].
//! 2. **Plan** (`plan`, [`Plan::new`]): validate the scene, then decide the
//!    principal axis, the front-to-back plane order, the sheet resolution
//!    `k`, the per-plane affine warp sheet → image, and the exact buffer
//!    lengths ([`Plan::memory`], which asks each method for its own) for
//!    the shared tables and one tile's work. Nothing is allocated: the
//!    caller provides both buffers.
//! 3. **Tables** ([`Frame::new`], [`Frame::from_input`]): the
//!    classification table (slab thickness and view-angle correction baked
//!    in), the footprint tables, pre-integrated segments and the light,
//!    built into the caller's `tables` buffer.
//! 4. **Tiles** ([`Frame::render_tile`], the `method` stage): any rectangle
//!    of the image, with one context (plan, rectangle, counters) handed to
//!    every stage. For every plane: `reconstruct` the density sheet over
//!    just the region the tile reads ([`Splat::PerVoxel`] or
//!    [`Splat::Separable`]), `classify` and `shade` (one path for every
//!    method), warp it bilinearly into the tile and `composite` front to
//!    back. Sheet values never depend on the region, so tiles of any shape
//!    assemble into exactly the full frame, and the host can render tiles
//!    on many threads without changing a bit.
//! 5. **Output**: linear colour per pixel to a callback, [`to_rgb8`], or
//!    [`draw_tile`] into any `embedded_graphics` `DrawTarget`.
//!
//! Methods ([`Method`]): `Raycast` (reference), `Standard` (Westover),
//! `Fast`, `Complete` and `Intermediate` high-resolution splatting, and
//! `Wavelet` splatting of compressed coefficients read in place
//! ([`Frame::wavelet`] over a [`sparse::Sparse`]). [`wavelet`] holds periodic
//! wavelet transforms (1D and the 3D non-standard decomposition in Mallat
//! layout) over caller buffers, [`compress`] thresholding and its bounds.
//! A closed-form [`Field`] can be ray cast instead of samples
//! ([`Frame::field`]): the analytic reference a phantom's error is measured
//! against.
//!
//! ## Numbers
//!
//! Everything is generic over [`Num`]: `f32`, `f64` and the fixed-point
//! [`Q16`] (Q15.16). Fixed point saturates and counts every saturation in
//! [`Stats::saturations`]. f32 transcendentals come from `libm`, and no
//! operation is fused, so results are bit-identical on every target.
//!
//! ## Errors
//!
//! No input makes the core panic: sizes are checked when planning, buffers
//! when a frame or tile starts ([`Error::BufferTooSmall`] says how much is
//! needed), and everything after those checks indexes within bounds.
//!
//! ## Example
//!
//! ```
//! use hisplat_core::*;
//! let samples = [128u8; 8 * 8 * 8];
//! let vol = Volume::new(Samples::U8(&samples), [8, 8, 8]).unwrap();
//! let tf = TransferFunction::new(&[
//!     ControlPoint { density: 0.0, rgb: [0.0; 3], alpha: 0.0 },
//!     ControlPoint { density: 1.0, rgb: [1.0; 3], alpha: 0.5 },
//! ]).unwrap();
//! let mut scene = Scene::new(Method::Complete, tf);
//! scene.width = 16;
//! scene.height = 16;
//! let plan = Plan::new(&scene, vol.dims(), vol.spacing()).unwrap();
//! let mem = plan.memory(16, 16).unwrap();
//! let mut tables = vec![0f32; mem.tables()];
//! let mut work = vec![0f32; mem.work()];
//! let frame = Frame::new(&plan, vol, &mut tables).unwrap();
//! let mut image = [[0u8; 3]; 256];
//! frame.render_tile(plan.full_frame(), &mut work, |x, y, c| {
//!     image[(y * 16 + x) as usize] = to_rgb8(c);
//! }).unwrap();
//! assert!(image[8 * 16 + 8][0] > 0);
//! ```

#![no_std]
#![forbid(unsafe_code)]
#![warn(missing_docs)]
// `!(x > 0.0)` is how the core says "not positive, or NaN" on purpose.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Index loops over several parallel fixed-size arrays read better than zips.
#![allow(clippy::needless_range_loop)]

// The stages, in the order a frame passes through them (see the module
// docs of each): what to render, the input, the plan, then per tile
// reconstruct → classify → shade → composite, driven by a method.
mod classify;
mod composite;
mod frame;
mod input;
mod method;
mod output;
mod plan;
mod reconstruct;
mod scene;
mod shade;
pub mod wavelet;

mod error;
mod num;
mod stats;

pub use error::{Buffer, Error, Mismatch, Parameter, TfRule};
pub use frame::Frame;
pub use input::{Boundary, Bricks, Field, Input, Samples, Volume, BRICK, REACH};
pub use num::{Fast32, Num, Q16};
pub use output::{draw_tile, magnify, magnify_rows, to_rgb8, to_u8, DrawError};
pub use plan::{
    Axes, Memory, Plan, Rect, MAX_GRAD_REACH, MAX_IMAGE_SIDE, MAX_RAY_SAMPLES, MAX_RES, MAX_STRIDE,
};
pub use reconstruct::footprint::MAX_TAPS;
pub use reconstruct::spans::SPAN_LINES;
pub use scene::camera::{Basis, Camera};
pub use scene::kernel::{Kernel, MAX_RADIUS};
pub use scene::transfer::{alpha_to_tau, ControlPoint, TransferFunction, MAX_POINTS, TAU_MAX};
pub use scene::{Classify, Clip, Method, Mode, Scene, Shading, Splat, Warp};
pub use stats::Stats;
pub use wavelet::{coarse, compress, order, sparse, Levels};

/// Test inputs shared by the modules' tests.
#[cfg(test)]
mod testing {
    /// A deterministic spread of 32-bit patterns (xorshift32 from `seed`,
    /// which must not be zero).
    pub fn xorshift(seed: u32) -> impl Iterator<Item = u32> {
        let mut x = seed;
        core::iter::repeat_with(move || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x
        })
    }

    /// Draws in `0..m` (0 when `m` is 0) from [`xorshift`] of `seed`.
    pub fn below(seed: u32) -> impl FnMut(u32) -> u32 {
        let mut bits = xorshift(seed);
        move |m| bits.next().unwrap_or(0) % m.max(1)
    }

    /// A random computed sheet region (up to `w × h` samples, near the
    /// origin) and a region inside it, from `next(m)` in `0..m`.
    pub fn regions(
        next: &mut impl FnMut(u32) -> u32,
        (w, h): (u32, u32),
    ) -> (crate::plan::Region, crate::plan::Region) {
        use crate::plan::Region;
        let (m0, n0) = (next(5) as i64, next(5) as i64);
        let cr = Region {
            m0,
            m1: m0 + next(w) as i64,
            n0,
            n1: n0 + next(h) as i64,
        };
        let m0 = cr.m0 + next(cr.width() as u32) as i64;
        let n0 = cr.n0 + next(cr.height() as u32) as i64;
        let region = Region {
            m0,
            n0,
            m1: m0 + next((cr.m1 - m0 + 1) as u32) as i64,
            n1: n0 + next((cr.n1 - n0 + 1) as u32) as i64,
        };
        (cr, region)
    }
}
