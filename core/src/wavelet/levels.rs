//! The level structure of a wavelet volume: which levels a render keeps
//! ([`Levels`]) and where each level's functions sit ([`Shape`], thesis
//! §5.4.1–5.4.2; the footprint tables and slab weights built on it are the
//! reconstruction stage's, `reconstruct::pyramid`).

use crate::wavelet::compress::MAX_LEVELS;
use crate::wavelet::Wavelet;

/// The dimensions a volume of `dims` is transformed at with `levels`
/// levels: each rounded up to a multiple of `2^levels` (the samples
/// beyond the volume zero). A wavelet plan of `dims` renders the box of
/// `dims` from coefficients of these dimensions; `None` when they
/// overflow.
pub fn padded(dims: [usize; 3], levels: u32) -> Option<[usize; 3]> {
    let step = 1usize.checked_shl(levels)?;
    let mut out = [0usize; 3];
    for (o, &d) in out.iter_mut().zip(&dims) {
        *o = d.checked_next_multiple_of(step)?;
    }
    Some(out)
}

/// Which levels of a wavelet volume a [`crate::Method::Wavelet`] scene renders.
#[derive(Clone, Copy, PartialEq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Levels {
    /// The family the volume was transformed with.
    pub wavelet: Wavelet,
    /// Decomposition levels of the volume.
    pub levels: u32,
    /// Level of detail: leave out this many of the finest detail levels
    /// (splatting the coarser approximation with its own, wider scaling
    /// function).
    pub lod_drop: u32,
    /// Band-pass: render only the detail coefficients of this level
    /// (0 = coarsest). Densities are then signed.
    pub band: Option<u32>,
    /// A band-pass render's window `[lo, hi]`: the band's signed values map
    /// onto the transfer function's densities, `d = (v - lo) / (hi - lo)`,
    /// so a diverging table centred on `-lo / (hi - lo)` (0.5 for a
    /// symmetric window) shows both signs. `[0, 1]` takes the values as
    /// they are; renders of every level ignore it.
    pub band_window: [f32; 2],
}

impl Levels {
    /// All levels of a `levels`-level `wavelet` volume.
    pub fn all(wavelet: Wavelet, levels: u32) -> Self {
        Levels {
            wavelet,
            levels,
            lod_drop: 0,
            band: None,
            band_window: [0.0, 1.0],
        }
    }
}

/// Longest synthesis filter (B-spline m = 4: 11 taps).
pub(crate) const MAX_FILTER: usize = 12;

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
    pub fn new(
        lv: &Levels,
        dims: [usize; 3],
        separable: bool,
        k: u32,
        half: usize,
    ) -> Option<Shape> {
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
                let needed = match kind {
                    PHI => g >= fin || !separable,
                    _ => !separable && g < fin,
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

    /// The coefficients' dimensions (the volume's, padded: [`padded`]).
    #[inline(always)]
    pub fn dims(&self) -> [usize; 3] {
        self.s0.map(|s| s << self.levels)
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
