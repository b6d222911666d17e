//! The per-pixel stage of the high-resolution methods: a plane's sheet is
//! warped into the tile, classified and shaded (per pixel, or per sheet
//! sample in the thesis's order) and composited front to back.

use crate::classify::Opacity;
use crate::composite::over;
use crate::composite::walker::{inside_fraction, span_axis, walk, Bilinear, Cut, Prev};
use crate::frame::Frame;
use crate::num::Num;
use crate::plan::{Plan, Region, Tile};
use crate::reconstruct::sheet::Sheet;
use crate::reconstruct::spans::{Kept, Spans};
use crate::shade::gradient::Gradient;

/// How plane `z`'s slab turns extinction into opacity: interior slabs take
/// the table's precomputed opacity, the first and last are clipped to the
/// box and use their own length.
pub(super) fn slab_opacity<N: Num>(plan: &Plan, z: f64, sat: &mut u32) -> Opacity<N> {
    let (lo, hi) = plan.slab(z);
    // (With a stride the last slab may be longer than the others, too.)
    let longer = plan.stride() > 1 && (hi - lo) > plan.plane_step;
    if (hi - lo) < plan.plane_step || longer {
        Opacity::Length(N::from_f64(
            (hi - lo) * plan.spacing[plan.axes.a] / plan.cos_theta,
            sat,
        ))
    } else {
        Opacity::Slab
    }
}

/// The thesis's order: classifies (and shades) the sheet samples of `need`
/// into `out` (premultiplied `[r a, g a, b a, a]`, or `[a]`).
#[inline(never)]
pub(super) fn classify_sheet<N: Num>(
    f: &Frame<N>,
    t: &mut Tile,
    at: Plane<N>,
    cur: Sheet<N>,
    grad: Option<&Gradient<N>>,
    out: &mut [N],
) {
    let (slab, need, sat) = (at.slab, at.need, &mut t.sat);
    let width = need.width();
    let colour = f.plan.colour();
    let mut rows = out.chunks_exact_mut(width * if colour { 4 } else { 1 });
    for n in need.n0..=need.n1 {
        let Some(dst) = rows.next() else { return };
        let row = cur.row(n, need.m0, width);
        if colour {
            for (i, (o, &d)) in dst.chunks_exact_mut(4).zip(row).enumerate() {
                let g = |sat: &mut u32| grad.map(|g| g.at(need.m0 + i as i64, n, sat));
                o.copy_from_slice(&f.classify.sample::<4>(d, slab, g, sat));
            }
        } else {
            for (o, &d) in dst.iter_mut().zip(row) {
                *o = f.classify.sample::<1>(d, slab, |_| None, sat)[0];
            }
        }
    }
}

/// `Classify::Sheet`: interpolate the classified sheet and composite.
pub(super) fn composite_classified<N: Num>(
    f: &Frame<N>,
    t: &mut Tile,
    at: Plane<N>,
    cls: &Sheet<N>,
    accum: &mut [N],
) {
    fn go<N: Num, const CH: usize>(t: &mut Tile, z: f64, cls: &Sheet<N>, accum: &mut [N]) {
        let d = cls.data;
        let alpha = |k: usize| d.get(k * CH + CH - 1).copied().unwrap_or(N::ZERO);
        let all = |_, _: &[N]| Some(());
        walk(
            t,
            z,
            (cls.region, Cut::default()),
            (accum, CH, &mut []),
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
        go::<N, 4>(t, at.z, cls, accum)
    } else {
        go::<N, 1>(t, at.z, cls, accum)
    }
}

/// Where a plane is: its index in drawing order, position, slab rule and
/// the sheet region the tile reads.
#[derive(Clone, Copy)]
pub(super) struct Plane<N> {
    pub p: usize,
    pub z: f64,
    pub slab: Opacity<N>,
    pub need: Region,
}

/// `Classify::Pixel`: interpolate density (and gradient), classify, shade
/// and composite per pixel — one sample per slab, or the pre-integrated
/// segment from the previous plane.
///
/// `behind` is the plane before, when segments skip what cannot show: a
/// point passed over there had a density at or below the visible range,
/// read back when its segment may show. The spans of a segment plane are
/// kept in `cells` for the plane after ([`Kept`]).
pub(super) fn composite_densities<N: Num>(
    f: &Frame<N>,
    t: &mut Tile,
    at: Plane<N>,
    (cur, behind): (&Sheet<N>, Option<&Behind<N>>),
    grad: Option<&Sheet<N>>,
    (accum, cells, layer, done): (&mut [N], &mut [i32], &mut [u64], &mut [u64]),
) -> Option<Kept> {
    #[inline(never)]
    fn go<N: Num, const CH: usize>(
        f: &Frame<N>,
        t: &mut Tile,
        at: Plane<N>,
        (cur, behind): (&Sheet<N>, Option<&Behind<N>>),
        grad: Option<&Sheet<N>>,
        (accum, cells, layer, done): (&mut [N], &mut [i32], &mut [u64], &mut [u64]),
    ) -> Option<Kept> {
        let (lo, hi) = f.classify.lut.visible();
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
                N::from_f64(at.p as f64, &mut t.sat),
                N::from_f64(at.p as f64 - 1.0, &mut t.sat),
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
            // With skipping, a point is passed over when its segment cannot
            // show: its density at or below the visible range, and so its
            // front (what it recorded, or passed over below since: see
            // below). A density there composites nothing entering or
            // leaving either.
            // (None without `skip-empty`, said where the compiler sees it.)
            let behind = behind.filter(|_| cfg!(feature = "skip-empty"));
            let skip = behind.is_some();
            // Rows are cut to the cells that may show here or showed at the
            // plane before.
            let spans = behind.and_then(|_| cur.spans(lo, region, span_axis(t), cells));
            let cut = Cut {
                spans: spans.as_ref(),
                before: behind.map(|b| (b.spans.as_ref(), &b.prev)),
            };
            // Inside a layer above the visible range (white matter under a
            // grey-matter band) a point is passed over too, without its
            // corners read, where they all lie in [hi, 2 hi] (`Above`): its
            // bilinear density is then at least hi in every type (the
            // corners' differences are exact, and each rounded step stays
            // between its ends), and so was its front — a point keeps the
            // density it last recorded, and where it was passed over since,
            // its density at the plane before lay on the same side of the
            // visible range (passed over below only from below, above only
            // from above; a point that never recorded one holds zero, and
            // came from below or from outside): the side is all a skip
            // needs, and the plane after reads the front back (`passed`).
            // Not on bare metal: flash is its budget, and its scenes have no
            // such layers.
            #[cfg(target_os = "none")]
            let (marks, above) = (false, None::<crate::reconstruct::above::Above>);
            #[cfg(target_os = "none")]
            let _ = layer;
            #[cfg(not(target_os = "none"))]
            let (marks, above) = {
                let hi2 = hi.add(hi, &mut 0);
                // (hi < 2 hi: hi is finite and positive.)
                let marks = skip && lo < hi && hi < hi2;
                // Marking costs a few instructions a sample, passing a point
                // over saves some 80: marked when the plane before found
                // more than one point in 16 of the region's samples inside
                // (a guess at this plane's; the bytes are the same anyway).
                let samples = region.width().saturating_mul(region.height());
                let worth = (t.above as usize).saturating_mul(16) > samples;
                let above = (marks && worth)
                    .then(|| cur.above((hi, hi2), region, layer))
                    .flatten();
                (marks, above)
            };
            let inside = core::cell::Cell::new(0u32);
            walk(
                t,
                at.z,
                (region, cut),
                (accum, stride, done),
                {
                    let (read, inside) = (corners(cur), &inside);
                    move |cell: [i32; 4], acc: &[N]| {
                        if let Some(a) = &above {
                            let front_above = acc.get(CH).is_some_and(|&f| f >= hi);
                            if front_above && a.holds((cell[0], cell[1])) {
                                inside.set(inside.get().wrapping_add(1));
                                return None;
                            }
                        }
                        read(cell)
                    }
                },
                |acc, b, c, sat| {
                    let dens = b.mix(c, sat);
                    let (front, seen) = (acc[CH], acc[CH + 1]);
                    let recorded = seen == before;
                    if skip && dens <= lo && front <= lo {
                        return;
                    }
                    // Inside a layer above the visible range (white matter
                    // under a grey-matter band): the segment composites
                    // nothing, and the point only records its density —
                    // the common case, kept short.
                    if recorded && front >= hi && dens >= hi {
                        if marks {
                            inside.set(inside.get().wrapping_add(1));
                        }
                        (acc[CH], acc[CH + 1]) = (dens, here);
                        return;
                    }
                    let front = if recorded {
                        Some(front)
                    } else {
                        behind.and_then(|h| passed(&h.sheet, &h.prev, b.pt, sat))
                    };
                    // Every visited pixel records its density for the next segment.
                    acc[CH] = dens;
                    acc[CH + 1] = here;
                    let g = gradient(b, sat);
                    // A density outside the visible range composites nothing
                    // over part of a segment either.
                    let clear = dens <= lo || dens >= hi;
                    if let Some(front) = front {
                        if !((front <= lo && dens <= lo) || (front >= hi && dens >= hi)) {
                            let mut v: [N; CH] = seg.lookup(front, dens, sat);
                            if CH == 4 {
                                let a = v[CH - 1];
                                f.classify.shade_premultiplied(&mut v[..3], a, g, sat);
                            }
                            over(&mut acc[..CH], &v, sat);
                        }
                    } else if !first && !clear {
                        // Entered through a side face since the previous plane.
                        let inside = inside_fraction(b.uv, [-step[0], -step[1]], size);
                        partial::<N, CH>(f, &mut acc[..CH], dens, g, inside as f64 * len, sat);
                    }
                    if !last && !clear {
                        // Leaves through a side face before the next plane?
                        let inside = inside_fraction(b.uv, step, size);
                        if inside < 1.0 {
                            partial::<N, CH>(f, &mut acc[..CH], dens, g, inside as f64 * len, sat);
                        }
                    }
                },
            );
            if marks {
                t.above = inside.get();
            }
            return spans.map(|s| s.keep());
        }
        // Bilinear values lie between the corners: when all four are on one
        // side of the visible density range the pixel sees nothing.
        let values = corners(cur);
        let corners = |cell: [i32; 4], _: &[N]| {
            let c = values(cell)?;
            let dmin = c[0].min(c[1]).min(c[2].min(c[3]));
            let dmax = c[0].max(c[1]).max(c[2].max(c[3]));
            (!(dmax <= lo || dmin >= hi)).then_some(c)
        };
        // Cells at the ends of rows whose corners all lie below the range
        // are cut from the walk (with empty-space skipping on).
        let skip = cfg!(feature = "skip-empty") && f.occupancy().is_some();
        let spans = skip
            .then(|| cur.spans(lo, region, span_axis(t), cells))
            .flatten();
        walk(
            t,
            at.z,
            (
                region,
                Cut {
                    spans: spans.as_ref(),
                    before: None,
                },
            ),
            (accum, stride, done),
            corners,
            |acc, b, c, sat| {
                let dens = b.mix(c, sat);
                let sample = f
                    .classify
                    .sample::<CH>(dens, at.slab, |sat| gradient(b, sat), sat);
                // Compositing zero changes nothing (exactly, in every type).
                // On an out-of-order core the unpredictable test cost more
                // than the multiply-adds it saves (MNI head: 3-11 % of the
                // frame); on an in-order microcontroller the reverse
                // (scene (a): 2.7 M instructions of 68).
                let skip = cfg!(target_os = "none") && sample.iter().all(|&v| v == N::ZERO);
                if !skip {
                    over(acc, &sample, sat);
                }
            },
        );
        None
    }
    if f.plan.colour() {
        go::<N, 4>(f, t, at, (cur, behind), grad, (accum, cells, layer, done))
    } else {
        go::<N, 1>(f, t, at, (cur, behind), grad, (accum, cells, layer, done))
    }
}

/// The plane before, for pre-integrated segments that skip what cannot
/// show: its sheet, how its walk saw the points, and its spans.
pub(super) struct Behind<'a, N> {
    pub sheet: Sheet<'a, N>,
    pub prev: Prev,
    pub spans: Option<Spans<'a>>,
}

/// The density point `pt` had at the plane before, when that plane's walk
/// passed over it (`None`: it was outside, and enters through a side face
/// now). Its cell lies in the sheet there whenever its segment may show
/// (the plane's region covers what the bricks may show at the next plane,
/// grown by the points' move); a cell outside is answered as outside.
#[inline(never)]
fn passed<N: Num>(sheet: &Sheet<N>, prev: &Prev, pt: (i32, i32), sat: &mut u32) -> Option<N> {
    let b = prev.footprint::<N>(pt)?;
    let cell = [b.lo.0, b.lo.1, b.hi.0, b.hi.1];
    if !sheet.region.contains_cell(cell.map(i64::from)) {
        return None;
    }
    Some(b.mix(corners(sheet)(cell)?, sat))
}

/// The sheet's densities at a cell's corners `[i, j, i1, j1]` (none past
/// its region).
#[inline(always)]
fn corners<'s, N: Num>(cur: &Sheet<'s, N>) -> impl Fn([i32; 4]) -> Option<[N; 4]> + 's {
    let (d, cr) = (cur.data, cur.region);
    let cw = cr.width();
    // Where cell (0, 0) would start: the cell's offset is then one
    // multiply-add of its corner.
    let origin = (cr.m0 as usize).wrapping_add((cr.n0 as usize).wrapping_mul(cw));
    move |[i, j, i1, j1]| {
        // One index and two steps (the upper corner is the lower one's
        // neighbour, or itself at the sheet's last sample): the two rows'
        // pairs `..= dx` from the lower corner and `dy` after it, whose
        // first and last samples are the corners — four bounds tests.
        // (The callers' cells lie in the region; wrapping arithmetic
        // keeps one that did not from panicking.)
        let at = (i as usize)
            .wrapping_add((j as usize).wrapping_mul(cw))
            .wrapping_sub(origin);
        let (dx, dy) = ((i1 - i) as usize, ((j1 - j) as usize).wrapping_mul(cw));
        let lower = d.get(at..)?;
        let (l, u) = (lower.get(..=dx)?, lower.get(dy..)?.get(..=dx)?);
        Some([*l.first()?, *l.last()?, *u.first()?, *u.last()?])
    }
}

/// A maximum (`max`) or minimum intensity projection's plane: each pixel
/// keeps the extreme of its interpolated densities (exact in every type:
/// tiles and threads cannot change it). Every pixel whose ray crosses the
/// plane inside the box is visited — a projection sees densities whatever
/// their opacity.
pub(super) fn project<N: Num>(
    t: &mut Tile,
    (z, need): (f64, Region),
    cur: &Sheet<N>,
    max: bool,
    accum: &mut [N],
) {
    let plan = t.plan;
    let stride = plan.accum_stride();
    // The box's cross-section in sheet coordinates: a sheet reaches a
    // kernel's radius beyond it, where the medium has ended.
    let size = [(plan.sheet[0] - 1) as f32, (plan.sheet[1] - 1) as f32];
    walk(
        t,
        z,
        (need, Cut::default()),
        (accum, stride, &mut []),
        {
            let read = corners(cur);
            move |cell, _: &[N]| read(cell)
        },
        |acc, b, c, sat| {
            if !(0.0..=size[0]).contains(&b.uv.0) || !(0.0..=size[1]).contains(&b.uv.1) {
                return;
            }
            let dens = b.mix(c, sat);
            acc[0] = if max {
                acc[0].max(dens)
            } else {
                acc[0].min(dens)
            };
        },
    );
}

/// Composites `len` world units of constant density `d` (a segment clipped
/// by a side face of the box).
fn partial<N: Num, const CH: usize>(
    f: &Frame<N>,
    acc: &mut [N],
    d: N,
    g: Option<[N; 3]>,
    len: f64,
    sat: &mut u32,
) {
    if len <= 0.0 {
        return;
    }
    let len = Opacity::Length(N::from_f64(len, sat));
    let sample = f.classify.sample::<CH>(d, len, |_| g, sat);
    if sample[CH - 1] > N::ZERO {
        over(acc, &sample, sat);
    }
}
