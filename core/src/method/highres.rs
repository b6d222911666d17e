//! High-resolution splatting (fast, complete, intermediate, wavelet) for one
//! tile, the pipeline's plane loop:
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

use super::pixels::{
    classify_sheet, composite_classified, composite_densities, project, slab_opacity, Behind, Plane,
};
use crate::composite::finished;
use crate::composite::walker::Prev;
use crate::error::Error;
use crate::frame::{Frame, Source};
use crate::num::Num;
use crate::plan::{checked_mul, Live, Memory, Plan, Rect, Region, Tile, MAX_GRAD_REACH};
use crate::reconstruct::footprint::{taps, z_table_len};
use crate::reconstruct::occupancy::{Occupancy, Query};
use crate::reconstruct::pyramid::Coded;
use crate::reconstruct::sheet::{combines_straight, overwrites, reconstruct, Sheet, SheetMut};
use crate::reconstruct::{above, spans};
use crate::reconstruct::{octree, synthesis};
use crate::scene::{Classify, Method, Splat};
use crate::shade::gradient::Gradient;
use crate::wavelet::{Levels, PHI};

/// Sheet region the plane `p` is reconstructed over: what the tile reads,
/// and with shading also what the neighbouring planes read (their z
/// gradients look here), grown by the gradient offset — past the sheet's
/// edge too, so gradients there see what the kernel sees outside the box.
fn density_region<N: Num>(needs: &mut Needs<N>, p: usize) -> Region {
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

/// What the tile's pixels read at each plane ([`Plan::needed`]), less the
/// bricks that cannot show, for a sliding window of planes: every plane's
/// region is asked for by up to `2 reach + 2` others, and computed once
/// (double precision is software arithmetic on a single-precision FPU).
struct Needs<'p, N> {
    plan: &'p Plan,
    tile: Rect,
    inter: Region,
    /// The tile's unfinished points when the planes ahead were asked for.
    live: Live,
    occupancy: Option<(Occupancy<'p>, &'p [N])>,
    /// The last question put to the bricks, and their answer.
    asked: Option<(Query, Region)>,
    /// Per plane in the window: what its points read, and of that what
    /// may show.
    regions: [(Region, Region); RING],
    planes: [usize; RING],
    /// Pre-integrated segments with a brick summary: a plane's points
    /// may show what they saw at the plane before, and read what they
    /// pass at the plane after — its region covers the bricks that may
    /// show at both, grown by their move (`None` otherwise).
    segments: Option<i64>,
    /// What may show at planes around the current one (pre-integrated
    /// segments).
    shown: [(usize, Region); 4],
}

impl<'p, N: Num> Needs<'p, N> {
    fn new(f: &Frame<'p, N>, t: &Tile) -> Self {
        Needs {
            plan: f.plan,
            tile: t.rect,
            inter: t.inter,
            live: t.live,
            occupancy: f.occupancy().map(|&o| (o, f.ztable)),
            asked: None,
            regions: [(Region::EMPTY, Region::EMPTY); RING],
            planes: [usize::MAX; RING],
            // A cell moves by the shift, and by two samples more: its
            // rounding and its upper corners.
            segments: (f.segments.is_some() && f.occupancy().is_some())
                .then(|| f.plan.plane_shift().saturating_add(2)),
            shown: [(usize::MAX, Region::EMPTY); 4],
        }
    }

    /// Plane `q`'s region.
    fn get(&mut self, q: usize) -> Region {
        self.entry(q).1
    }

    /// What plane `q`'s points read, before the bricks trim it.
    fn untrimmed_at(&mut self, q: usize) -> Region {
        self.entry(q).0
    }

    fn entry(&mut self, q: usize) -> (Region, Region) {
        let slot = q % RING;
        if self.planes[slot] != q {
            let need = self.untrimmed(q);
            // (Without `skip-empty` there are no segments' regions: said
            // where the compiler sees it, to leave their code out.)
            let region = match self.segments.filter(|_| cfg!(feature = "skip-empty")) {
                Some(grow) => {
                    let last = self.plan.planes - 1;
                    let around = (q.saturating_sub(1)..=(q + 1).min(last))
                        .fold(Region::EMPTY, |r, n| r.union(self.shown_at(n)));
                    need.intersect(around.grow(grow))
                }
                None => self.trimmed(q, need),
            };
            self.regions[slot] = (need, region);
            self.planes[slot] = q;
        }
        self.regions[slot]
    }

    /// The cells of `need` that may show at plane `q`.
    fn trimmed(&mut self, q: usize, need: Region) -> Region {
        match self.shows(q, need) {
            // A pixel reads its cell's corners: one sample more below.
            Some(shows) => need.intersect(Region {
                m0: shows.m0 - 1,
                n0: shows.n0 - 1,
                ..shows
            }),
            None => need,
        }
    }

    /// [`Needs::trimmed`] for plane `n`, kept for the planes around it.
    fn shown_at(&mut self, n: usize) -> Region {
        let slot = n % self.shown.len();
        if self.shown[slot].0 != n {
            let need = self.untrimmed(n);
            self.shown[slot] = (n, self.trimmed(n, need));
        }
        self.shown[slot].1
    }

    /// The bricks' classification and the slice weights: `None` without a
    /// summary, and always in a core built without `skip-empty` (said here,
    /// where the compiler sees it, so the bricks' code is left out).
    #[inline(always)]
    fn occupancy(&self) -> Option<&(Occupancy<'p>, &'p [N])> {
        self.occupancy
            .as_ref()
            .filter(|_| cfg!(feature = "skip-empty"))
    }

    /// What the tile's pixels (or intermediate samples) read at plane `q`
    /// inside the clip.
    fn untrimmed(&self, q: usize) -> Region {
        let z = self.plan.plane_z(q);
        let l = self.live;
        if l.is_empty() {
            return Region::EMPTY;
        }
        // Only the unfinished points read anything.
        let need = if self.plan.once() {
            let i = self.inter;
            let live = Region {
                m0: i.m0 + l.c0 as i64,
                m1: i.m0 + l.c1 as i64 - 1,
                n0: i.n0 + l.r0 as i64,
                n1: i.n0 + l.r1 as i64 - 1,
            };
            self.plan.needed_once(live, z)
        } else {
            let r = self.tile;
            let live = Rect::new(r.x + l.c0, r.y + l.r0, l.c1 - l.c0, l.r1 - l.r0);
            self.plan.needed(live, z)
        };
        self.plan.clip_region(need, z)
    }

    /// Whether no plane of `a ..= b` can need anything: none reads a brick
    /// that may show under the hull of what its points read at the first
    /// and the last (a plane's region moves monotonically with it: the
    /// rounded products are monotone in z), with every plane's own slices
    /// and weights; with segments, the planes beside them too (a region
    /// covers what shows there). False without a brick summary and when
    /// warping once.
    fn dark(&mut self, (a, b): (usize, usize)) -> bool {
        let plan = self.plan;
        if plan.once() {
            return false;
        }
        let Some(&(occ, zt)) = self.occupancy() else {
            return false;
        };
        let l = self.live;
        if l.is_empty() {
            return true;
        }
        let (a, b) = match self.segments {
            Some(_) => (a.saturating_sub(1), (b + 1).min(plan.planes - 1)),
            None => (a, b),
        };
        let r = self.tile;
        let live = Rect::new(r.x + l.c0, r.y + l.r0, l.c1 - l.c0, l.r1 - l.r0);
        let (ra, rb) = (
            plan.needed(live, plan.plane_z(a)),
            plan.needed(live, plan.plane_z(b)),
        );
        // (Both clamped to the sheet, one of them empty perhaps.)
        let hull = ra.hull(rb);
        if hull.is_empty() {
            return true;
        }
        let mut asked: Option<(Query, bool)> = None;
        (a..=b).all(|q| {
            let taps = taps::<N>(plan, zt, plan.plane_index(q), &mut 0);
            let Some(query) = occ.query(plan, &taps, hull) else {
                return true; // the plane reads no slice
            };
            match asked {
                Some((k, dark)) if k == query => dark,
                _ => {
                    let dark = occ.covered(plan, query).is_empty();
                    asked = Some((query, dark));
                    dark
                }
            }
        })
    }

    /// The samples of `need` that plane `q`'s visible bricks cover (`None`
    /// without a brick summary).
    fn shows(&mut self, q: usize, need: Region) -> Option<Region> {
        let (occ, zt) = self.occupancy()?;
        let plan = self.plan;
        // The plane's own weights, recomputed: its reconstruction counts
        // their saturations once; this bound would count them again.
        let taps = taps::<N>(plan, zt, plan.plane_index(q), &mut 0);
        let Some(query) = occ.query(plan, &taps, need) else {
            return Some(Region::EMPTY);
        };
        match self.asked {
            Some((k, r)) if k == query => Some(r),
            _ => {
                let r = occ.covered(plan, query);
                self.asked = Some((query, r));
                Some(r)
            }
        }
    }
}

/// Adds the footprint and slice-weight tables, and a tile's accumulators,
/// density sheets, classified or gradient sheet and separable scratch, for
/// tiles of at most `w × h` pixels.
pub(super) fn memory(plan: &Plan, w: u32, h: u32, m: &mut Memory) -> Result<(), Error> {
    let px = checked_mul(w as usize, h as usize)?;
    let acc_ch = if plan.colour() { 4 } else { 1 };
    m.footprint = 2 * plan.half_width + 1 + z_table_len(plan);
    let samples = if plan.once() {
        let [iw, ih] = plan.intermediate_bound(w, h);
        checked_mul(iw, ih)?
    } else {
        px
    };
    m.accum = checked_mul(samples, plan.accum_stride())?;
    let (dens, need) = plan.sheet_bounds(w, h);
    let ring = plan.ring();
    m.sheets = checked_mul(ring, checked_mul(dens[0], dens[1])?)?;
    let need_len = checked_mul(need[0], need[1])?;
    match plan.scene.classify {
        Classify::Sheet => m.classified = checked_mul(acc_ch, need_len)?,
        Classify::Pixel if plan.grad_reach > 0 => m.gradients = checked_mul(3, need_len)?,
        Classify::Pixel => {}
    }
    if let Some(sh) = &plan.pyramid {
        m.pyramid = sh.tables_len();
        if plan.scene.splat == Splat::Separable {
            m.scratch = synthesis::scratch_len(sh, sh.table[sh.fin][PHI].1, dens);
        }
    } else if plan.scene.splat == Splat::Separable && !combines_straight(plan) {
        let ni = plan.voxel_bound(dens[0]);
        let nj = plan.voxel_bound(dens[1]);
        m.scratch = checked_mul(ni, nj)?
            .checked_add(checked_mul(ni, dens[1])?)
            .ok_or(Error::TooLarge)?;
    }
    Ok(())
}

pub(crate) fn render<N: Num>(
    f: &Frame<N>,
    t: &mut Tile,
    mem: &Memory,
    (accum, rest): (&mut [N], &mut [N]),
    progress: &mut impl FnMut(u32),
) {
    let plan = f.plan;
    let (sheets, rest) = rest.split_at_mut(mem.sheets);
    let (classified, rest) = rest.split_at_mut(mem.classified);
    let (gradients, rest) = rest.split_at_mut(mem.gradients);
    let (scratch, _) = rest.split_at_mut(mem.scratch);
    let (ring, reach) = (plan.ring(), plan.grad_reach);
    let mut slots = Slots {
        sheets,
        regions: [Region::EMPTY; RING],
        ring,
        slot_len: mem.sheets / ring,
    };
    let mut needs = Needs::new(f, t);
    // The spans of a plane, and of the plane before (segments).
    let mut cells = [[0; spans::BUF_LEN]; 2];
    // The cells inside a layer above the visible range, of the plane.
    let mut layer = [0u64; above::BUF_LEN];
    // The points found finished, kept for the planes after.
    let mut done = [0u64; finished::BUF_LEN];
    let mut kept = None;
    let in_plane = (reach > 0).then(|| Gradient::in_plane_scale(plan, &mut t.sat));
    // The plane before, as its walk saw the points (segments skipping what
    // cannot show).
    let mut back = None;
    // Planes before `dark` need nothing: asked in blocks up to `tested`,
    // from the first plane and after a plane that needed nothing (planes
    // that need nothing come in runs: before and behind what shows, and
    // beside it), when unshaded (a shaded plane's sheet serves its
    // neighbours' gradients), and not on bare metal (flash is its budget).
    let (mut dark, mut tested, mut ask) = (0, 0, true);
    for p in 0..plan.planes {
        progress(1);
        if !cfg!(target_os = "none") && reach == 0 && ask && p >= tested {
            tested = (p + DARK_BLOCK).min(plan.planes);
            if needs.dark((p, tested - 1)) {
                dark = tested;
            }
        }
        if p < dark {
            // What a plane needing nothing leaves (below): an empty sheet,
            // no spans, and how its walk would have seen the points.
            slots.build(f, t, p, Region::EMPTY, scratch);
            kept = None;
            back = (p + 1 == dark && cfg!(feature = "skip-empty") && needs.segments.is_some())
                .then(|| Prev::new(t, plan.plane_z(p), needs.untrimmed_at(p)));
            continue;
        }
        // Keep planes p - reach ..= p + reach: build what is new.
        let first = if p == 0 { 0 } else { p + reach };
        for q in first..=(p + reach).min(plan.planes - 1) {
            let region = density_region(&mut needs, q);
            slots.build(f, t, q, region, scratch);
        }
        let z = plan.plane_z(p);
        let need = needs.get(p);
        ask = need.is_empty();
        let (mine, theirs) = match &mut cells {
            [a, b] if p % 2 == 0 => (a, &*b),
            [a, b] => (b, &*a),
        };
        let spans_before = kept.take().and_then(|k: spans::Kept| k.view(theirs));
        let behind = back.take().map(|prev| Behind {
            sheet: slots.get(p - 1),
            prev,
            spans: spans_before,
        });
        // (Said with the feature, where the compiler sees it: a core
        // without `skip-empty` leaves the reading back out.)
        if cfg!(feature = "skip-empty") && needs.segments.is_some() {
            back = Some(Prev::new(t, z, needs.untrimmed_at(p)));
        }
        if need.is_empty() {
            continue;
        }
        let cur = slots.get(p);
        if let Some(max) = plan.projection() {
            project(t, (z, need), &cur, max, accum);
            continue;
        }
        if plan.scene.classify == Classify::Pixel
            && f.segments.is_none()
            && !cur.may_show(f.classify.lut.visible(), need)
        {
            // Every pixel's four corners lie in `need`: none would show.
            continue;
        }
        let grad = in_plane.map(|scale| {
            let (lo, hi) = (p.saturating_sub(reach), (p + reach).min(plan.planes - 1));
            let prev = (lo < p).then(|| (slots.get(lo), plan.plane_z(lo)));
            let next = (hi > p).then(|| (slots.get(hi), plan.plane_z(hi)));
            Gradient::new(plan, z, scale, cur, [prev, next], &mut t.sat)
        });
        let slab = slab_opacity(plan, z, &mut t.sat);
        let at = Plane { p, z, slab, need };
        match plan.scene.classify {
            Classify::Sheet => {
                classify_sheet(f, t, at, cur, grad.as_ref(), classified);
                let cls = Sheet {
                    data: classified,
                    region: need,
                };
                composite_classified(f, t, at, &cls, accum);
            }
            Classify::Pixel => {
                let g = grad.as_ref().map(|g| {
                    g.fill(need, gradients, &mut t.sat);
                    Sheet {
                        data: &gradients[..],
                        region: need,
                    }
                });
                let bufs = (&mut accum[..], &mut mine[..], &mut layer[..], &mut done[..]);
                kept = composite_densities(f, t, at, (&cur, behind.as_ref()), g.as_ref(), bufs);
            }
        }
        if finish(t, accum, &mut needs) {
            // Every point has finished: the planes left change nothing.
            progress((plan.planes - 1 - p) as u32);
            return;
        }
    }
}

/// Shrinks the tile's unfinished rectangle after a plane (with early
/// termination, in a core built with `skip-empty`) and hands it to the
/// planes ahead; true when no point is left.
fn finish<N: Num>(t: &mut Tile, accum: &[N], needs: &mut Needs<N>) -> bool {
    if !cfg!(feature = "skip-empty") {
        return false;
    }
    let Some(early) = t.plan.early::<N>(&mut t.sat) else {
        return false;
    };
    let at = (accum, t.plan.accum_stride(), t.plan.transmittance_slot());
    t.live.shrink(at, early);
    needs.live = t.live;
    t.live.is_empty()
}

/// A band-pass render's window as `(lo, 1 / (hi - lo))` ([`Levels`]'s
/// `band_window`; none when it is the identity, whose sheets stay as
/// reconstructed).
fn band_map(plan: &Plan) -> Option<(f64, f64)> {
    match plan.scene.method {
        Method::Wavelet(Levels {
            band: Some(_),
            band_window: [lo, hi],
            ..
        }) if [lo, hi] != [0.0, 1.0] => {
            Some((f64::from(lo), 1.0 / (f64::from(hi) - f64::from(lo))))
        }
        _ => None,
    }
}

/// Most density sheets kept at once.
const RING: usize = 2 * MAX_GRAD_REACH + 1;

/// Planes a tile asks the bricks about at once, to pass over the planes
/// that need nothing without asking for each.
const DARK_BLOCK: usize = 8;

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
    fn build(&mut self, f: &Frame<N>, t: &mut Tile, q: usize, region: Region, scratch: &mut [N]) {
        let plan = f.plan;
        let slot = q % self.ring;
        let slot_buf = &mut self.sheets[slot * self.slot_len..][..self.slot_len];
        // Every reconstruction adds into a cleared sheet of exactly the
        // region (but one that writes every sample first). The plan sizes
        // the slot for the largest region; a shorter one is a bug upstream,
        // answered with an empty sheet, not a panic.
        let Some(data) = slot_buf.get_mut(..region.width() * region.height()) else {
            self.regions[slot] = Region::EMPTY;
            return;
        };
        self.regions[slot] = region;
        if region.is_empty() {
            return;
        }
        let taps = taps::<N>(plan, f.ztable, plan.plane_index(q), &mut t.sat);
        let written = match &f.source {
            Source::Samples(vol) => overwrites(plan, vol, (f.footprint, &taps), region),
            _ => false,
        };
        if !written {
            data.fill(N::ZERO);
        }
        let sheet = SheetMut {
            data: &mut *data,
            region,
        };
        match (&f.source, plan.pyramid.as_ref()) {
            (Source::Samples(vol), _) => reconstruct(t, vol, f.footprint, &taps, sheet, scratch),
            (Source::Wavelet { coeffs, tables }, Some(shape)) => {
                let coded = Coded {
                    shape,
                    tables,
                    coeffs,
                };
                match plan.scene.splat {
                    Splat::Separable => synthesis::reconstruct(t, &coded, &taps, sheet, scratch),
                    Splat::PerVoxel => octree::reconstruct(t, &coded, &taps, sheet),
                }
                if let Some((lo, inv)) = band_map(plan) {
                    let (lo, inv) = (N::from_f64(lo, &mut t.sat), N::from_f64(inv, &mut t.sat));
                    for v in data.iter_mut() {
                        *v = v.sub(lo, &mut t.sat).mul(inv, &mut t.sat);
                    }
                }
            }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::{Samples, Volume};
    use crate::scene::camera::Camera;
    use crate::scene::transfer::{pt, TransferFunction};
    use crate::scene::{Method, Scene, Shading, Warp};

    /// Case `case`'s view: azimuths and elevations all round, at `zoom`.
    fn camera(case: usize, zoom: f64) -> Camera {
        Camera {
            azimuth: (case * 37 % 360) as f64 - 180.0,
            elevation: (case * 23 % 170) as f64 - 85.0,
            zoom,
            pan: [0.0; 2],
            roll: 0.0,
        }
    }

    /// Every region a tile's plane loop asks for fits the buffers the plan
    /// sized: the density slots, and the classified or gradient sheet (a
    /// shorter slot would render an empty sheet, not panic — so only this
    /// bound keeps the image right).
    #[test]
    fn every_region_fits_its_buffer() {
        let tf = TransferFunction::new(&[pt(0.0, 0.0), pt(1.0, 0.5)]).unwrap();
        let samples = [0u8; 13 * 11 * 9];
        let vol = Volume::new(Samples::U8(&samples), [13, 11, 9]).unwrap();
        let mut checked = 0;
        for (case, method) in [
            Method::Fast,
            Method::Complete,
            Method::Intermediate { slices: 3 },
        ]
        .into_iter()
        .cycle()
        .take(240)
        .enumerate()
        {
            let mut s = Scene::new(method, tf.clone());
            (s.width, s.height) = (41, 37);
            s.camera = camera(case, 0.6 + (case % 7) as f64 * 0.3);
            s.sheet_res = [0, 1, 2, 3][case / 3 % 4];
            s.warp = if case % 2 == 0 {
                Warp::Once
            } else {
                Warp::PerPlane
            };
            s.shading = (case % 5 != 0).then(|| Shading {
                offset: [1.0, 2.0, 3.0][case % 3],
                ..Shading::default()
            });
            s.lut_len = 256;
            let Ok(plan) = Plan::new(&s, vol.dims(), vol.spacing()) else {
                continue;
            };
            let mut tables = [0f32; 4096];
            let Ok(frame) = Frame::new(&plan, vol, &mut tables) else {
                continue;
            };
            let (tw, th) = ([1, 5, 16, 41][case % 4], [1, 7, 37][case % 3]);
            let mem = plan.memory(tw, th).unwrap();
            let slot = mem.sheets / plan.ring();
            let need_cap = mem.classified.max(mem.gradients / 3).max(1);
            for tile in plan.full_frame().tiles(tw, th) {
                let t = Tile::new(&plan, tile);
                let mut needs = Needs::new(&frame, &t);
                for q in 0..plan.planes {
                    let d = density_region(&mut needs, q);
                    let n = needs.get(q);
                    assert!(d.width() * d.height() <= slot, "case {case}: density {d:?}");
                    if mem.classified + mem.gradients > 0 {
                        assert!(
                            n.width() * n.height() <= need_cap,
                            "case {case}: need {n:?}"
                        );
                    }
                    checked += 1;
                }
            }
        }
        assert!(checked > 20_000, "{checked}");
    }

    /// A block of planes the bricks call dark needs nothing at any of its
    /// planes (what the plane loop would have asked of each), with and
    /// without segments, whatever the view, method and tile.
    #[test]
    fn dark_blocks_need_nothing() {
        let dims = [40, 36, 32];
        // A ball of bright voxels in a shell of middling ones, off centre,
        // in air: bricks of all three kinds.
        let samples: [u8; 40 * 36 * 32] = core::array::from_fn(|i| {
            let (x, y, z) = (i % 40, i / 40 % 36, i / (40 * 36));
            let d2 = [(x, 25), (y, 14), (z, 19)]
                .map(|(v, c)| (v as f64 - c as f64) * (v as f64 - c as f64))
                .iter()
                .sum::<f64>();
            match d2 {
                d if d < 25.0 => 220,
                d if d < 64.0 => 110,
                _ => 0,
            }
        });
        let vol = Volume::new(Samples::U8(&samples), dims).unwrap();
        let mut buf = [[0f32; 2]; 5 * 5 * 4];
        let vol = vol
            .with_bricks(crate::input::Bricks::build(&vol, &mut buf).unwrap())
            .unwrap();
        let band =
            TransferFunction::new(&[pt(0.0, 0.0), pt(0.3, 0.0), pt(0.45, 0.4), pt(0.6, 0.0)])
                .unwrap();
        let ramp = TransferFunction::new(&[pt(0.0, 0.0), pt(0.3, 0.0), pt(1.0, 0.9)]).unwrap();
        let (mut dark, mut lit) = (0, 0);
        for case in 0..120 {
            let method = [
                Method::Fast,
                Method::Complete,
                Method::Intermediate { slices: 2 },
            ][case % 3];
            let segments = case % 2 == 0;
            let mut s = Scene::new(method, if segments { band.clone() } else { ramp.clone() });
            (s.width, s.height) = (48, 40);
            s.camera = camera(case, 0.8 + (case % 5) as f64 * 0.3);
            s.shading = None;
            s.preintegration = segments.then_some(16);
            s.lut_len = 256;
            let plan = Plan::new(&s, vol.dims(), vol.spacing()).unwrap();
            let mut tables = [0f32; 1 << 14];
            let len = plan.memory(8, 8).unwrap().tables().min(tables.len());
            let frame = Frame::new(&plan, vol, &mut tables[..len]).unwrap();
            assert!(frame.occupancy().is_some(), "case {case}: no bricks");
            let (tw, th) = ([5, 8, 16][case % 3], [7, 8, 40][case % 3]);
            for tile in plan.full_frame().tiles(tw, th) {
                let t = Tile::new(&plan, tile);
                let mut needs = Needs::new(&frame, &t);
                for a in (case % 4..plan.planes).step_by(DARK_BLOCK) {
                    let b = (a + DARK_BLOCK - 1 - case % 3).min(plan.planes - 1);
                    if !needs.dark((a, b)) {
                        lit += 1;
                        continue;
                    }
                    dark += 1;
                    let mut fresh = Needs::new(&frame, &t);
                    for q in a..=b {
                        let need = fresh.get(q);
                        assert!(
                            need.is_empty(),
                            "case {case}: plane {q} of {a}..={b}: {need:?}"
                        );
                    }
                }
            }
        }
        assert!(dark > 1000 && lit > 1000, "{dark} dark, {lit} lit");
    }
}
