//! High-resolution splatting (fast, complete, intermediate) for one tile:
//! for every plane front to back, reconstruct the density sheet over the
//! region the tile reads, then warp it bilinearly into the tile and
//! composite (Alg 5, Fig 4.5).
//!
//! Two orders of classification ([`Classify`]):
//! - `Pixel` (default): densities (and, when shading, gradients) are
//!   interpolated to the pixel, then classified and shaded there. Steep
//!   transfer functions and narrow highlights stay sharp.
//! - `Sheet` (the thesis's order): every sheet sample is classified and
//!   shaded, and the premultiplied colours are interpolated to the pixel.

use crate::footprint::taps;
use crate::num::{bilerp, Num};
use crate::plan::{Classify, Memory, Plan, Rect, Region, Splat};
use crate::render::{over, Frame, Source};
use crate::sheet::{reconstruct, Sheet};
use crate::stats::Stats;
use crate::{octree, synthesis};

/// Sheet region the plane `p` is reconstructed over: what the tile reads,
/// and with shading also what the neighbouring planes read (their z
/// gradients look here), grown by the gradient offset — past the sheet's
/// edge too, so gradients there see what the kernel sees outside the box.
fn density_region(needs: &mut Needs, p: usize) -> Region {
    let plan = needs.plan;
    if plan.grad_reach == 0 {
        return needs.get(p);
    }
    // Plane p is read by the planes whose z difference reaches it.
    let reach = plan.grad_reach;
    let last = (p + reach).min(plan.planes - 1);
    let r = (p.saturating_sub(reach)..=last).fold(Region::EMPTY, |r, q| r.union(needs.get(q)));
    r.grow(plan.grad_offset as i64)
}

/// What the tile's pixels read at each plane ([`Plan::needed`]) for a
/// sliding window of planes: every plane's region is asked for by up to
/// `2 reach + 2` others, and computed once (double precision is software
/// arithmetic on a single-precision FPU).
struct Needs<'p> {
    plan: &'p Plan,
    tile: Rect,
    regions: [Region; RING],
    planes: [usize; RING],
}

impl<'p> Needs<'p> {
    fn new(plan: &'p Plan, tile: Rect) -> Self {
        Needs {
            plan,
            tile,
            regions: [Region::EMPTY; RING],
            planes: [usize::MAX; RING],
        }
    }

    fn get(&mut self, q: usize) -> Region {
        let slot = q % RING;
        if self.planes[slot] != q {
            let plan = self.plan;
            self.regions[slot] = plan.needed(self.tile, plan.plane_z(q));
            self.planes[slot] = q;
        }
        self.regions[slot]
    }
}

pub(crate) fn render<N: Num>(
    f: &Frame<N>,
    tile: Rect,
    mem: &Memory,
    accum: &mut [N],
    rest: &mut [N],
    stats: &mut Stats,
) {
    let plan = f.plan;
    let (sheets, rest) = rest.split_at_mut(mem.sheets);
    let (classified, rest) = rest.split_at_mut(mem.classified);
    let (gradients, scratch) = rest.split_at_mut(mem.gradients);
    let scratch = &mut scratch[..mem.scratch];
    let (ring, reach) = (plan.ring(), plan.grad_reach);
    let mut sat = 0u32;
    let mut slots = Slots {
        sheets,
        regions: [Region::EMPTY; RING],
        ring,
        slot_len: mem.sheets / ring,
    };
    let mut needs = Needs::new(plan, tile);
    let in_plane = (ring > 1).then(|| Gradient::in_plane_scale(plan, &mut sat));
    for p in 0..plan.planes {
        // Keep planes p - reach ..= p + reach: build what is new.
        let first = if p == 0 { 0 } else { p + reach };
        for q in first..=(p + reach).min(plan.planes - 1) {
            let region = density_region(&mut needs, q);
            slots.build(f, q, region, scratch, stats, &mut sat);
        }
        let z = plan.plane_z(p);
        let need = needs.get(p);
        if need.is_empty() {
            continue;
        }
        let cur = slots.get(p);
        if plan.scene.classify == Classify::Pixel
            && f.segments.is_none()
            && !cur.may_show(f.lut.visible(), need)
        {
            // Every pixel's four corners lie in `need`: none would show.
            continue;
        }
        let grad = in_plane.map(|scale| {
            let (lo, hi) = (p.saturating_sub(reach), (p + reach).min(plan.planes - 1));
            let prev = (lo < p).then(|| (slots.get(lo), plan.plane_z(lo)));
            let next = (hi > p).then(|| (slots.get(hi), plan.plane_z(hi)));
            Gradient::new(plan, z, scale, cur, prev, next, &mut sat)
        });
        let slab = Slab::new(plan, z, &mut sat);
        match plan.scene.classify {
            Classify::Sheet => {
                classify_sheet(f, slab, need, cur, grad.as_ref(), classified, &mut sat);
                let cls = Sheet {
                    data: classified,
                    region: need,
                };
                composite_classified(f, tile, z, &cls, accum, &mut sat);
            }
            Classify::Pixel => {
                let g = grad.as_ref().map(|g| {
                    g.fill(need, gradients, &mut sat);
                    Sheet {
                        data: &gradients[..],
                        region: need,
                    }
                });
                let at = Plane { p, z, slab, need };
                composite_densities(f, tile, at, &cur, g.as_ref(), accum, &mut sat);
            }
        }
    }
    stats.saturations += sat as u64;
}

/// Most density sheets kept at once.
const RING: usize = 2 * crate::plan::MAX_GRAD_REACH + 1;

/// The density sheets: one slot, or a ring of `2 reach + 1` (the plane and
/// the planes its z gradient reads) for z-gradients.
struct Slots<'s, N> {
    sheets: &'s mut [N],
    regions: [Region; RING],
    ring: usize,
    slot_len: usize,
}

impl<N: Num> Slots<'_, N> {
    /// Reconstructs plane `q` over `region` into its slot.
    fn build(
        &mut self,
        f: &Frame<N>,
        q: usize,
        region: Region,
        scratch: &mut [N],
        stats: &mut Stats,
        sat: &mut u32,
    ) {
        let plan = f.plan;
        let slot = q % self.ring;
        let t = taps::<N>(plan, f.ztable, plan.plane_index(q), sat);
        let slot_buf = &mut self.sheets[slot * self.slot_len..][..self.slot_len];
        // Every reconstruction adds into a cleared sheet of exactly the
        // region. The plan sizes the slot for the largest region; a shorter
        // one is a bug upstream, answered with an empty sheet, not a panic.
        let Some(out) = slot_buf.get_mut(..region.width() * region.height()) else {
            self.regions[slot] = Region::EMPTY;
            return;
        };
        out.fill(N::ZERO);
        self.regions[slot] = region;
        if region.is_empty() {
            return;
        }
        match (&f.source, plan.pyramid.as_ref()) {
            (Source::Samples(vol), _) => {
                reconstruct(plan, vol, f.footprint, &t, region, out, scratch, stats)
            }
            (Source::Wavelet { coeffs, tables }, Some(sh)) => match plan.scene.splat {
                Splat::Separable => synthesis::reconstruct(
                    plan, sh, tables, coeffs, &t, region, out, scratch, stats,
                ),
                Splat::PerVoxel => {
                    octree::reconstruct(plan, sh, tables, coeffs, &t, region, out, stats)
                }
            },
            (Source::Wavelet { .. }, None) | (Source::Field(_), _) => {}
        }
    }

    fn get(&self, q: usize) -> Sheet<'_, N> {
        let slot = q % self.ring;
        Sheet {
            data: &self.sheets[slot * self.slot_len..][..self.slot_len],
            region: self.regions[slot],
        }
    }
}

/// How a plane's slab turns extinction into opacity: interior slabs take the
/// table's precomputed opacity, the first and last are clipped to the box
/// and use their own length.
#[derive(Clone, Copy)]
struct Slab<N> {
    clipped_len: Option<N>,
}

impl<N: Num> Slab<N> {
    fn new(plan: &Plan, z: f64, sat: &mut u32) -> Self {
        let (lo, hi) = plan.slab(z);
        let clipped_len = ((hi - lo) < plan.plane_step)
            .then(|| N::from_f64((hi - lo) * plan.spacing[plan.axes.a] / plan.cos_theta, sat));
        Slab { clipped_len }
    }

    /// Classifies density `d`: premultiplied `[r a, g a, b a, a]` (shaded
    /// with the gradient `g` yields, when it yields one), or `[a]` in
    /// absorption-only mode. The gradient is asked for only when the sample
    /// is not transparent: a transparent sample is zero however it is lit.
    #[inline(always)]
    fn classify<const CH: usize>(
        self,
        f: &Frame<N>,
        d: N,
        g: impl FnOnce(&mut u32) -> Option<[N; 3]>,
        sat: &mut u32,
    ) -> [N; CH] {
        let mut out = [N::ZERO; CH];
        if CH == 1 {
            let [a, tau]: [N; 2] = f.lut.lookup(d, sat);
            out[0] = self.clipped_len.map_or(a, |len| opacity(tau, len, sat));
            return out;
        }
        if f.lut.premultiplied() {
            match self.clipped_len {
                None => {
                    let v: [N; 4] = f.lut.lookup(d, sat);
                    out[..4].copy_from_slice(&v);
                }
                Some(len) => {
                    // Rescale the premultiplied colour to the clipped opacity.
                    let v: [N; 5] = f.lut.lookup(d, sat);
                    let a = opacity(v[4], len, sat);
                    let scale = if v[3] > N::ZERO {
                        a.div(v[3], sat)
                    } else {
                        N::ZERO
                    };
                    out[..4].copy_from_slice(&[
                        v[0].mul(scale, sat),
                        v[1].mul(scale, sat),
                        v[2].mul(scale, sat),
                        a,
                    ]);
                }
            }
            return out;
        }
        // Opacity first: a transparent sample needs no colour.
        let row = f.lut.at(d);
        let a = match self.clipped_len {
            None => row.value(3, sat),
            Some(len) => opacity(row.value(4, sat), len, sat),
        };
        if a == N::ZERO {
            return out;
        }
        let mut rgb: [N; 3] = core::array::from_fn(|c| row.value(c, sat));
        if let Some(light) = &f.light {
            if let Some(g) = g(sat) {
                light.apply(&mut rgb, g, sat);
            }
        }
        out[..4].copy_from_slice(&[
            rgb[0].mul(a, sat),
            rgb[1].mul(a, sat),
            rgb[2].mul(a, sat),
            a,
        ]);
        out
    }
}

/// `1 - exp(-tau len)`.
#[inline(always)]
fn opacity<N: Num>(tau: N, len: N, sat: &mut u32) -> N {
    N::ONE.sub(tau.mul(len, sat).exp_neg(), sat)
}

/// The thesis's order: classifies (and shades) the sheet samples of `need`
/// into `out` (premultiplied `[r a, g a, b a, a]`, or `[a]`).
#[inline(never)]
fn classify_sheet<N: Num>(
    f: &Frame<N>,
    slab: Slab<N>,
    need: Region,
    cur: Sheet<N>,
    grad: Option<&Gradient<N>>,
    out: &mut [N],
    sat: &mut u32,
) {
    let width = need.width();
    let colour = f.plan.colour();
    let mut rows = out.chunks_exact_mut(width * if colour { 4 } else { 1 });
    for n in need.n0..=need.n1 {
        let Some(dst) = rows.next() else { return };
        let row = cur.row(n, need.m0, width);
        if colour {
            for (i, (o, &d)) in dst.chunks_exact_mut(4).zip(row).enumerate() {
                let g = |sat: &mut u32| grad.map(|g| g.at(need.m0 + i as i64, n, sat));
                o.copy_from_slice(&slab.classify::<4>(f, d, g, sat));
            }
        } else {
            for (o, &d) in dst.iter_mut().zip(row) {
                *o = slab.classify::<1>(f, d, |_| None, sat)[0];
            }
        }
    }
}

/// Central differences on the sheets: in-plane with the plan's offset, and
/// across the neighbouring planes (one-sided at the first and last).
struct Gradient<'s, N> {
    axes: [usize; 3],
    offset: i64,
    inv_in_plane: [N; 2],
    cur: Sheet<'s, N>,
    prev: Option<Sheet<'s, N>>,
    next: Option<Sheet<'s, N>>,
    inv_z: N,
}

type Neighbour<'s, N> = Option<(Sheet<'s, N>, f64)>;

impl<'s, N: Num> Gradient<'s, N> {
    /// The in-plane central differences' scale, `1 / (2 offset step)` per
    /// sheet axis: the same for every plane (computed once per tile; double
    /// precision is software arithmetic on a single-precision FPU).
    fn in_plane_scale(plan: &Plan, sat: &mut u32) -> [N; 2] {
        let ax = plan.axes;
        let off = plan.grad_offset as f64;
        let step = [ax.b, ax.c].map(|a| plan.spacing[a] / plan.k as f64);
        step.map(|s| N::from_f64(1.0 / (2.0 * off * s), sat))
    }

    fn new(
        plan: &Plan,
        z: f64,
        inv_in_plane: [N; 2],
        cur: Sheet<'s, N>,
        prev: Neighbour<'s, N>,
        next: Neighbour<'s, N>,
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
    fn at(&self, m: i64, n: i64, sat: &mut u32) -> [N; 3] {
        let (c, o) = (&self.cur, self.offset);
        let mut g = [N::ZERO; 3];
        g[self.axes[0]] = c
            .get(m + o, n)
            .sub(c.get(m - o, n), sat)
            .mul(self.inv_in_plane[0], sat);
        g[self.axes[1]] = c
            .get(m, n + o)
            .sub(c.get(m, n - o), sat)
            .mul(self.inv_in_plane[1], sat);
        let d = c.get(m, n);
        let p = self.prev.map_or(d, |s| s.get(m, n));
        let q = self.next.map_or(d, |s| s.get(m, n));
        g[self.axes[2]] = q.sub(p, sat).mul(self.inv_z, sat);
        g
    }

    /// Gradients of every sample of `need` into `out` (3 per sample): the
    /// arithmetic of [`Gradient::at`] on whole rows.
    #[inline(never)]
    fn fill(&self, need: Region, out: &mut [N], sat: &mut u32) {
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
                g[self.axes[0]] = c[i + 2 * ou].sub(c[i], sat).mul(self.inv_in_plane[0], sat);
                g[self.axes[1]] = up[i].sub(down[i], sat).mul(self.inv_in_plane[1], sat);
                g[self.axes[2]] = next[i].sub(prev[i], sat).mul(self.inv_z, sat);
            }
        }
    }
}

/// One pixel's bilinear footprint on the sheet: the lower corner, the
/// upper corner (clamped to the sheet) and the weights.
struct Bilinear<N> {
    lo: (i64, i64),
    hi: (i64, i64),
    fx: N,
    fy: N,
    /// The sheet coordinates themselves.
    uv: (f32, f32),
}

impl<N: Num> Bilinear<N> {
    /// The four samples' offsets (in samples) in a row-major `region`.
    #[inline(always)]
    fn idx(&self, r: &Region) -> [usize; 4] {
        let w = r.width();
        let at = |m: i64, n: i64| (m - r.m0) as usize + (n - r.n0) as usize * w;
        let ((i, j), (i1, j1)) = (self.lo, self.hi);
        [at(i, j), at(i1, j), at(i, j1), at(i1, j1)]
    }

    /// Interpolates channel `c` of the `CH`-channel samples at `idx`.
    #[inline(always)]
    fn lerp<const CH: usize>(&self, data: &[N], idx: &[usize; 4], c: usize, sat: &mut u32) -> N {
        let v = |k: usize| data.get(idx[k] * CH + c).copied().unwrap_or(N::ZERO);
        self.mix([v(0), v(1), v(2), v(3)], sat)
    }

    /// Interpolates the four corner values (in [`Bilinear::idx`] order).
    #[inline(always)]
    fn mix(&self, c: [N; 4], sat: &mut u32) -> N {
        bilerp(c, self.fx, self.fy, sat)
    }
}

/// Calls `body(accumulator, footprint, corners)` for every pixel of `tile`
/// whose ray meets the sheet at plane `z`, is not terminated, whose
/// footprint lies in `region` and for whose cell `(i, j)–(i1, j1)`
/// `corners` answers (what it read there, or `None` to skip the pixel).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn for_each_pixel<N: Num, C>(
    f: &Frame<N>,
    tile: Rect,
    z: f64,
    region: Region,
    stride: usize,
    accum: &mut [N],
    sat: &mut u32,
    corners: impl Fn([i64; 4]) -> Option<C>,
    mut body: impl FnMut(&mut [N], &Bilinear<N>, C, &mut u32),
) {
    let plan = f.plan;
    let [wu, wv] = plan.warp;
    let ub = (wu.base + z * wu.dz) as f32;
    let vb = (wv.base + z * wv.dz) as f32;
    let (ux, uy, vx, vy) = (wu.dx as f32, wu.dy as f32, wv.dx as f32, wv.dy as f32);
    let (sw, sh) = ((plan.sheet[0] - 1) as f32, (plan.sheet[1] - 1) as f32);
    // The cell test in 32 bits (two instructions fewer per comparison on
    // 32-bit cores): pixel cells lie in [0, 2^20], so clamping the bounds
    // to i32 keeps every answer.
    let narrow = |v: i64| v.clamp(i32::MIN as i64, i32::MAX as i64) as i32;
    let (last_m, last_n) = (
        narrow(plan.sheet[0] as i64 - 1),
        narrow(plan.sheet[1] as i64 - 1),
    );
    let early = f.early();
    let t_index = if plan.colour() { 3 } else { 0 };
    let (m0, m1, n0, n1) = (
        narrow(region.m0),
        narrow(region.m1),
        narrow(region.n0),
        narrow(region.n1),
    );
    for py in tile.y..tile.y + tile.h {
        let au = ub + py as f32 * uy;
        let av = vb + py as f32 * vy;
        let (x0, x1) = row_span(au, ux, sw, av, vx, sh, tile);
        let row0 = (py - tile.y) as usize * tile.w as usize;
        for px in x0..x1 {
            let u = au + px as f32 * ux;
            let v = av + px as f32 * vx;
            if !(u >= 0.0 && u <= sw && v >= 0.0 && v <= sh) {
                continue;
            }
            // u, v are in [0, 2^20]: an i32 conversion is exact and, unlike
            // f32 -> i64, a single instruction on 32-bit cores.
            let (i, j) = (u as i32, v as i32);
            let i1 = (i + 1).min(last_m);
            let j1 = (j + 1).min(last_n);
            if i < m0 || i1 > m1 || j < n0 || j1 > n1 {
                continue; // (unreachable with the plan's margins)
            }
            let (i, j, i1, j1) = (i as i64, j as i64, i1 as i64, j1 as i64);
            let Some(c) = corners([i, j, i1, j1]) else {
                continue;
            };
            let acc_i = (row0 + (px - tile.x) as usize) * stride;
            let Some(acc) = accum.get_mut(acc_i..acc_i + stride) else {
                continue;
            };
            if let Some(e) = early {
                if acc[t_index] < e {
                    continue;
                }
            }
            let b = Bilinear {
                lo: (i, j),
                hi: (i1, j1),
                fx: N::from_fraction(u - i as f32, sat),
                fy: N::from_fraction(v - j as f32, sat),
                uv: (u, v),
            };
            body(acc, &b, c, sat);
        }
    }
}

/// `Classify::Sheet`: interpolate the classified sheet and composite.
fn composite_classified<N: Num>(
    f: &Frame<N>,
    tile: Rect,
    z: f64,
    cls: &Sheet<N>,
    accum: &mut [N],
    sat: &mut u32,
) {
    fn go<N: Num, const CH: usize>(
        f: &Frame<N>,
        tile: Rect,
        z: f64,
        cls: &Sheet<N>,
        accum: &mut [N],
        sat: &mut u32,
    ) {
        let d = cls.data;
        let alpha = |k: usize| d.get(k * CH + CH - 1).copied().unwrap_or(N::ZERO);
        let all = |_| Some(());
        for_each_pixel(
            f,
            tile,
            z,
            cls.region,
            CH,
            accum,
            sat,
            all,
            |acc, b, (), sat| {
                let idx = b.idx(&cls.region);
                if idx.iter().all(|&k| alpha(k) == N::ZERO) {
                    return; // transparent: nothing to add
                }
                let mut sample = [N::ZERO; CH];
                for (c, s) in sample.iter_mut().enumerate() {
                    *s = b.lerp::<CH>(d, &idx, c, sat);
                }
                over(acc, &sample, sat);
            },
        );
    }
    if f.plan.colour() {
        go::<N, 4>(f, tile, z, cls, accum, sat)
    } else {
        go::<N, 1>(f, tile, z, cls, accum, sat)
    }
}

/// Where a plane is: its index in drawing order, position, slab rule and
/// the sheet region the tile reads.
#[derive(Clone, Copy)]
struct Plane<N> {
    p: usize,
    z: f64,
    slab: Slab<N>,
    need: Region,
}

/// `Classify::Pixel`: interpolate density (and gradient), classify, shade
/// and composite per pixel — one sample per slab, or the pre-integrated
/// segment from the previous plane.
fn composite_densities<N: Num>(
    f: &Frame<N>,
    tile: Rect,
    at: Plane<N>,
    cur: &Sheet<N>,
    grad: Option<&Sheet<N>>,
    accum: &mut [N],
    sat: &mut u32,
) {
    #[inline(never)]
    fn go<N: Num, const CH: usize>(
        f: &Frame<N>,
        tile: Rect,
        at: Plane<N>,
        cur: &Sheet<N>,
        grad: Option<&Sheet<N>>,
        accum: &mut [N],
        sat: &mut u32,
    ) {
        let d = cur.data;
        let (lo, hi) = f.lut.visible();
        let (cr, cw) = (cur.region, cur.region.width());
        let gradient = |b: &Bilinear<N>, sat: &mut u32| {
            grad.map(|g| {
                let gi = b.idx(&g.region);
                let mut v = [N::ZERO; 3];
                for (c, o) in v.iter_mut().enumerate() {
                    *o = b.lerp::<3>(g.data, &gi, c, sat);
                }
                v
            })
        };
        let stride = f.plan.accum_stride();
        // Gradients cover `need`, the densities a larger region: the walker
        // keeps to the smaller one.
        let region = at.need;
        if let Some(seg) = &f.segments {
            let plan = f.plan;
            let (here, before) = (
                N::from_f64(at.p as f64, sat),
                N::from_f64(at.p as f64 - 1.0, sat),
            );
            // Sheet-coordinate step to the next plane in drawing order, and
            // the sheet's extent, to clip segments that cross a side face.
            let dz = if plan.reverse {
                -plan.plane_step
            } else {
                plan.plane_step
            };
            let step = [plan.warp[0].dz * dz, plan.warp[1].dz * dz].map(|v| v as f32);
            let size = [(plan.sheet[0] - 1) as f32, (plan.sheet[1] - 1) as f32];
            let len = plan.slab_len();
            let (first, last) = (at.p == 0, at.p + 1 == plan.planes);
            let all = |_| Some(());
            for_each_pixel(
                f,
                tile,
                at.z,
                region,
                stride,
                accum,
                sat,
                all,
                |acc, b, (), sat| {
                    let dens = b.lerp::<1>(d, &b.idx(&cr), 0, sat);
                    let (front, seen) = (acc[CH], acc[CH + 1]);
                    // Every visited pixel records its density for the next segment.
                    acc[CH] = dens;
                    acc[CH + 1] = here;
                    let g = gradient(b, sat);
                    if seen == before {
                        if !((front <= lo && dens <= lo) || (front >= hi && dens >= hi)) {
                            let mut v: [N; CH] = seg.lookup(front, dens, sat);
                            if let (Some(light), Some(g)) = (&f.light, g) {
                                let a = v[CH - 1];
                                light.apply_premultiplied(&mut v[..3], a, g, sat);
                            }
                            over(&mut acc[..CH], &v, sat);
                        }
                    } else if !first {
                        // Entered through a side face since the previous plane.
                        let t = inside_fraction(b.uv, [-step[0], -step[1]], size);
                        partial(f, &mut acc[..CH], dens, g, t as f64 * len, sat);
                    }
                    if !last {
                        // Leaves through a side face before the next plane?
                        let t = inside_fraction(b.uv, step, size);
                        if t < 1.0 {
                            partial(f, &mut acc[..CH], dens, g, t as f64 * len, sat);
                        }
                    }
                },
            );
            return;
        }
        // Bilinear values lie between the corners: when all four are on one
        // side of the visible density range the pixel sees nothing.
        let corners = |[i, j, i1, j1]: [i64; 4]| {
            let at = |m: i64, n: i64| {
                d.get((m - cr.m0) as usize + (n - cr.n0) as usize * cw)
                    .copied()
            };
            let c = [at(i, j)?, at(i1, j)?, at(i, j1)?, at(i1, j1)?];
            let dmin = c[0].min(c[1]).min(c[2].min(c[3]));
            let dmax = c[0].max(c[1]).max(c[2].max(c[3]));
            (!(dmax <= lo || dmin >= hi)).then_some(c)
        };
        for_each_pixel(
            f,
            tile,
            at.z,
            region,
            stride,
            accum,
            sat,
            corners,
            |acc, b, c, sat| {
                let dens = b.mix(c, sat);
                let sample = at.slab.classify::<CH>(f, dens, |sat| gradient(b, sat), sat);
                // Compositing zero changes nothing (exactly, in every type).
                if sample.iter().any(|&v| v != N::ZERO) {
                    over(acc, &sample, sat);
                }
            },
        );
    }
    if f.plan.colour() {
        go::<N, 4>(f, tile, at, cur, grad, accum, sat)
    } else {
        go::<N, 1>(f, tile, at, cur, grad, accum, sat)
    }
}

/// The fraction of the segment from sheet point `uv` (inside `[0, size]`)
/// to `uv + step` that stays inside the sheet.
fn inside_fraction(uv: (f32, f32), step: [f32; 2], size: [f32; 2]) -> f32 {
    let mut t = 1.0f32;
    for (x, (dx, s)) in [uv.0, uv.1].into_iter().zip(step.into_iter().zip(size)) {
        let end = x + dx;
        if end < 0.0 {
            t = t.min(x / (x - end));
        } else if end > s {
            t = t.min((s - x) / (end - x));
        }
    }
    t.clamp(0.0, 1.0)
}

/// Composites `len` world units of constant density `d` (a segment clipped
/// by a side face of the box).
fn partial<N: Num>(f: &Frame<N>, acc: &mut [N], d: N, g: Option<[N; 3]>, len: f64, sat: &mut u32) {
    if len <= 0.0 {
        return;
    }
    let (mut rgb, tau) = f.lut.colour_tau(d, sat);
    let a = N::ONE.sub(tau.mul(N::from_f64(len, sat), sat).exp_neg(), sat);
    if a <= N::ZERO {
        return;
    }
    if acc.len() == 1 {
        over(acc, &[a], sat);
        return;
    }
    if let (Some(light), Some(g)) = (&f.light, g) {
        light.apply(&mut rgb, g, sat);
    }
    over(
        acc,
        &[
            rgb[0].mul(a, sat),
            rgb[1].mul(a, sat),
            rgb[2].mul(a, sat),
            a,
        ],
        sat,
    );
}

/// Columns `[x0, x1)` of the tile row whose sheet coordinates may lie in
/// `[0, su] × [0, sv]`: a conservative interval, in single precision (a
/// row's bounds cost a few FPU operations, not soft-float divisions); the
/// exact test is per pixel. Its slack: two pixels, and the f32 rounding of
/// the pixel's coordinate `a + px d` and of the bounds themselves, each a
/// few units of 2^-24 of the magnitudes involved (1e-6 is eight of them).
fn row_span(au: f32, ux: f32, su: f32, av: f32, vx: f32, sv: f32, tile: Rect) -> (u32, u32) {
    let (mut lo, mut hi) = (tile.x as f32, (tile.x + tile.w) as f32);
    let far = hi;
    for (a, d, s) in [(au, ux, su), (av, vx, sv)] {
        let ad = libm::fabsf(d);
        // Nearly constant along the row (or NaN): no bound from this axis.
        if !(ad >= 1e-2) {
            continue;
        }
        let (t0, t1) = (-a / d, (s - a) / d);
        let (t0, t1) = if t0 < t1 { (t0, t1) } else { (t1, t0) };
        let slack = 2.0 + (libm::fabsf(a) + s + far * ad) * 1e-6 / ad;
        lo = lo.max(libm::floorf(t0 - slack));
        hi = hi.min(libm::ceilf(t1 + slack) + 1.0);
    }
    if !(hi > lo) {
        return (tile.x, tile.x);
    }
    (lo as u32, hi as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pixel the exact test accepts lies in the row's span, whatever
    /// the magnitudes (up to the largest sheet) and directions.
    #[test]
    fn row_spans_hold_every_pixel_inside() {
        let mut bits = crate::testing::xorshift(0x9E37_79B9);
        let mut next = move || bits.next().unwrap_or(0) as f32 / u32::MAX as f32;
        for case in 0..20_000 {
            let scale = [1.0f32, 64.0, 4096.0, (1 << 20) as f32][case % 4];
            let side = (next() * scale).max(1.0);
            let tile = Rect::new((next() * 300.0) as u32, 0, 1 + (next() * 400.0) as u32, 1);
            let mut axis = || {
                let d = (next() - 0.5) * [0.05f32, 1.0, 8.0][case % 3];
                // Half the cases put the sheet's edge on a pixel of the row,
                // where rounding decides.
                let a = if case % 2 == 0 {
                    (next() - 0.5) * 3.0 * scale
                } else {
                    -libm::floorf(tile.x as f32 + next() * tile.w as f32) * d
                };
                (a, d)
            };
            let ((au, ux), (av, vx)) = (axis(), axis());
            let (x0, x1) = row_span(au, ux, side, av, vx, side, tile);
            for px in tile.x..tile.x + tile.w {
                let (u, v) = (au + px as f32 * ux, av + px as f32 * vx);
                if u >= 0.0 && u <= side && v >= 0.0 && v <= side {
                    assert!(
                        x0 <= px && px < x1,
                        "case {case}: {px} outside [{x0}, {x1})"
                    );
                }
            }
        }
    }
}
