//! Wavelet splatting, the thesis's direct path (Alg 9–12): for one plane,
//! traverse the coefficient octree depth first and splat every coefficient
//! whose function reaches the plane with its separable footprint
//! `u_g(x) v_g(y) W_g(z)` (§5.4.1, eq 5.4).
//!
//! The traversal is iterative with a fixed-capacity stack (one frame per
//! level) and visits only subtrees whose extent — along the slicing axis
//! and across the region of the sheet — meets the plane (Alg 10–11).
//! Positions are unwrapped: the roots cover every periodic image in reach,
//! which is the repetition of Alg 13 in all three axes. Coefficients are
//! looked up in the compressed bytes by binary search.

use crate::input::Boundary;
use crate::num::Num;
use crate::plan::{Region, Tile};
use crate::reconstruct::footprint::Taps;
use crate::reconstruct::pyramid::{Coded, Tables, Weights};
use crate::reconstruct::sheet::voxel_range;
use crate::reconstruct::sheet::SheetMut;
use crate::wavelet::compress::MAX_LEVELS;
use crate::wavelet::sparse::Sparse;
use crate::wavelet::Shape;

/// A traversal frame: a node (grid, unwrapped position per volume axis)
/// and the next child to visit.
#[derive(Clone, Copy)]
struct Node {
    g: usize,
    pos: [i64; 3],
    child: u8,
}

/// What every node's splat reads.
struct Ctx<'a, N> {
    sh: &'a Shape,
    tabs: &'a Tables<'a, N>,
    coeffs: &'a Sparse<'a>,
    weights: &'a Weights<N>,
    /// Voxel range per volume axis that can reach the plane and region.
    reach: [(i64, i64); 3],
    region: Region,
}

/// Adds plane `taps` of the wavelet volume over the non-empty `region`
/// into the cleared `out` (row-major, `region.width()` a row). Out of
/// line: its per-level weights are kilobytes of stack, which a render of
/// samples would otherwise reserve in every plane's reconstruction.
#[inline(never)]
pub(crate) fn reconstruct<N: Num>(
    t: &mut Tile,
    coded: &Coded<N>,
    taps: &Taps<N>,
    sheet: SheetMut<N>,
) {
    if taps.len == 0 {
        return;
    }
    let (plan, sh, tabs, coeffs) = (t.plan, coded.shape, coded.tables, coded.coeffs);
    let (region, out) = (sheet.region, sheet.data);
    let weights = Weights::new(sh, &tabs.filters, taps, &mut t.sat);
    let ax = plan.axes;
    // Voxels whose kernel footprint reaches the region's samples (every
    // periodic image: the range is not clipped).
    let voxels = |lo, hi| voxel_range(lo, hi, sh.half, sh.k, 0, Boundary::Periodic);
    let mut reach = [(0, -1); 3];
    reach[ax.a] = (taps.first, taps.first + taps.len as i64 - 1);
    reach[ax.b] = voxels(region.m0, region.m1);
    reach[ax.c] = voxels(region.n0, region.n1);
    let cx = Ctx {
        sh,
        tabs,
        coeffs,
        weights: &weights,
        reach,
        region,
    };
    let roots: [(i64, i64); 3] =
        core::array::from_fn(|a| sh.reach(0, sh.subtree[0], reach[a].0, reach[a].1));
    for z in roots[2].0..=roots[2].1 {
        for y in roots[1].0..=roots[1].1 {
            for x in roots[0].0..=roots[0].1 {
                cx.traverse([x, y, z], out, t);
            }
        }
    }
}

impl<N: Num> Ctx<'_, N> {
    /// Whether anything rendered below node `(g, pos)` reaches the plane
    /// and the region (Alg 11).
    fn meets(&self, g: usize, pos: [i64; 3]) -> bool {
        let (lo, hi) = self.sh.subtree[g];
        let s = self.sh.scale(g);
        (0..3).all(|a| s * pos[a] + lo <= self.reach[a].1 && s * pos[a] + hi >= self.reach[a].0)
    }

    /// Depth-first traversal of the subtree at grid-0 position `root`.
    fn traverse(&self, root: [i64; 3], out: &mut [N], t: &mut Tile) {
        if !self.meets(0, root) {
            return;
        }
        let mut stack = [Node {
            g: 0,
            pos: [0; 3],
            child: 0,
        }; MAX_LEVELS + 1];
        stack[0].pos = root;
        let mut depth = 1;
        self.splat_node(0, root, out, t);
        while depth > 0 {
            let top = stack[depth - 1];
            if top.g + 1 >= self.sh.fin || top.child == 8 || depth == stack.len() {
                depth -= 1;
                continue;
            }
            stack[depth - 1].child += 1;
            let c = top.child as i64;
            let pos = [0, 1, 2].map(|a| 2 * top.pos[a] + ((c >> a) & 1));
            let g = top.g + 1;
            if !self.meets(g, pos) {
                continue;
            }
            self.splat_node(g, pos, out, t);
            stack[depth] = Node { g, pos, child: 0 };
            depth += 1;
        }
    }

    /// Splats the coefficients stored at node `(g, pos)`: the
    /// approximation at grid 0, the seven detail types on rendered grids.
    fn splat_node(&self, g: usize, pos: [i64; 3], out: &mut [N], t: &mut Tile) {
        let sh = self.sh;
        if sh.approx && g == 0 {
            self.splat(0, g, 0, pos, out, t);
        }
        if g >= sh.first && g < sh.fin {
            for p in 1..8 {
                self.splat(1 + g, g, p, pos, out, t);
            }
        }
    }

    /// Splats the type-`p` coefficient of `band` at node `(g, pos)`.
    fn splat(&self, band: usize, g: usize, p: usize, pos: [i64; 3], out: &mut [N], t: &mut Tile) {
        let (sh, ax, dims) = (self.sh, t.plan.axes, self.sh.dims());
        let bit = |a: usize| (p >> a) & 1;
        let mallat: [usize; 3] = core::array::from_fn(|a| {
            let s = sh.side(g, a);
            bit(a) * s + pos[a].rem_euclid(s as i64) as usize
        });
        let value = self.coeffs.get_in(
            band,
            mallat[0] + dims[0] * (mallat[1] + dims[1] * mallat[2]),
        );
        if value == 0.0 {
            return;
        }
        let wz = self.weights.w[g][bit(ax.a)].at(pos[ax.a]);
        if wz == N::ZERO {
            return;
        }
        let v = N::from_f32(value, &mut t.sat).mul(wz, &mut t.sat);
        let r = self.region;
        let step = sh.k * sh.scale(g);
        let cover = |axis: usize, lo: i64, hi: i64| {
            let t = self.tabs.table(sh, g, bit(axis));
            let o = step * pos[axis] + sh.table_lo(g, bit(axis));
            (t, o, o.max(lo), (o + t.len() as i64 - 1).min(hi))
        };
        let (ub, ob, ma, mb) = cover(ax.b, r.m0, r.m1);
        let (uc, oc, na, nb) = cover(ax.c, r.n0, r.n1);
        if mb < ma || nb < na {
            return;
        }
        t.stats.splats += 1;
        t.stats.sheet_samples += ((mb - ma + 1) * (nb - na + 1)) as u64;
        let w = r.width();
        let vals = &ub[(ma - ob) as usize..=(mb - ob) as usize];
        for n in na..=nb {
            let wy = v.mul(uc[(n - oc) as usize], &mut t.sat);
            let row = &mut out[(n - r.n0) as usize * w..][..w];
            let dst = &mut row[(ma - r.m0) as usize..=(mb - r.m0) as usize];
            for (o, u) in dst.iter_mut().zip(vals) {
                *o = o.mul_add(wy, *u, &mut t.sat);
            }
        }
    }
}
