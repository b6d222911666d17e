//! Density gradients by central differences — the one formula every
//! method shades with: on the volume's samples (standard splatting), on the
//! reconstructed field (ray casting) and on density sheets (the
//! high-resolution methods and wavelet splatting).

use crate::num::Num;
use crate::plan::{Plan, Region};
use crate::reconstruct::sheet::Sheet;

/// `(hi - lo) inv`: a central difference over a span of `1 / inv`.
#[inline(always)]
pub(crate) fn central<N: Num>(hi: N, lo: N, inv: N, sat: &mut u32) -> N {
    hi.sub(lo, sat).mul(inv, sat)
}

/// The world-space gradient at position `p` (index space): along each
/// world axis, the difference of `density` at `p ± offset`, times that
/// axis' `inv_span` — on a volume's samples (integer positions) or on the
/// reconstructed field (fractional ones).
#[inline(always)]
pub(crate) fn around<P, N>(
    inv_span: &[N; 3],
    p: [P; 3],
    offset: P,
    mut density: impl FnMut([P; 3], &mut u32) -> N,
    sat: &mut u32,
) -> [N; 3]
where
    P: Copy + core::ops::Add<Output = P> + core::ops::Sub<Output = P>,
    N: Num,
{
    core::array::from_fn(|a| {
        let (mut lo, mut hi) = (p, p);
        lo[a] = lo[a] - offset;
        hi[a] = hi[a] + offset;
        let h = density(hi, sat);
        let l = density(lo, sat);
        central(h, l, inv_span[a], sat)
    })
}

/// `1 / (2 offset spacing)` per world axis: the scale of [`around`]'s
/// differences, `offset` in voxels either side.
pub(crate) fn inverse_spans<N: Num>(offset: f64, spacing: [f64; 3], sat: &mut u32) -> [N; 3] {
    core::array::from_fn(|a| N::from_f64(0.5 / (offset * spacing[a]), sat))
}

/// Central differences on the sheets: in-plane with the plan's offset, and
/// across the neighbouring planes (one-sided at the first and last).
pub(crate) struct Gradient<'s, N> {
    axes: [usize; 3],
    offset: i64,
    inv_in_plane: [N; 2],
    cur: Sheet<'s, N>,
    prev: Option<Sheet<'s, N>>,
    next: Option<Sheet<'s, N>>,
    inv_z: N,
}

pub(crate) type Neighbour<'s, N> = Option<(Sheet<'s, N>, f64)>;

impl<'s, N: Num> Gradient<'s, N> {
    /// The in-plane central differences' scale, `1 / (2 offset step)` per
    /// sheet axis: the same for every plane (computed once per tile; double
    /// precision is software arithmetic on a single-precision FPU).
    pub fn in_plane_scale(plan: &Plan, sat: &mut u32) -> [N; 2] {
        let ax = plan.axes;
        let off = plan.grad_offset as f64;
        let step = [ax.b, ax.c].map(|a| plan.spacing[a] / plan.k as f64);
        step.map(|s| N::from_f64(1.0 / (2.0 * off * s), sat))
    }

    pub fn new(
        plan: &Plan,
        z: f64,
        inv_in_plane: [N; 2],
        cur: Sheet<'s, N>,
        [prev, next]: [Neighbour<'s, N>; 2],
        sat: &mut u32,
    ) -> Self {
        let ax = plan.axes;
        let zp = prev.map_or(z, |p| p.1);
        let zn = next.map_or(z, |n| n.1);
        let dz = (zn - zp) * plan.spacing[ax.a];
        Gradient {
            axes: [ax.b, ax.c, ax.a],
            offset: plan.grad_offset as i64,
            inv_in_plane,
            cur,
            prev: prev.map(|p| p.0),
            next: next.map(|n| n.0),
            inv_z: N::from_f64(if dz != 0.0 { 1.0 / dz } else { 0.0 }, sat),
        }
    }

    /// The world-space gradient at sheet sample `(m, n)`.
    #[inline(always)]
    pub fn at(&self, m: i64, n: i64, sat: &mut u32) -> [N; 3] {
        let (c, o) = (&self.cur, self.offset);
        let mut g = [N::ZERO; 3];
        g[self.axes[0]] = central(c.get(m + o, n), c.get(m - o, n), self.inv_in_plane[0], sat);
        g[self.axes[1]] = central(c.get(m, n + o), c.get(m, n - o), self.inv_in_plane[1], sat);
        let d = c.get(m, n);
        let p = self.prev.map_or(d, |s| s.get(m, n));
        let q = self.next.map_or(d, |s| s.get(m, n));
        g[self.axes[2]] = central(q, p, self.inv_z, sat);
        g
    }

    /// Gradients of every sample of `need` into `out` (3 per sample): the
    /// arithmetic of [`Gradient::at`] on whole rows.
    #[inline(never)]
    pub fn fill(&self, need: Region, out: &mut [N], sat: &mut u32) {
        let (w, o) = (need.width(), self.offset);
        let wide = w + 2 * o as usize;
        let mut rows = out.chunks_exact_mut(3 * w);
        for n in need.n0..=need.n1 {
            let Some(dst) = rows.next() else { return };
            let (c, up, down) = (
                self.cur.row(n, need.m0 - o, wide),
                self.cur.row(n + o, need.m0, w),
                self.cur.row(n - o, need.m0, w),
            );
            let cur = self.cur.row(n, need.m0, w);
            let prev = self.prev.map_or(cur, |s| s.row(n, need.m0, w));
            let next = self.next.map_or(cur, |s| s.row(n, need.m0, w));
            if c.len() < wide || [up, down, cur, prev, next].iter().any(|r| r.len() < w) {
                // Unreachable with the plan's margins; keep `at`'s answer.
                for (i, g) in dst.chunks_exact_mut(3).enumerate() {
                    g.copy_from_slice(&self.at(need.m0 + i as i64, n, sat));
                }
                continue;
            }
            let ou = o as usize;
            for (i, g) in dst.chunks_exact_mut(3).enumerate() {
                g[self.axes[0]] = central(c[i + 2 * ou], c[i], self.inv_in_plane[0], sat);
                g[self.axes[1]] = central(up[i], down[i], self.inv_in_plane[1], sat);
                g[self.axes[2]] = central(next[i], prev[i], self.inv_z, sat);
            }
        }
    }
}
