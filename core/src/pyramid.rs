//! The level structure of wavelet splatting (thesis §5.4.1–5.4.2): where
//! each level's scaling and wavelet functions sit, their 1D footprint
//! tables, and their slab weights along the slicing axis.
//!
//! Grids: grid `g` (0 = coarsest) has block side `s_g = n / 2^(L-g)` per
//! axis; grid `L` is the voxel grid. The approximation lives on grid 0 and
//! the detail coefficients of level `g` on grid `g`. Synthesis maps a
//! coefficient at grid-`g` position `l` to grid `g+1` positions
//! `2l + p0 + τ` with weights `p_τ` (scaling) or `q_τ` (wavelet), so a
//! level-`g` function is a fixed combination of voxel-grid kernels starting
//! near voxel `S_g l`, `S_g = 2^(L-g)`. Everything here follows from that
//! one recursion, without evaluating any function pointwise:
//!
//! - **spans** (§5.4.2, the wavelet radii and positions): the voxels a
//!   level-`g` function covers, relative to `S_g l`;
//! - **footprint tables** (§5.4.1's compact scheme): per level, the 1D
//!   values at sheet resolution of the scaling and wavelet functions,
//!   `u_g(t) = Σ_τ f_τ u_φ,g+1(t - k S_(g+1) (p0 + τ))` down to the kernel's
//!   own table at grid `L`;
//! - **slab weights** `W` (per plane): the `complete` slab weights of the
//!   voxel slices, pulled up the levels by the transposed recursion
//!   `W_g(z) = Σ_τ f_τ W_φ,g+1(2z + p0 + τ)`.
//!
//! So wavelet splatting of the untouched coefficients computes exactly
//! `complete` splatting of the volume they synthesise (periodic, like the
//! transform), up to rounding; with a B-spline wavelet of order m and the
//! same-order kernel that is the wavelet function itself. Positions are
//! unwrapped integers: a coefficient's periodic images (Alg 13) are simply
//! the positions congruent to it modulo `s_g`.

use crate::compress::MAX_LEVELS;
use crate::footprint::Taps;
use crate::num::Num;
use crate::plan::{Levels, Splat};
use crate::wavelet::Bank;

/// Longest synthesis filter (B-spline m = 4: 11 taps).
pub(crate) const MAX_FILTER: usize = 12;
/// Capacity of one level's window of slab weights (the voxel slices in
/// reach, at most `footprint::MAX_TAPS`, then about half plus a filter
/// length per level: 16 at most).
pub(crate) const WINDOW: usize = 32;

/// Scaling (`0`) or wavelet (`1`) function.
pub(crate) const PHI: usize = 0;
pub(crate) const PSI: usize = 1;

/// The plan's view of the levels: which are rendered, where the functions
/// sit, and the footprint-table layout.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Shape {
    pub levels: usize,
    /// First grid whose details are rendered.
    pub first: usize,
    /// The grid rendered up to: details of grids `first..fin`, and the
    /// final splat (separable path) on grid `fin`.
    pub fin: usize,
    /// Whether the approximation is rendered (not in a band-pass render).
    pub approx: bool,
    pub p0: i64,
    /// Filter lengths: scaling, wavelet.
    pub taps: [usize; 2],
    /// Voxel span `(lo, hi)` of each grid's scaling and wavelet functions,
    /// relative to `S_g l`.
    pub span: [[(i64, i64); 2]; MAX_LEVELS + 1],
    /// Voxel span of everything rendered in a subtree rooted at grid `g`
    /// (relative to `S_g l`), for the octree traversal.
    pub subtree: [(i64, i64); MAX_LEVELS + 1],
    /// Footprint tables: `(offset, len)` in the pyramid table buffer, or
    /// `(0, 0)` when the splat path does not read it.
    pub table: [[(usize, usize); 2]; MAX_LEVELS + 1],
    /// Sheet samples per voxel and the kernel table's half width.
    pub k: i64,
    pub half: i64,
    /// Per-axis block side of grid 0.
    pub s0: [usize; 3],
}

impl Shape {
    /// `None` when `lv` does not fit `dims` (checked by the plan).
    pub fn new(lv: &Levels, dims: [usize; 3], splat: Splat, k: u32, half: usize) -> Option<Shape> {
        let levels = lv.levels as usize;
        if levels == 0 || levels > MAX_LEVELS || lv.lod_drop as usize > levels {
            return None;
        }
        if dims.iter().any(|&d| !d.is_multiple_of(1 << levels)) {
            return None;
        }
        let kept = levels - lv.lod_drop as usize;
        let (first, fin, approx) = match lv.band {
            Some(b) if (b as usize) < kept => (b as usize, b as usize + 1, false),
            Some(_) => return None,
            None => (0, kept, true),
        };
        let bank = lv.wavelet.bank();
        if bank.p.len() > MAX_FILTER || bank.q.len() > MAX_FILTER {
            return None;
        }
        let mut sh = Shape {
            levels,
            first,
            fin,
            approx,
            p0: bank.p0,
            taps: [bank.p.len(), bank.q.len()],
            span: [[(0, 0); 2]; MAX_LEVELS + 1],
            subtree: [(0, 0); MAX_LEVELS + 1],
            table: [[(0, 0); 2]; MAX_LEVELS + 1],
            k: k as i64,
            half: half as i64,
            s0: dims.map(|d| d >> levels),
        };
        for g in (0..levels).rev() {
            let s = sh.scale(g + 1);
            let child = sh.span[g + 1][PHI];
            for kind in [PHI, PSI] {
                let nf = sh.taps[kind] as i64;
                sh.span[g][kind] = (s * sh.p0 + child.0, s * (sh.p0 + nf - 1) + child.1);
            }
        }
        // Subtree spans: union over the rendered grids at or below `g` of
        // their functions anywhere in the block (descendants at grid `g'`
        // start between `S_g l` and `S_g l + S_g - S_g'`).
        for g in 0..fin.max(1) {
            let (mut lo, mut hi) = (i64::MAX, i64::MIN);
            let mut add = |gg: usize, kinds: &[usize]| {
                for &kind in kinds {
                    let (a, b) = sh.span[gg][kind];
                    lo = lo.min(a);
                    hi = hi.max(sh.scale(g) - sh.scale(gg) + b);
                }
            };
            if approx && g == 0 {
                add(0, &[PHI]);
            }
            for gg in g.max(first)..fin {
                add(gg, &[PHI, PSI]);
            }
            sh.subtree[g] = if lo <= hi { (lo, hi) } else { (0, -1) };
        }
        // Tables: the separable path splats once, with grid `fin`'s scaling
        // function; the direct path needs both functions of every rendered
        // grid. Scaling tables of finer grids are built on the way.
        let mut at = 0;
        for g in (first.min(fin)..=levels).rev() {
            for kind in [PHI, PSI] {
                let needed = match (splat, kind) {
                    (_, PHI) => g >= fin || splat == Splat::PerVoxel,
                    (Splat::PerVoxel, _) => g < fin,
                    _ => false,
                };
                if needed {
                    let len = sh.table_len(g, kind);
                    sh.table[g][kind] = (at, len);
                    at += len;
                }
            }
        }
        Some(sh)
    }

    /// Voxels per grid-`g` step, `S_g = 2^(L-g)`.
    #[inline(always)]
    pub fn scale(&self, g: usize) -> i64 {
        1 << (self.levels - g)
    }

    /// Block side of grid `g` along volume axis `a`.
    #[inline(always)]
    pub fn side(&self, g: usize, a: usize) -> usize {
        self.s0[a] << g
    }

    /// First sheet offset of the footprint table of `(g, kind)`, relative
    /// to `k S_g l`.
    #[inline(always)]
    pub fn table_lo(&self, g: usize, kind: usize) -> i64 {
        self.k * self.span[g][kind].0 - self.half
    }

    fn table_len(&self, g: usize, kind: usize) -> usize {
        let (lo, hi) = self.span[g][kind];
        (self.k * (hi - lo) + 2 * self.half + 1) as usize
    }

    /// Total footprint-table length.
    pub fn tables_len(&self) -> usize {
        self.table
            .iter()
            .flatten()
            .map(|&(at, len)| at + len)
            .max()
            .unwrap_or(0)
    }

    /// The grid-`g` positions whose `kind` functions (or, with `subtree`,
    /// whose subtrees) reach voxels `v0..=v1`.
    pub fn reach(&self, g: usize, (lo, hi): (i64, i64), v0: i64, v1: i64) -> (i64, i64) {
        let s = self.scale(g);
        // ceil((v0 - hi) / s), floor((v1 - lo) / s).
        ((v0 - hi + s - 1).div_euclid(s), (v1 - lo).div_euclid(s))
    }

    /// The grid-`g` range whose synthesis feeds grid-`g+1` positions
    /// `n0..=n1` (either filter).
    pub fn coarser(&self, (n0, n1): (i64, i64)) -> (i64, i64) {
        let nt = self.taps[PHI].max(self.taps[PSI]) as i64;
        (
            (n0 - self.p0 - nt + 2).div_euclid(2),
            (n1 - self.p0).div_euclid(2),
        )
    }

    /// Upper bound of the length of [`Shape::coarser`] for `len` positions.
    pub fn coarser_bound(&self, len: usize) -> usize {
        let nt = self.taps[PHI].max(self.taps[PSI]);
        (len + nt) / 2 + 1
    }
}

/// The synthesis filters in the numeric type.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Filters<N> {
    pub f: [[N; MAX_FILTER]; 2],
}

impl<N: Num> Filters<N> {
    pub fn new(bank: &Bank, sat: &mut u32) -> Self {
        let mut f = [[N::ZERO; MAX_FILTER]; 2];
        for (dst, src) in f.iter_mut().zip([bank.p, bank.q]) {
            for (d, s) in dst.iter_mut().zip(src) {
                *d = N::from_f64(*s, sat);
            }
        }
        Filters { f }
    }
}

/// The footprint tables of a frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Tables<'a, N> {
    pub data: &'a [N],
    pub filters: Filters<N>,
}

impl<'a, N: Num> Tables<'a, N> {
    /// Builds every table the shape lays out into `out`, from the kernel's
    /// value table `values` (`h(t/k)`, `t = -half..=half`).
    pub fn build(
        sh: &Shape,
        bank: &Bank,
        values: &[N],
        out: &'a mut [N],
        sat: &mut u32,
    ) -> Tables<'a, N> {
        let filters = Filters::new(bank, sat);
        let (at, len) = sh.table[sh.levels][PHI];
        if len == values.len() {
            out[at..at + len].copy_from_slice(values);
        }
        for g in (0..sh.levels).rev() {
            let (cat, clen) = sh.table[g + 1][PHI];
            if clen == 0 {
                continue;
            }
            let step = sh.k * sh.scale(g + 1);
            let clo = sh.table_lo(g + 1, PHI);
            for kind in [PHI, PSI] {
                let (at, len) = sh.table[g][kind];
                if len == 0 {
                    continue;
                }
                let lo = sh.table_lo(g, kind);
                // Finer grids are laid out first: the child table lies
                // wholly before this one.
                if at < cat + clen {
                    continue;
                }
                let (head, tail) = out.split_at_mut(at);
                let (dst, child) = (&mut tail[..len], &head[cat..cat + clen]);
                for (i, d) in dst.iter_mut().enumerate() {
                    let t = lo + i as i64;
                    let mut v = N::ZERO;
                    for (tau, &c) in filters.f[kind][..sh.taps[kind]].iter().enumerate() {
                        let j = t - step * (sh.p0 + tau as i64) - clo;
                        if let Some(&u) = usize::try_from(j).ok().and_then(|j| child.get(j)) {
                            v = v.mul_add(c, u, sat);
                        }
                    }
                    *d = v;
                }
            }
        }
        Tables { data: out, filters }
    }

    /// The footprint table of `(g, kind)` (empty when not built).
    #[inline(always)]
    pub fn table(&self, sh: &Shape, g: usize, kind: usize) -> &'a [N] {
        let (at, len) = sh.table[g][kind];
        self.data.get(at..at + len).unwrap_or(&[])
    }
}

/// One grid's slab weights for one function kind: positions `lo..lo+len`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Window<N> {
    pub lo: i64,
    pub len: usize,
    pub w: [N; WINDOW],
}

impl<N: Num> Window<N> {
    const EMPTY: Window<N> = Window {
        lo: 0,
        len: 0,
        w: [N::ZERO; WINDOW],
    };

    /// The weight at unwrapped position `z` (0 outside the window).
    #[inline(always)]
    pub fn at(&self, z: i64) -> N {
        let i = z - self.lo;
        if i < 0 || i >= self.len as i64 {
            return N::ZERO;
        }
        self.w[i as usize]
    }

    /// The summed weight of every position congruent to `local` modulo `s`
    /// (the periodic images of one coefficient).
    #[inline(always)]
    pub fn images(&self, local: usize, s: usize, sat: &mut u32) -> N {
        let s = s as i64;
        let mut z = self.lo + (local as i64 - self.lo).rem_euclid(s);
        let mut sum = N::ZERO;
        while z < self.lo + self.len as i64 {
            sum = sum.add(self.w[(z - self.lo) as usize], sat);
            z += s;
        }
        sum
    }

    /// Unwrapped positions covered.
    pub fn range(&self) -> (i64, i64) {
        (self.lo, self.lo + self.len as i64 - 1)
    }
}

/// A plane's slab weights on every rendered grid.
pub(crate) struct Weights<N> {
    pub w: [[Window<N>; 2]; MAX_LEVELS + 1],
}

impl<N: Num> Weights<N> {
    /// From the plane's voxel-slice weights (`complete`'s taps), up to grid
    /// `sh.first`.
    pub fn new(sh: &Shape, f: &Filters<N>, taps: &Taps<N>, sat: &mut u32) -> Self {
        let mut w = [[Window::EMPTY; 2]; MAX_LEVELS + 1];
        let fine = &mut w[sh.levels][PHI];
        fine.lo = taps.first;
        fine.len = taps.len.min(WINDOW);
        fine.w[..fine.len].copy_from_slice(&taps.weights[..fine.len]);
        for g in (sh.first..sh.levels).rev() {
            let child = w[g + 1][PHI];
            if child.len == 0 {
                continue;
            }
            let (c0, c1) = child.range();
            for kind in [PHI, PSI] {
                let nf = sh.taps[kind] as i64;
                let lo = (c0 - sh.p0 - nf + 2).div_euclid(2);
                let hi = (c1 - sh.p0).div_euclid(2);
                let win = &mut w[g][kind];
                win.lo = lo;
                win.len = ((hi - lo + 1).max(0) as usize).min(WINDOW);
                for i in 0..win.len {
                    let z = lo + i as i64;
                    let mut v = N::ZERO;
                    for (tau, &c) in f.f[kind][..sh.taps[kind]].iter().enumerate() {
                        v = v.mul_add(c, child.at(2 * z + sh.p0 + tau as i64), sat);
                    }
                    win.w[i] = v;
                }
            }
        }
        Weights { w }
    }
}
