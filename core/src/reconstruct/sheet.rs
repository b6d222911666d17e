//! Density sheets: reconstruction of one plane over a region of sheet samples.
//!
//! Sheet sample `(m, n)` sits at in-slice index position `(m / k, n / k)`.
//! A sheet value never depends on the region it is computed in: every
//! sample sums the same contributions in the same order (taps, then rows,
//! then columns, ascending), so a frame assembled from tiles is bit-identical
//! to the full frame.

use crate::input::{Boundary, Volume};
use crate::num::Num;
use crate::plan::{Axes, Region, Tile};
use crate::reconstruct::footprint::Taps;
use crate::scene::Splat;

/// A sheet region being reconstructed: `region`'s samples, row-major,
/// cleared before the reconstruction adds into them.
pub(crate) struct SheetMut<'s, N> {
    pub data: &'s mut [N],
    pub region: Region,
}

/// A computed sheet region (row-major, `region.width()` samples a row).
#[derive(Clone, Copy)]
pub(crate) struct Sheet<'s, N> {
    pub data: &'s [N],
    pub region: Region,
}

impl<N: Num> Sheet<'_, N> {
    /// Sample `(m, n)`; zero outside the computed region (which the plan's
    /// margins make unreachable for the samples a pixel reads).
    #[inline(always)]
    pub fn get(&self, m: i64, n: i64) -> N {
        let r = &self.region;
        if m < r.m0 || m > r.m1 || n < r.n0 || n > r.n1 {
            return N::ZERO;
        }
        let i = (m - r.m0) as usize + (n - r.n0) as usize * r.width();
        self.data.get(i).copied().unwrap_or(N::ZERO)
    }
}

impl<'s, N: Num> Sheet<'s, N> {
    /// `len` samples of row `n` from column `m0` (all inside the region).
    #[inline(always)]
    pub fn row(&self, n: i64, m0: i64, len: usize) -> &'s [N] {
        let r = &self.region;
        let start = (m0 - r.m0) as usize + (n - r.n0) as usize * r.width();
        self.data.get(start..start + len).unwrap_or(&[])
    }
}

impl<N: Num> Sheet<'_, N> {
    /// Whether any density in `region` lies inside the visible range
    /// `(lo, hi)` (see `Lut::visible`) — if none does, no bilinear value over
    /// the region can.
    pub fn may_show(&self, (lo, hi): (N, N), region: Region) -> bool {
        let w = region.width();
        let (mut below, mut above) = (true, true);
        for n in region.n0..=region.n1 {
            let row = self.row(n, region.m0, w);
            if row.len() < w {
                return true; // outside the computed region: assume visible
            }
            for &d in row {
                below &= d <= lo;
                above &= d >= hi;
            }
            if !below && !above {
                return true;
            }
        }
        !below && !above
    }
}

/// The voxels along one sheet axis whose footprints reach samples `lo..=hi`.
pub(crate) fn voxel_range(
    lo: i64,
    hi: i64,
    half: i64,
    k: i64,
    n: usize,
    boundary: Boundary,
) -> (i64, i64) {
    let first = (lo - half + k - 1).div_euclid(k);
    let last = (hi + half).div_euclid(k);
    match boundary {
        Boundary::Zero => (first.max(0), last.min(n as i64 - 1)),
        Boundary::Periodic => (first, last),
    }
}

/// The footprint samples of voxel `i` that fall in `lo..=hi`, as a range of
/// sheet samples.
#[inline(always)]
fn footprint(i: i64, half: i64, k: i64, lo: i64, hi: i64) -> (i64, i64) {
    ((i * k - half).max(lo), (i * k + half).min(hi))
}

/// The volume position of in-slice voxel `(i, j)` of slice `s`.
#[inline(always)]
fn position(ax: Axes, i: i64, j: i64, s: i64) -> [i64; 3] {
    let mut p = [0i64; 3];
    p[ax.b] = i;
    p[ax.c] = j;
    p[ax.a] = s;
    p
}

/// Whether the 1D footprint table is the identity at one sample per voxel
/// (the caller checks `k = 1`): weight one at the centre, every other tap
/// zero.
fn is_identity<N: Num>(values: &[N], half: i64) -> bool {
    values.iter().enumerate().all(|(t, &v)| {
        if t as i64 == half {
            v == N::ONE
        } else {
            v == N::ZERO
        }
    })
}

/// Adds the slices in reach, weighted by `taps`, into `nj` rows of `ni`
/// samples, `stride` apart in `buf`: row `jj` holds voxels `i0 .. i0 + ni`
/// of in-slice row `j0 + jj`.
fn combine<N: Num>(
    t: &mut Tile,
    vol: &Volume,
    taps: &Taps<N>,
    (i0, j0): (i64, i64),
    (ni, nj): (usize, usize),
    (buf, stride): (&mut [N], usize),
) {
    let plan = t.plan;
    let ax = plan.axes;
    let pos = |i, j, s| position(ax, i, j, s);
    for tap in 0..taps.len {
        let wz = taps.weights[tap];
        if wz == N::ZERO {
            continue;
        }
        let s = taps.first + tap as i64;
        let rows = buf
            .chunks_mut(stride)
            .take(nj)
            .filter_map(|r| r.get_mut(..ni));
        t.stats.splats += (ni * nj) as u64;
        if vol.boundary() == Boundary::Zero {
            // Rows inside the volume (i and j are clipped to it): one
            // strided line per row; slices outside contribute zero.
            if s < 0 || s >= plan.dims[ax.a] as i64 {
                continue;
            }
            let step = vol.stride(ax.b);
            for (jj, row) in rows.enumerate() {
                if let Some(first) = vol.index(pos(i0, j0 + jj as i64, s)) {
                    vol.add_line(first, step, wz, row, &mut t.sat);
                }
            }
            continue;
        }
        for (jj, row) in rows.enumerate() {
            for (ii, o) in row.iter_mut().enumerate() {
                let d: N = vol.density(pos(i0 + ii as i64, j0 + jj as i64, s), &mut t.sat);
                *o = o.mul_add(d, wz, &mut t.sat);
            }
        }
    }
}

/// Adds the plane with slice weights `taps` over the non-empty `region`
/// into the cleared `out` (`region.width() * region.height()` samples).
/// `values` is the 1D footprint table; `scratch` holds the separable path's
/// intermediate results.
pub(crate) fn reconstruct<N: Num>(
    t: &mut Tile,
    vol: &Volume,
    values: &[N],
    taps: &Taps<N>,
    sheet: SheetMut<N>,
    scratch: &mut [N],
) {
    let (plan, region, out) = (t.plan, sheet.region, sheet.data);
    let (w, h) = (region.width(), region.height());
    let ax = plan.axes;
    let k = plan.k as i64;
    let half = plan.half_width as i64;
    let (i0, i1) = voxel_range(
        region.m0,
        region.m1,
        half,
        k,
        plan.dims[ax.b],
        vol.boundary(),
    );
    let (j0, j1) = voxel_range(
        region.n0,
        region.n1,
        half,
        k,
        plan.dims[ax.c],
        vol.boundary(),
    );
    if i1 < i0 || j1 < j0 {
        return;
    }
    let pos = |i, j, s| position(ax, i, j, s);
    match plan.scene.splat {
        Splat::PerVoxel => {
            for tap in 0..taps.len {
                let wz = taps.weights[tap];
                if wz == N::ZERO {
                    continue;
                }
                let s = taps.first + tap as i64;
                for j in j0..=j1 {
                    let (na, nb) = footprint(j, half, k, region.n0, region.n1);
                    for i in i0..=i1 {
                        let d: N = vol.density(pos(i, j, s), &mut t.sat);
                        if d == N::ZERO {
                            continue;
                        }
                        let wd = d.mul(wz, &mut t.sat);
                        let (ma, mb) = footprint(i, half, k, region.m0, region.m1);
                        t.stats.splats += 1;
                        t.stats.sheet_samples += ((nb - na + 1) * (mb - ma + 1)).max(0) as u64;
                        for n in na..=nb {
                            let wy = wd.mul(values[(n - j * k + half) as usize], &mut t.sat);
                            let row = &mut out[(n - region.n0) as usize * w..][..w];
                            let vals = &values
                                [(ma - i * k + half) as usize..=(mb - i * k + half) as usize];
                            let dst =
                                &mut row[(ma - region.m0) as usize..=(mb - region.m0) as usize];
                            for (o, v) in dst.iter_mut().zip(vals) {
                                *o = o.mul_add(wy, *v, &mut t.sat);
                            }
                        }
                    }
                }
            }
        }
        Splat::Separable if k == 1 && is_identity(values, half) => {
            // k = 1 and h(±1) = 0 (the tent): sample (m, n) is voxel (m, n)'s
            // combination along z, and both in-plane passes would multiply
            // by one and add zeros — exact in every numeric type, so the
            // slices are combined straight into the sheet (same bytes).
            let (i0, i1) = voxel_range(region.m0, region.m1, 0, 1, plan.dims[ax.b], vol.boundary());
            let (j0, j1) = voxel_range(region.n0, region.n1, 0, 1, plan.dims[ax.c], vol.boundary());
            if i1 < i0 || j1 < j0 {
                return;
            }
            let (ni, nj) = ((i1 - i0 + 1) as usize, (j1 - j0 + 1) as usize);
            let first = (j0 - region.n0) as usize * w + (i0 - region.m0) as usize;
            let Some(buf) = out.get_mut(first..) else {
                return;
            };
            combine(t, vol, taps, (i0, j0), (ni, nj), (buf, w));
            t.stats.sheet_samples += (ni * nj) as u64;
        }
        Splat::Separable => {
            let ni = (i1 - i0 + 1) as usize;
            let nj = (j1 - j0 + 1) as usize;
            if scratch.len() < ni * nj + ni * h {
                return;
            }
            let (comb, rest) = scratch.split_at_mut(ni * nj);
            let tmp = &mut rest[..ni * h];
            // 1. Combine the slices in reach along z: comb[j][i].
            comb.fill(N::ZERO);
            combine(t, vol, taps, (i0, j0), (ni, nj), (comb, ni));
            // 2. Along the sheet rows' axis: tmp[n][i] = Σ_j comb[j][i] h(n/k - j).
            tmp.fill(N::ZERO);
            for (jj, src) in comb.chunks_exact(ni).enumerate() {
                let j = j0 + jj as i64;
                let (na, nb) = footprint(j, half, k, region.n0, region.n1);
                for n in na..=nb {
                    let wv = values[(n - j * k + half) as usize];
                    let dst = &mut tmp[(n - region.n0) as usize * ni..][..ni];
                    for (o, c) in dst.iter_mut().zip(src) {
                        *o = o.mul_add(*c, wv, &mut t.sat);
                    }
                }
            }
            // 3. Along the columns: out[n][m] = Σ_i tmp[n][i] h(m/k - i).
            for (nn, src) in tmp.chunks_exact(ni).enumerate() {
                let row = &mut out[nn * w..][..w];
                for (ii, &tv) in src.iter().enumerate() {
                    if tv == N::ZERO {
                        continue;
                    }
                    let i = i0 + ii as i64;
                    let (ma, mb) = footprint(i, half, k, region.m0, region.m1);
                    if mb < ma {
                        continue;
                    }
                    let vals = &values[(ma - i * k + half) as usize..=(mb - i * k + half) as usize];
                    let dst = &mut row[(ma - region.m0) as usize..=(mb - region.m0) as usize];
                    t.stats.sheet_samples += dst.len() as u64;
                    for (o, v) in dst.iter_mut().zip(vals) {
                        *o = o.mul_add(tv, *v, &mut t.sat);
                    }
                }
            }
        }
    }
}
