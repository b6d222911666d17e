//! Where a plane's sheet can show: the volume's [`Bricks`] classified by
//! the frame's transfer function, per plane, as the sheet region its
//! visible bricks cover.
//!
//! A sheet sample is a weighted sum of the voxels within the kernel's
//! reach, so it lies within the voxels' range scaled by the weights' sums
//! (the gains, read off the frame's own tables) and widened by the
//! rounding of every product. When that whole interval maps to zero
//! opacity (at or below the table's `lo`, at or above its `hi`), no pixel
//! whose cell lies in such a brick can show. A plane's sheet is
//! reconstructed, and its pixels visited, only over the bounding box of
//! the bricks that may show; within it each pixel's own corner test skips
//! what cannot show (cheaper than asking the bricks again), and the
//! frame's bytes do not change.

use crate::input::{Bricks, BRICK};
use crate::num::Num;
use crate::plan::{Plan, Region};
use crate::reconstruct::footprint::Taps;

/// Per-frame classification of the bricks: the visible density range and
/// the in-plane gains.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Occupancy<'a> {
    bricks: Bricks<'a>,
    /// Densities at or below `lo` or at or above `hi` are transparent.
    visible: (f32, f32),
    /// Largest sum of |weight| of one sheet sample's in-plane footprint.
    gain: f32,
    /// Smallest sum of weights of an in-plane footprint (`None` when a
    /// weight is negative: no lower bound).
    floor: Option<f32>,
    /// Products a sheet sample sums in-plane.
    terms: f32,
}

/// Sheet samples per sheet brick along each axis (`BRICK` voxels).
fn side(plan: &Plan) -> i64 {
    (BRICK as i64) * plan.k as i64
}

impl<'a> Occupancy<'a> {
    /// `None` when the bricks cannot bound the scene's sheets: a kernel
    /// reaching past the bricks' reach, or a periodic boundary.
    pub fn new<N: Num>(
        plan: &Plan,
        bricks: Bricks<'a>,
        visible: (N, N),
        footprint: &[N],
    ) -> Option<Self> {
        if plan.scene.kernel.radius() > 2.0 || bricks.dims() != plan.dims {
            return None;
        }
        let k = plan.k as usize;
        // Sample m reads table entries t ≡ m + T (mod k): one sum per phase.
        let (mut gain, mut floor, mut negative) = (0f32, f32::INFINITY, false);
        for phase in 0..k {
            let (mut abs, mut sum) = (0f32, 0f32);
            for v in footprint.iter().skip(phase).step_by(k) {
                let v = v.to_f32();
                abs += libm::fabsf(v);
                sum += v;
                negative |= v < 0.0;
            }
            gain = gain.max(abs);
            floor = floor.min(sum);
        }
        let taps = footprint.len() / k + 1;
        Some(Occupancy {
            bricks,
            visible: (visible.0.to_f32(), visible.1.to_f32()),
            gain: gain * gain,
            floor: (!negative).then_some(floor * floor),
            terms: (taps * taps) as f32,
        })
    }

    /// Only densities at or below `lo` count as transparent: a
    /// pre-integrated segment from a density at or below `lo` to one at or
    /// above `hi` crosses the visible range, so a plane's bricks above it
    /// must show. (A table transparent everywhere stays so.)
    pub fn below_only(self) -> Self {
        let (lo, hi) = self.visible;
        Occupancy {
            visible: (lo, if lo < hi { f32::INFINITY } else { hi }),
            ..self
        }
    }

    /// For ray casting with a non-negative kernel whose weights sum to one
    /// at every point (the B-splines and the box): a sample lies within
    /// its voxels' range (`None` for other kernels).
    pub fn for_rays<N: Num>(plan: &Plan, bricks: Bricks<'a>, visible: (N, N)) -> Option<Self> {
        let partition = plan.scene.kernel.bspline_order().is_some()
            || plan.scene.kernel == crate::scene::kernel::Kernel::Box;
        if !partition || plan.scene.kernel.radius() > 2.0 || bricks.dims() != plan.dims {
            return None;
        }
        Some(Occupancy {
            bricks,
            visible: (visible.0.to_f32(), visible.1.to_f32()),
            gain: 1.0,
            floor: Some(1.0),
            // At most 4³ weights, each rounded.
            terms: 64.0,
        })
    }

    /// Whether a ray sample at index position `p` may show: the brick
    /// holding `p` (whose range reaches every voxel the kernel reads
    /// there) may.
    #[inline]
    pub fn sample_may_show(&self, p: [f64; 3]) -> bool {
        let mut b = [0usize; 3];
        for a in 0..3 {
            let v = libm::floor(p[a]);
            if !(v >= 0.0 && v < self.bricks.dims()[a] as f64) {
                return true; // at or past the box's faces: the conservative answer
            }
            b[a] = v as usize / BRICK;
        }
        // One weight of one along the ray's own axis: the ray's kernel
        // weights are all in the in-plane terms.
        let (up, down, eps) = self.margins((1.0, Some(1.0)), 1);
        self.bricks
            .range(b)
            .is_none_or(|r| self.shows(r, up, down, eps))
    }

    /// The bound's factors for a sample of `slices` slice weights whose
    /// |weights| sum to `gz` (and whose weights sum to `gz_min` when none
    /// is negative): the largest and smallest gains and the rounding.
    /// Rounding: half a unit of Q15.16 per product, doubled, and the
    /// relative error of f32 sums; generous on purpose (the bound only
    /// decides what is skipped).
    fn margins(&self, (gz, gz_min): (f32, Option<f32>), slices: usize) -> (f32, Option<f32>, f32) {
        let eps = (slices as f32 * self.terms + 8.0) * (1.0 / 32768.0);
        let up = gz * self.gain * (1.0 + 1.0 / 4096.0);
        let down = gz_min
            .zip(self.floor)
            .map(|(z, f)| z * f * (1.0 - 1.0 / 4096.0));
        (up, down, eps)
    }

    /// Whether a sample of the range `r` scaled by at most `up` (at least
    /// `down`, when the weights are non-negative) and rounded by `eps` may
    /// fall in the visible densities.
    fn shows(&self, r: [f32; 2], up: f32, down: Option<f32>, eps: f32) -> bool {
        let (lo, hi) = self.visible;
        if !(lo < hi) {
            return false; // the whole table is transparent
        }
        let top = r[1] * up + eps;
        let bottom = down.map_or(f32::NEG_INFINITY, |d| r[0].max(0.0) * d - eps);
        // NaN-safe: anything not provably transparent shows.
        !(top <= lo || bottom >= hi)
    }

    /// What the visible region over `region` of the plane with slice
    /// weights `taps` depends on (`None`: the plane reads no slice, nothing
    /// shows).
    pub fn query<N: Num>(&self, plan: &Plan, taps: &Taps<N>, region: Region) -> Option<Query> {
        if region.is_empty() {
            return None;
        }
        let s = side(plan);
        // The slices the plane reads, as brick layers.
        let weights = &taps.weights[..taps.len.min(taps.weights.len())];
        let used = |i: usize| weights[i] != N::ZERO;
        let top = plan.dims[plan.axes.a] as i64 - 1;
        let first = (0..weights.len()).find(|&i| used(i))?;
        let last = (0..weights.len()).rev().find(|&i| used(i))?;
        let (lo, hi) = (
            (taps.first + first as i64).max(0),
            (taps.first + last as i64).min(top),
        );
        if lo > hi {
            return None;
        }
        let sums = weights.iter().fold((0f32, Some(0f32)), |(a, m), w| {
            let w = w.to_f32();
            (a + libm::fabsf(w), m.filter(|_| w >= 0.0).map(|m| m + w))
        });
        let (up, down, eps) = self.margins(sums, weights.len());
        Some(Query {
            layers: (lo as usize / BRICK, hi as usize / BRICK),
            cells: (
                (region.m0 / s, region.n0 / s),
                (region.m1 / s, region.n1 / s),
            ),
            // No lower bound as NaN: `shows` compares it false either way.
            bound: [up, down.unwrap_or(f32::NAN), eps].map(f32::to_bits),
        })
    }

    /// The sheet samples that the bricks of `q` which may show cover
    /// (empty when none may). A pixel's cell then lies in one such brick —
    /// or reads only samples that a transparent brick's range, widened by
    /// its reach, bounds on one side of the visible densities: its corner
    /// test skips it.
    pub fn covered(&self, plan: &Plan, q: Query) -> Region {
        let s = side(plan);
        let [up, down, eps] = q.bound.map(f32::from_bits);
        let down = (!down.is_nan()).then_some(down);
        let shows = |r: [f32; 2]| self.shows(r, up, down, eps);
        let ax = plan.axes;
        let ((x0, y0), (x1, y1)) = q.cells;
        let mut bbox = Region::EMPTY;
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                let any = (q.layers.0..=q.layers.1).any(|bz| {
                    let mut b = [0usize; 3];
                    (b[ax.a], b[ax.b], b[ax.c]) = (bz, cx as usize, cy as usize);
                    // A brick past the last one is outside: it shows (the
                    // conservative answer).
                    self.bricks.range(b).is_none_or(shows)
                });
                if any {
                    let r = Region {
                        m0: cx * s,
                        m1: cx * s + s - 1,
                        n0: cy * s,
                        n1: cy * s + s - 1,
                    };
                    bbox = bbox.union(r);
                }
            }
        }
        bbox
    }
}

/// What a plane's visible region depends on: two planes of a frame with
/// equal queries have the same region (the bricks and the transfer
/// function are the frame's), so a tile asks the bricks once for a run of
/// planes that read the same brick layers.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) struct Query {
    /// The first and last brick layer along the slicing axis.
    layers: (usize, usize),
    /// The first and last sheet brick under the region, (column, row).
    cells: ((i64, i64), (i64, i64)),
    /// The bound's factors `up`, `down` (NaN: none) and `eps`, as bits.
    bound: [u32; 3],
}
