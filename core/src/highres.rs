//! High-resolution splatting (fast, complete, intermediate) for one tile:
//! for every plane front to back, reconstruct the density sheet over the
//! region the tile reads, classify (and shade) it, then warp it bilinearly
//! into the tile and composite (Alg 5, Fig 4.5).

use crate::footprint::taps;
use crate::num::Num;
use crate::plan::{Memory, Plan, Rect, Region};
use crate::render::{over, Frame};
use crate::sheet::{reconstruct, Sheet};
use crate::stats::Stats;

/// Sheet region the plane `p` is reconstructed over: what the tile reads,
/// and with shading also what the neighbouring planes read (their z
/// gradients look here) grown by the gradient offset.
fn density_region<N: Num>(f: &Frame<N>, tile: Rect, p: usize) -> Region {
    let plan = f.plan;
    let need = |q: usize| plan.needed(tile, plan.plane_z(q));
    if f.light.is_none() {
        return need(p);
    }
    let mut r = need(p);
    if p > 0 {
        r = r.union(need(p - 1));
    }
    if p + 1 < plan.planes {
        r = r.union(need(p + 1));
    }
    r.grow(
        plan.grad_offset as i64,
        plan.sheet[0] as i64,
        plan.sheet[1] as i64,
    )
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
    let (classified, scratch) = rest.split_at_mut(mem.classified);
    let scratch = &mut scratch[..mem.scratch];
    let ring = if f.light.is_some() { 3 } else { 1 };
    let slot_len = mem.sheets / ring;
    let mut sat = 0u32;
    let mut slots = Slots {
        sheets,
        regions: [Region {
            m0: 0,
            m1: -1,
            n0: 0,
            n1: -1,
        }; 3],
        ring,
        slot_len,
    };
    for p in 0..plan.planes {
        if ring == 1 {
            slots.build(f, tile, p, scratch, stats, &mut sat);
        } else {
            if p == 0 {
                slots.build(f, tile, 0, scratch, stats, &mut sat);
            }
            if p + 1 < plan.planes {
                slots.build(f, tile, p + 1, scratch, stats, &mut sat);
            }
        }
        let z = plan.plane_z(p);
        let need = plan.needed(tile, z);
        if need.is_empty() {
            continue;
        }
        let sheet_at = |q: usize| slots.get(q);
        let nbr = if ring == 3 {
            let prev = (p > 0).then(|| (sheet_at(p - 1), plan.plane_z(p - 1)));
            let next = (p + 1 < plan.planes).then(|| (sheet_at(p + 1), plan.plane_z(p + 1)));
            Some((prev, next))
        } else {
            None
        };
        classify(f, z, need, sheet_at(p), nbr, classified, &mut sat);
        let cls = Sheet {
            data: classified,
            region: need,
        };
        composite(f, tile, z, &cls, accum, &mut sat);
    }
    stats.saturations += sat as u64;
}

/// The density sheets: one slot, or a ring of three (previous, current,
/// next plane) for z-gradients.
struct Slots<'s, N> {
    sheets: &'s mut [N],
    regions: [Region; 3],
    ring: usize,
    slot_len: usize,
}

impl<N: Num> Slots<'_, N> {
    /// Reconstructs plane `q` into its slot.
    fn build(
        &mut self,
        f: &Frame<N>,
        tile: Rect,
        q: usize,
        scratch: &mut [N],
        stats: &mut Stats,
        sat: &mut u32,
    ) {
        let plan = f.plan;
        let slot = q % self.ring;
        let region = density_region(f, tile, q);
        let t = taps::<N>(plan, plan.plane_z(q), sat);
        let out = &mut self.sheets[slot * self.slot_len..][..self.slot_len];
        reconstruct(plan, &f.vol, f.footprint, &t, region, out, scratch, stats);
        self.regions[slot] = region;
    }

    fn get(&self, q: usize) -> Sheet<'_, N> {
        let slot = q % self.ring;
        Sheet {
            data: &self.sheets[slot * self.slot_len..][..self.slot_len],
            region: self.regions[slot],
        }
    }
}

type Neighbour<'s, N> = Option<(Sheet<'s, N>, f64)>;

/// Classifies (and shades) the sheet samples of `need` into `out`:
/// premultiplied `[r a, g a, b a, a]` per sample, or `[a]` without colour.
#[inline(never)]
fn classify<N: Num>(
    f: &Frame<N>,
    z: f64,
    need: Region,
    cur: Sheet<N>,
    nbr: Option<(Neighbour<N>, Neighbour<N>)>,
    out: &mut [N],
    sat: &mut u32,
) {
    let plan = f.plan;
    // End slabs are clipped to the box: their opacity comes from the
    // extinction and their own length, interior ones straight from the table.
    let (lo, hi) = plan.slab(z);
    let end = if (hi - lo) < plan.plane_step {
        Some(N::from_f64(
            (hi - lo) * plan.spacing[plan.axes.a] / plan.cos_theta,
            sat,
        ))
    } else {
        None
    };
    let grad = nbr.map(|n| Gradient::new(plan, z, n, sat));
    let width = need.width();
    let mut rows = out.chunks_exact_mut(width * if plan.colour() { 4 } else { 1 });
    for n in need.n0..=need.n1 {
        let Some(dst) = rows.next() else { return };
        let row = cur.row(n, need.m0, width);
        if !plan.colour() {
            for (o, &d) in dst.iter_mut().zip(row) {
                let [a, tau]: [N; 2] = f.lut.lookup(d, sat);
                *o = end.map_or(a, |len| opacity(tau, len, sat));
            }
        } else if f.lut.premultiplied() {
            for (o, &d) in dst.chunks_exact_mut(4).zip(row) {
                if let Some(len) = end {
                    // Rescale the premultiplied colour to the clipped opacity.
                    let v: [N; 5] = f.lut.lookup(d, sat);
                    let a = opacity(v[4], len, sat);
                    let scale = if v[3] > N::ZERO {
                        a.div(v[3], sat)
                    } else {
                        N::ZERO
                    };
                    o.copy_from_slice(&[
                        v[0].mul(scale, sat),
                        v[1].mul(scale, sat),
                        v[2].mul(scale, sat),
                        a,
                    ]);
                } else {
                    let v: [N; 4] = f.lut.lookup(d, sat);
                    o.copy_from_slice(&v);
                }
            }
        } else {
            for (i, (o, &d)) in dst.chunks_exact_mut(4).zip(row).enumerate() {
                let v: [N; 5] = f.lut.lookup(d, sat);
                let a = end.map_or(v[3], |len| opacity(v[4], len, sat));
                let mut rgb = [v[0], v[1], v[2]];
                if let (Some(light), Some(g)) = (&f.light, &grad) {
                    light.apply(&mut rgb, g.at(&cur, need.m0 + i as i64, n, d, sat), sat);
                }
                o.copy_from_slice(&[
                    rgb[0].mul(a, sat),
                    rgb[1].mul(a, sat),
                    rgb[2].mul(a, sat),
                    a,
                ]);
            }
        }
    }
}

/// `1 - exp(-tau len)`.
#[inline(always)]
fn opacity<N: Num>(tau: N, len: N, sat: &mut u32) -> N {
    N::ONE.sub(tau.mul(len, sat).exp_neg(), sat)
}

/// Central differences on the sheets: in-plane with the plan's offset, and
/// across the neighbouring planes (one-sided at the first and last).
struct Gradient<'s, N> {
    axes: [usize; 3],
    offset: i64,
    size: [i64; 2],
    inv_in_plane: [N; 2],
    spacing_k: [f64; 2],
    prev: Option<Sheet<'s, N>>,
    next: Option<Sheet<'s, N>>,
    inv_z: N,
}

impl<'s, N: Num> Gradient<'s, N> {
    fn new(
        plan: &Plan,
        z: f64,
        (prev, next): (Neighbour<'s, N>, Neighbour<'s, N>),
        sat: &mut u32,
    ) -> Self {
        let ax = plan.axes;
        let off = plan.grad_offset as i64;
        let spacing_k = [
            plan.spacing[ax.b] / plan.k as f64,
            plan.spacing[ax.c] / plan.k as f64,
        ];
        let zp = prev.map_or(z, |p| p.1);
        let zn = next.map_or(z, |n| n.1);
        let dz = (zn - zp) * plan.spacing[ax.a];
        Gradient {
            axes: [ax.b, ax.c, ax.a],
            offset: off,
            size: [plan.sheet[0] as i64, plan.sheet[1] as i64],
            inv_in_plane: spacing_k.map(|s| N::from_f64(1.0 / (2.0 * off as f64 * s), sat)),
            spacing_k,
            prev: prev.map(|p| p.0),
            next: next.map(|n| n.0),
            inv_z: N::from_f64(if dz != 0.0 { 1.0 / dz } else { 0.0 }, sat),
        }
    }

    fn at(&self, cur: &Sheet<N>, m: i64, n: i64, d: N, sat: &mut u32) -> [N; 3] {
        let mut g = [N::ZERO; 3];
        for (axis, (pos, size)) in [(m, self.size[0]), (n, self.size[1])]
            .into_iter()
            .enumerate()
        {
            let lo = (pos - self.offset).max(0);
            let hi = (pos + self.offset).min(size - 1);
            let (a, b) = if axis == 0 {
                (cur.get(lo, n), cur.get(hi, n))
            } else {
                (cur.get(m, lo), cur.get(m, hi))
            };
            let inv = if hi - lo == 2 * self.offset {
                self.inv_in_plane[axis]
            } else if hi > lo {
                N::from_f64(1.0 / ((hi - lo) as f64 * self.spacing_k[axis]), sat)
            } else {
                N::ZERO
            };
            g[self.axes[axis]] = b.sub(a, sat).mul(inv, sat);
        }
        let p = self.prev.map_or(d, |s| s.get(m, n));
        let q = self.next.map_or(d, |s| s.get(m, n));
        g[self.axes[2]] = q.sub(p, sat).mul(self.inv_z, sat);
        g
    }
}

/// Warps the classified sheet into the tile (bilinear) and composites it.
fn composite<N: Num>(
    f: &Frame<N>,
    tile: Rect,
    z: f64,
    cls: &Sheet<N>,
    accum: &mut [N],
    sat: &mut u32,
) {
    if f.plan.colour() {
        composite_ch::<N, 4>(f, tile, z, cls, accum, sat)
    } else {
        composite_ch::<N, 1>(f, tile, z, cls, accum, sat)
    }
}

#[inline(never)]
fn composite_ch<N: Num, const CH: usize>(
    f: &Frame<N>,
    tile: Rect,
    z: f64,
    cls: &Sheet<N>,
    accum: &mut [N],
    sat: &mut u32,
) {
    let plan = f.plan;
    let [wu, wv] = plan.warp;
    let ub = (wu.base + z * wu.dz) as f32;
    let vb = (wv.base + z * wv.dz) as f32;
    let (ux, uy, vx, vy) = (wu.dx as f32, wu.dy as f32, wv.dx as f32, wv.dy as f32);
    let (sw, sh) = ((plan.sheet[0] - 1) as f32, (plan.sheet[1] - 1) as f32);
    let (last_m, last_n) = (plan.sheet[0] as i64 - 1, plan.sheet[1] as i64 - 1);
    let early = f.early();
    let r = cls.region;
    let rw = r.width();
    let d = cls.data;
    let a = CH - 1;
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
            let acc_i = (row0 + (px - tile.x) as usize) * CH;
            let Some(acc) = accum.get_mut(acc_i..acc_i + CH) else {
                continue;
            };
            if let Some(e) = early {
                if acc[a] < e {
                    continue;
                }
            }
            let (i, j) = (u as i64, v as i64);
            let (fx, fy) = (u - i as f32, v - j as f32);
            let i1 = (i + 1).min(last_m);
            let j1 = (j + 1).min(last_n);
            if i < r.m0 || i1 > r.m1 || j < r.n0 || j1 > r.n1 {
                continue; // unreachable with the plan's margins
            }
            let at = |m: i64, n: i64| ((m - r.m0) as usize + (n - r.n0) as usize * rw) * CH;
            let (Some(c00), Some(c10), Some(c01), Some(c11)) = (
                d.get(at(i, j)..at(i, j) + CH),
                d.get(at(i1, j)..at(i1, j) + CH),
                d.get(at(i, j1)..at(i, j1) + CH),
                d.get(at(i1, j1)..at(i1, j1) + CH),
            ) else {
                continue;
            };
            if c00[a] == N::ZERO && c10[a] == N::ZERO && c01[a] == N::ZERO && c11[a] == N::ZERO {
                continue;
            }
            let (fx, fy) = (N::from_f32(fx, sat), N::from_f32(fy, sat));
            let mut sample = [N::ZERO; CH];
            for c in 0..CH {
                let top = c00[c].mul_add(c10[c].sub(c00[c], sat), fx, sat);
                let bot = c01[c].mul_add(c11[c].sub(c01[c], sat), fx, sat);
                sample[c] = top.mul_add(bot.sub(top, sat), fy, sat);
            }
            over(acc, &sample, sat);
        }
    }
}

/// Columns `[x0, x1)` of the tile row whose sheet coordinates may lie in
/// `[0, su] × [0, sv]`: a conservative interval (two pixels and the f32
/// rounding of the coordinates of slack); the exact test is per pixel.
fn row_span(au: f32, ux: f32, su: f32, av: f32, vx: f32, sv: f32, tile: Rect) -> (u32, u32) {
    let (mut lo, mut hi) = (tile.x as f64, (tile.x + tile.w) as f64);
    for (a, d, s) in [
        (au as f64, ux as f64, su as f64),
        (av as f64, vx as f64, sv as f64),
    ] {
        if libm::fabs(d) < 1e-2 {
            continue;
        }
        let (t0, t1) = (-a / d, (s - a) / d);
        let (t0, t1) = if t0 < t1 { (t0, t1) } else { (t1, t0) };
        let slack = 2.0 + 0.1 / libm::fabs(d);
        lo = lo.max(libm::floor(t0 - slack));
        hi = hi.min(libm::ceil(t1 + slack) + 1.0);
    }
    if hi <= lo {
        return (tile.x, tile.x);
    }
    (lo as u32, hi as u32)
}
