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
//! one recursion, without evaluating any function pointwise (the level
//! structure itself, [`Shape`], is the wavelet stage's):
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
use crate::num::Num;
use crate::reconstruct::footprint::Taps;
use crate::wavelet::sparse::Sparse;
use crate::wavelet::{Bank, Shape, MAX_FILTER, MAX_LEVELS, PHI, PSI};

/// Capacity of one level's window of slab weights (the voxel slices in
/// reach, at most `footprint::MAX_TAPS`, then about half plus a filter
/// length per level: 16 at most).
pub(crate) const WINDOW: usize = 32;

/// A wavelet volume as the reconstruction reads it: the level structure,
/// the frame's per-level tables and the coefficients in place.
pub(crate) struct Coded<'a, N> {
    pub shape: &'a Shape,
    pub tables: &'a Tables<'a, N>,
    pub coeffs: &'a Sparse<'a>,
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
