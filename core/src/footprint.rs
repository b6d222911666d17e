//! Footprint tables and per-plane slice weights.
//!
//! High-resolution splatting keeps the sheet parallel to the slice, so a
//! separable kernel's footprint is the product of two 1D tables of `h` sampled
//! at the sheet resolution `k`: `table[t] = h(t / k)` for `|t| <= T`. Voxel
//! centres fall on sheet samples (`k` is an integer), so the table is exact
//! at every sample it is read at: table lookup is never the accuracy limit.
//!
//! Along the slicing axis each plane gets a short list of weights, one per
//! slice in reach ([`Taps`]): the full integral of `h` for `fast`, the slab
//! integral `∫_slab h / thickness` for `complete` (eq 4.6–4.7, end slabs
//! clipped to the box), the point value `h(z - k)` for `intermediate`.
//!
//! Standard splatting needs the view-dependent footprint: the 3D kernel
//! integrated along the view ray, tabulated on the image plane.

use crate::kernel::{gauss_legendre, Kernel};
use crate::num::Num;
use crate::plan::{Method, Plan};

/// Most slices one plane reads (`2 * MAX_RADIUS + 3`).
pub const MAX_TAPS: usize = 20;

/// Weights of the slices `first, first+1, …` for one plane.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Taps<N> {
    pub first: i64,
    pub weights: [N; MAX_TAPS],
    pub len: usize,
}

/// Builds the 1D value table `h(t / k)`, `t = -T..=T`, into `out`.
pub(crate) fn build_values<N: Num>(kernel: Kernel, k: u32, out: &mut [N], sat: &mut u32) {
    let t_half = (out.len() / 2) as i64;
    for (i, o) in out.iter_mut().enumerate() {
        *o = N::from_f64(kernel.eval((i as i64 - t_half) as f64 / k as f64), sat);
    }
}

/// The slice weights of the plane at `z` (index units along the slicing
/// axis).
pub(crate) fn taps<N: Num>(plan: &Plan, z: f64, sat: &mut u32) -> Taps<N> {
    let kernel = plan.scene.kernel;
    let r = kernel.radius();
    let mut t = Taps {
        first: 0,
        weights: [N::ZERO; MAX_TAPS],
        len: 0,
    };
    let mut push = |first: i64, idx: i64, w: f64, t: &mut Taps<N>| {
        if t.len == 0 {
            t.first = first;
        }
        let slot = (idx - t.first) as usize;
        if slot < MAX_TAPS {
            t.weights[slot] = N::from_f64(w, sat);
            t.len = slot + 1;
        }
    };
    match plan.scene.method {
        Method::Fast => {
            let zk = libm::floor(z + 0.5) as i64;
            push(zk, zk, kernel.integral(-r, r), &mut t);
        }
        Method::Complete => {
            let (lo, hi) = plan.slab(z);
            let first = libm::ceil(lo - r) as i64;
            let last = libm::floor(hi + r) as i64;
            for s in first..=last {
                let c = s as f64;
                let w = if hi > lo {
                    kernel.integral(lo - c, hi - c) / (hi - lo)
                } else {
                    // A one-slice-thick volume: the slab degenerates to a plane.
                    kernel.eval(z - c)
                };
                push(first, s, w, &mut t);
            }
        }
        _ => {
            let first = libm::ceil(z - r) as i64;
            let last = libm::floor(z + r) as i64;
            for s in first..=last {
                push(first, s, kernel.eval(z - s as f64), &mut t);
            }
        }
    }
    t
}

/// Builds standard splatting's footprint: `F(x, y) = ∫ h3(x r + y u + t e) dt`
/// on a `side × side` grid of `res` samples per world unit centred on the
/// voxel, with `h3(w) = h(w_x/s_x) h(w_y/s_y) h(w_z/s_z)`.
pub(crate) fn build_view_footprint<N: Num>(plan: &Plan, out: &mut [N], sat: &mut u32) {
    let side = plan.std_side;
    let res = plan.scene.footprint_res as f64;
    let c = (side / 2) as f64;
    let kernel = plan.scene.kernel;
    let b = plan.basis;
    let sp = plan.spacing;
    let reach = plan.std_half;
    // 16 pieces of 8-point Gauss–Legendre along the ray.
    const PIECES: usize = 16;
    for j in 0..side {
        for i in 0..side {
            let (x, y) = ((i as f64 - c) / res, (c - j as f64) / res);
            let p0: [f64; 3] = core::array::from_fn(|a| x * b.right[a] + y * b.up[a]);
            let h3 = |t: f64| {
                let mut v = 1.0;
                for a in 0..3 {
                    v *= kernel.eval((p0[a] + t * b.eye[a]) / sp[a]);
                }
                v
            };
            let mut sum = 0.0;
            let step = 2.0 * reach / PIECES as f64;
            for p in 0..PIECES {
                let lo = -reach + p as f64 * step;
                sum += gauss_legendre(h3, lo, lo + step);
            }
            out[j * side + i] = N::from_f64(sum, sat);
        }
    }
}
