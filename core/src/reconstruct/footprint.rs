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

use crate::num::Num;
use crate::plan::Plan;
use crate::scene::kernel::{gauss_legendre, Kernel};
use crate::scene::Method;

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

/// Half-width (in half-integer steps) of the cumulative table of
/// `complete`: offsets `|x| <= ceil(R) + 1`.
fn cum_half(kernel: Kernel) -> i64 {
    libm::ceil(kernel.radius()) as i64 + 1
}

/// Length of the per-frame slice-weight table: `fast` keeps `∫h`,
/// `complete` the cumulative integral `∫_{-∞}^{t/2} h` at every half-integer
/// `t/2` in reach (slab bounds are half-integers relative to slices),
/// `intermediate` the point values `h(t/M)`.
pub(crate) fn z_table_len(plan: &Plan) -> usize {
    let k = plan.scene.kernel;
    match plan.scene.method {
        Method::Fast => 1,
        Method::Complete | Method::Wavelet(_) => 4 * cum_half(k) as usize + 1,
        Method::Intermediate { slices } => 2 * libm::ceil(k.radius() * slices as f64) as usize + 1,
        _ => 0,
    }
}

/// Fills the slice-weight table (length [`z_table_len`]).
pub(crate) fn build_z<N: Num>(plan: &Plan, out: &mut [N], sat: &mut u32) {
    let k = plan.scene.kernel;
    let half = (out.len() / 2) as i64;
    for (i, o) in out.iter_mut().enumerate() {
        let t = i as i64 - half;
        let v = match plan.scene.method {
            Method::Fast => k.integral(-k.radius(), k.radius()),
            Method::Complete | Method::Wavelet(_) => k.cumulative(t as f64 / 2.0),
            _ => k.eval(t as f64 / plan.scene.method.planes_per_slice() as f64),
        };
        *o = N::from_f64(v, sat);
    }
}

/// The slice weights of plane `q` (index along the slicing axis in units of
/// the plane step, not drawing order), from the slice-weight table `zt`.
pub(crate) fn taps<N: Num>(plan: &Plan, zt: &[N], q: usize, sat: &mut u32) -> Taps<N> {
    let kernel = plan.scene.kernel;
    let r = kernel.radius();
    let z = q as f64 * plan.plane_step;
    let mut t = Taps {
        first: 0,
        weights: [N::ZERO; MAX_TAPS],
        len: 0,
    };
    let at = |i: i64| zt.get(i as usize).copied().unwrap_or(N::ZERO);
    let half = (zt.len() / 2) as i64;
    let set = |first: i64, s: i64, w: N, t: &mut Taps<N>| {
        t.first = first;
        let slot = (s - first) as usize;
        if slot < MAX_TAPS {
            t.weights[slot] = w;
            t.len = slot + 1;
        }
    };
    match plan.scene.method {
        Method::Fast => {
            let s = (q * plan.stride()) as i64;
            set(s, s, at(0), &mut t)
        }
        Method::Complete | Method::Wavelet(_) => {
            let (lo, hi) = plan.slab(z);
            let first = libm::ceil(lo - r) as i64;
            let last = libm::floor(hi + r) as i64;
            // Slab bounds are multiples of 1/2: exact table indices.
            let (lo2, hi2) = (
                libm::floor(lo * 2.0 + 0.5) as i64,
                libm::floor(hi * 2.0 + 0.5) as i64,
            );
            let clamp = |i: i64| i.clamp(0, 2 * half);
            let inv = if hi2 > lo2 {
                N::from_f64(2.0 / (hi2 - lo2) as f64, sat)
            } else {
                N::ZERO
            };
            for s in first..=last {
                let w = if hi2 > lo2 {
                    let (a, b) = (clamp(hi2 - 2 * s + half), clamp(lo2 - 2 * s + half));
                    at(a).sub(at(b), sat).mul(inv, sat)
                } else {
                    // A one-slice-thick volume: the slab degenerates to a plane.
                    N::from_f64(kernel.eval(z - s as f64), sat)
                };
                set(first, s, w, &mut t);
            }
        }
        _ => {
            let m = plan.scene.method.planes_per_slice() as i64;
            let first = libm::ceil(z - r) as i64;
            let last = libm::floor(z + r) as i64;
            for s in first..=last {
                // z - s = (q - s M) / M.
                let i = q as i64 - s * m + half;
                let w = if (0..=2 * half).contains(&i) {
                    at(i)
                } else {
                    N::ZERO
                };
                set(first, s, w, &mut t);
            }
        }
    }
    t
}

/// Builds standard splatting's footprint: `F(x, y) = ∫ h3(x r + y u + t e) dt`
/// on a `side × side` grid of `plan.std_res` samples per world unit centred on the
/// voxel, with `h3(w) = h(w_x/s_x) h(w_y/s_y) h(w_z/s_z)`.
pub(crate) fn build_view_footprint<N: Num>(plan: &Plan, out: &mut [N], sat: &mut u32) {
    let side = plan.std_side;
    let res = plan.std_res;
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
