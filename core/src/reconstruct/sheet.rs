//! Density sheets: reconstruction of one plane over a region of sheet samples.
//!
//! Sheet sample `(m, n)` sits at in-slice index position `(m / k, n / k)`.
//! A sheet value never depends on the region it is computed in: every
//! sample sums the same contributions in the same order (taps, then rows,
//! then columns, ascending), so a frame assembled from tiles is bit-identical
//! to the full frame.

use crate::input::{Boundary, Lines, Volume};
use crate::num::Num;
use crate::plan::{Axes, Plan, Region, Tile};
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

/// Adds the splat of a row of values into a row of samples: `dst[m - m0]
/// += Σ_l src[l - l0] table[m - step l - t0]` for every sample `m` the
/// row holds, where entry `e` of `table` lands `t0 + e` samples from a
/// value's first (`step` samples a value). By table entry, each entry one
/// strided multiply-add along the row — which vectorises, where a loop
/// per value (a branch on zero, a footprint clipped to the row each)
/// does not. Every sample still sums its terms in ascending `l` (the
/// entries run backwards) and a zero term adds nothing (accumulators
/// start at +0), so the bits are those of the loop per value. Returns
/// the products of non-zero values (`N_sheet`). (Out of line on
/// bare-metal targets, where flash is the budget; inlined elsewhere.)
#[cfg_attr(target_os = "none", inline(never))]
#[cfg_attr(not(target_os = "none"), inline(always))]
pub(crate) fn splat_row<N: Num>(
    (dst, m0): (&mut [N], i64),
    (src, l0): (&[N], i64),
    (table, t0): (&[N], i64),
    step: i64,
    sat: &mut u32,
) -> u64 {
    let (m1, l1) = (m0 + dst.len() as i64 - 1, l0 + src.len() as i64 - 1);
    let step = step.max(1);
    let nonzero = |s: &[N]| s.iter().map(|&v| u32::from(v != N::ZERO)).sum::<u32>();
    let every = nonzero(src);
    let mut products = 0;
    for (e, &h) in table.iter().enumerate().rev() {
        let t = t0 + e as i64;
        // The values whose entry `e` lands inside the row.
        let la = (m0 - t + step - 1).div_euclid(step).max(l0);
        let lb = (m1 - t).div_euclid(step).min(l1);
        if lb < la {
            continue;
        }
        let n = (lb - la + 1) as usize;
        let (first, from) = ((step * la + t - m0) as usize, (la - l0) as usize);
        let (Some(out), Some(vals)) = (dst.get_mut(first..), src.get(from..from + n)) else {
            continue; // the bounds above keep both inside: unreachable
        };
        // `N_sheet` counts the locations non-zero values write, zero
        // entries of the table included, as the loop per value did (it
        // skipped zero values): the same count on every path.
        // (The row's count, less the few values this entry misses.)
        products += (every - nonzero(&src[..from]) - nonzero(&src[from + n..])) as u64;
        if h == N::ZERO {
            continue; // adds zeros
        }
        if N::FLOAT && !h.to_f32().is_finite() {
            // A degenerate table (a plan at the edge of f32): zero times
            // infinity is NaN, so zero values add nothing, as they did.
            for (o, &v) in out.iter_mut().step_by(step as usize).zip(vals) {
                if v != N::ZERO {
                    *o = o.mul_add(v, h, sat);
                }
            }
        } else if step == 1 {
            for (o, &v) in out.iter_mut().zip(vals) {
                *o = o.mul_add(v, h, sat);
            }
        } else {
            for (o, &v) in out.iter_mut().step_by(step as usize).zip(vals) {
                *o = o.mul_add(v, h, sat);
            }
        }
    }
    products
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

/// Whether the plan's separable sheets are the slices' combination itself:
/// one sample per voxel and a kernel that interpolates — one at 0, zero at
/// every other integer (the box, the tent, Catmull-Rom). Its footprint
/// table is then the identity in every numeric type (an exact 1 and exact
/// 0s convert exactly; a test checks [`is_identity`] agrees), so the
/// separable passes and their scratch are not needed. By name, not by
/// evaluating the kernel: on the device that is soft double precision
/// and flash.
pub(crate) fn combines_straight(plan: &Plan) -> bool {
    use crate::scene::kernel::Kernel::{Box, CatmullRom, Tent};
    plan.k == 1 && matches!(plan.scene.kernel, Box | Tent | CatmullRom)
}

/// Whether [`reconstruct`] writes every sample of `region` before adding
/// to any, so its sheet need not be cleared: slices combined straight over
/// a region inside the slices, the first slice read at weight one (written,
/// not added: [`combine`]) and inside the volume. Not on bare metal, whose
/// combination always adds. (Its rule is `combine`'s, said twice: shared
/// in one function, the device's flash grew by 192 B — the bare-metal
/// test first here lets its code fold away.)
pub(crate) fn overwrites<N: Num>(
    plan: &Plan,
    vol: &Volume,
    (values, taps): (&[N], &Taps<N>),
    region: Region,
) -> bool {
    let ax = plan.axes;
    let inside = |(lo, hi): (i64, i64), n: usize| lo >= 0 && hi < n as i64;
    let straight = combines_straight(plan)
        && plan.scene.splat == Splat::Separable
        && is_identity(values, plan.half_width as i64);
    let first = (0..taps.len.min(taps.weights.len())).find(|&k| taps.weights[k] != N::ZERO);
    !cfg!(target_os = "none")
        && straight
        && vol.boundary() == Boundary::Zero
        && inside((region.m0, region.m1), plan.dims[ax.b])
        && inside((region.n0, region.n1), plan.dims[ax.c])
        && first.is_some_and(|k| {
            let s = taps.first + k as i64;
            taps.weights[k] == N::ONE && s >= 0 && s < plan.dims[ax.a] as i64
        })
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

/// Adds the slices in reach, weighted by `taps`, into `nj` cleared rows of
/// `ni` samples, `stride` apart in `buf`: row `jj` holds voxels `i0 .. i0 +
/// ni` of in-slice row `j0 + jj`.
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
    // Until a slice is added the rows are clear: a weight of one then
    // writes the densities instead of adding them (the same values).
    let mut clear = true;
    for tap in 0..taps.len {
        let wz = taps.weights[tap];
        if wz == N::ZERO {
            continue;
        }
        let first_added = core::mem::replace(&mut clear, false);
        // (Bare metal keeps one line reader: flash is its budget.)
        let set = first_added && wz == N::ONE && !cfg!(target_os = "none");
        let s = taps.first + tap as i64;
        t.stats.splats += (ni * nj) as u64;
        if vol.boundary() == Boundary::Zero {
            // Slices outside contribute zero.
            if s < 0 || s >= plan.dims[ax.a] as i64 {
                continue;
            }
            // The rows are clipped to the volume (`voxel_range`): every row
            // lies inside, one strided line each, all read at once.
            let at = |jj: usize| vol.index(pos(i0, j0 + jj as i64, s));
            let (Some(first), Some(_)) = (at(0), at(nj.saturating_sub(1))) else {
                continue;
            };
            let at = (first, vol.stride(ax.b), vol.stride(ax.c));
            let lines = Lines::new(&mut *buf, ni, nj, stride);
            match set {
                true => vol.set_lines(at, lines, &mut t.sat),
                false => vol.add_lines(at, wz, lines, &mut t.sat),
            }
            continue;
        }
        let rows = buf
            .chunks_mut(stride)
            .take(nj)
            .filter_map(|r| r.get_mut(..ni));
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
            for (row, src) in out.chunks_exact_mut(w).zip(tmp.chunks_exact(ni)) {
                let along = (row, region.m0);
                t.stats.sheet_samples +=
                    splat_row(along, (src, i0), (values, -half), k, &mut t.sat);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::num::Q16;

    /// The plan leaves the scratch out only where every frame's table is the
    /// identity, so the reconstruction never takes the separable path
    /// without it (which would leave the sheet empty); and it does for the
    /// kernels that interpolate at one sample per voxel.
    #[test]
    fn straight_combination_is_planned_only_for_identity_tables() {
        use crate::reconstruct::footprint::build_values;
        use crate::scene::kernel::Kernel;
        use crate::scene::transfer::{pt, TransferFunction};
        use crate::scene::{Method, Scene};
        let tf = TransferFunction::new(&[pt(0.0, 0.0), pt(1.0, 0.5)]).unwrap();
        let mut straight = [false; Kernel::ALL.len()];
        for (i, kernel) in Kernel::ALL.into_iter().enumerate() {
            for k in 1..=3 {
                let mut s = Scene::new(Method::Fast, tf.clone());
                (s.kernel, s.sheet_res) = (kernel, k);
                let plan = Plan::new(&s, [9, 8, 7], [1.0; 3]).unwrap();
                if !combines_straight(&plan) {
                    continue;
                }
                assert_eq!(k, 1, "{kernel:?}");
                straight[i] = true;
                let half = plan.half_width as i64;
                let len = 2 * plan.half_width + 1;
                let (mut f, mut q, mut sat) = ([0f32; 16], [Q16::ZERO; 16], 0);
                build_values(kernel, k, &mut f[..len], &mut sat);
                build_values(kernel, k, &mut q[..len], &mut sat);
                assert!(is_identity(&f[..len], half), "{kernel:?}: {f:?}");
                assert!(is_identity(&q[..len], half), "{kernel:?}");
                let mem = plan.memory(16, 16).unwrap();
                assert_eq!(mem.scratch, 0, "{kernel:?}");
            }
        }
        // Independently: the kernels that are one at 0 and zero at every
        // other integer.
        let interpolating = Kernel::ALL
            .map(|k| (-3..=3).all(|t: i32| k.eval(t as f64) == if t == 0 { 1.0 } else { 0.0 }));
        assert_eq!(straight, interpolating);
    }

    /// Where [`overwrites`] says the reconstruction writes every sample, a
    /// sheet full of stale values comes out as a cleared one does (so the
    /// clearing it saves changes no bit); and it says so for some planes
    /// and regions and not for others.
    #[test]
    fn an_overwritten_sheet_needs_no_clearing() {
        use crate::input::Samples;
        use crate::reconstruct::footprint::{build_values, build_z, taps, z_table_len};
        use crate::scene::kernel::Kernel;
        use crate::scene::transfer::{pt, TransferFunction};
        use crate::scene::{Method, Scene};
        let dims = [9, 8, 7];
        let mut bits = crate::testing::xorshift(0x0DD5_EED5);
        let samples: [u8; 9 * 8 * 7] = core::array::from_fn(|_| bits.next().unwrap() as u8);
        let vol = Volume::new(Samples::U8(&samples), dims).unwrap();
        let tf = TransferFunction::new(&[pt(0.0, 0.0), pt(1.0, 0.5)]).unwrap();
        let (mut yes, mut no) = (0, 0);
        for case in 0..400 {
            let method = [Method::Fast, Method::Complete][case % 2];
            let mut s = Scene::new(method, tf.clone());
            s.kernel = [Kernel::Tent, Kernel::Box, Kernel::CatmullRom][case / 2 % 3];
            s.camera.azimuth = (case * 37 % 360) as f64;
            s.camera.elevation = (case * 23 % 170) as f64 - 85.0;
            s.sheet_res = [1, 1, 0][case % 3];
            let plan = Plan::new(&s, dims, [1.0; 3]).unwrap();
            let mut sat = 0;
            let (mut values, mut zt) = ([0f32; 512], [0f32; 1024]);
            let values = &mut values[..2 * plan.half_width + 1];
            build_values(s.kernel, plan.k, values, &mut sat);
            let zt = &mut zt[..z_table_len(&plan)];
            build_z(&plan, zt, &mut sat);
            let ax = plan.axes;
            let mut next = |n: usize| bits.next().unwrap() as usize % n;
            let (nb, nc) = (dims[ax.b] as i64, dims[ax.c] as i64);
            let m0 = next(nb as usize + 2) as i64 - 1;
            let n0 = next(nc as usize + 2) as i64 - 1;
            let region = Region {
                m0,
                m1: m0 + next((nb - m0 + 1).max(1) as usize) as i64,
                n0,
                n1: n0 + next((nc - n0 + 1).max(1) as usize) as i64,
            };
            let q = next(plan.planes);
            let taps = taps(&plan, zt, q, &mut sat);
            if !overwrites(&plan, &vol, (&*values, &taps), region) {
                no += 1;
                continue;
            }
            yes += 1;
            let len = region.width() * region.height();
            let (mut clean, mut stale) = ([0f32; 128], [f32::NAN; 128]);
            for out in [&mut clean, &mut stale] {
                let mut t = Tile::new(&plan, plan.full_frame());
                let sheet = SheetMut {
                    data: &mut out[..len],
                    region,
                };
                reconstruct(&mut t, &vol, values, &taps, sheet, &mut []);
            }
            assert_eq!(
                clean[..len],
                stale[..len],
                "case {case}: {region:?} plane {q}"
            );
        }
        assert!(yes > 50 && no > 50, "{yes} overwritten, {no} not");
    }

    /// The loop per value `splat_row` replaced: each non-zero value adds
    /// its table, clipped to the row (the reference).
    fn per_value<N: Num>(
        (dst, m0): (&mut [N], i64),
        (src, l0): (&[N], i64),
        (table, t0): (&[N], i64),
        step: i64,
    ) -> u64 {
        let (mut sat, mut n) = (0, 0);
        let m1 = m0 + dst.len() as i64 - 1;
        for (ii, &v) in src.iter().enumerate() {
            if v == N::ZERO {
                continue;
            }
            let l = l0 + ii as i64;
            let (ma, mb) = (
                (step * l + t0).max(m0),
                (step * l + t0 + table.len() as i64 - 1).min(m1),
            );
            for m in ma..=mb {
                let o = &mut dst[(m - m0) as usize];
                *o = o.mul_add(v, table[(m - step * l - t0) as usize], &mut sat);
                n += 1;
            }
        }
        n
    }

    /// Random rows (a third of the values zero), tables (some entries
    /// zero, a few infinite) and offsets, steps 1-3: the same values (NaN
    /// where it made NaN) and the same count as the loop per value, in
    /// f32 and Q15.16.
    #[test]
    fn splat_row_is_the_loop_per_value() {
        fn check<N: Num>(case: usize, bits: &mut impl Iterator<Item = u32>) {
            let mut next = |n: u32| bits.next().unwrap_or(0) % n.max(1);
            fn value<N: Num>(next: &mut impl FnMut(u32) -> u32, zero_in: u32) -> N {
                if next(zero_in) == 0 {
                    N::ZERO
                } else {
                    N::from_f32(next(2000) as f32 / 1000.0 - 1.0, &mut 0)
                }
            }
            let step = 1 + (case % 3) as i64;
            let mut table: [N; 7] = core::array::from_fn(|_| value(&mut next, 4));
            if case.is_multiple_of(50) {
                // A degenerate plan's infinite entry (f32 only: Q15.16 saturates).
                table[case / 50 % 7] = N::from_f32(f32::INFINITY, &mut 0);
            }
            let table = &table[..1 + next(7) as usize];
            let src: [N; 40] = core::array::from_fn(|_| value(&mut next, 3));
            let src = &src[..next(41) as usize];
            let (l0, t0, m0) = (next(9) as i64 - 4, next(9) as i64 - 6, next(30) as i64 - 10);
            let len = next(60) as usize;
            let (mut a, mut b) = ([N::ZERO; 60], [N::ZERO; 60]);
            let n = splat_row((&mut a[..len], m0), (src, l0), (table, t0), step, &mut 0);
            let m = per_value((&mut b[..len], m0), (src, l0), (table, t0), step);
            let same = a.iter().zip(&b).all(|(x, y)| x == y || (x != x && y != y));
            assert!(same, "case {case}: {table:?} {src:?}");
            assert_eq!(n, m, "case {case}: count");
        }
        let mut bits = crate::testing::xorshift(0x5EED_1234);
        for case in 0..3000 {
            check::<f32>(case, &mut bits);
            check::<Q16>(case, &mut bits);
        }
    }
}
