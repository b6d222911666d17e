//! One tile's context, handed to every stage that works for it.

use super::{Plan, Rect, Region};
use crate::num::Num;
use crate::stats::Stats;

/// A tile being rendered: the plan it belongs to, its rectangle of the
/// image, and what it counts — the thesis's counters and every fixed-point
/// saturation (no stage throws a count away).
pub(crate) struct Tile<'p> {
    pub plan: &'p Plan,
    pub rect: Rect,
    /// The intermediate samples the tile reads ([`crate::Warp::Once`]; empty
    /// otherwise): its accumulators.
    pub inter: Region,
    /// The tile's points (pixels, or intermediate samples) that may still
    /// change: every point outside it is finished.
    pub live: Live,
    pub stats: Stats,
    /// The points the last plane found inside a layer above the visible
    /// range (pre-integrated segments): whether the next plane's cells are
    /// worth marking ([`crate::reconstruct::above`]).
    pub above: u32,
    /// Saturations so far, in the counter type the numeric operations take
    /// (folded into `stats` by [`Tile::finish`]).
    pub sat: u32,
}

impl<'p> Tile<'p> {
    /// A tile of `plan` covering `rect`, nothing counted yet.
    pub fn new(plan: &'p Plan, rect: Rect) -> Self {
        let inter = if plan.once() {
            plan.intermediate(rect)
        } else {
            Region::EMPTY
        };
        let live = if plan.once() {
            Live::all(inter.width() as u32, inter.height() as u32)
        } else {
            Live::all(rect.w, rect.h)
        };
        Tile {
            plan,
            rect,
            inter,
            live,
            stats: Stats::default(),
            above: 0,
            sat: 0,
        }
    }

    /// The tile's counters, saturations included.
    pub fn finish(mut self) -> Stats {
        self.stats.saturations += self.sat as u64;
        self.stats
    }
}

/// The rectangle of a tile's points that are not yet finished (early
/// termination): columns `c0..c1` and rows `r0..r1` of its accumulators
/// (`w` points a row). Planes reconstruct and walk only what its points
/// read, and a tile whose points have all finished stops — Lacroute and
/// Levoy's skipping of opaque pixels, at the granularity of a rectangle.
/// It only ever shrinks, so a region computed from it earlier still holds
/// every point that is live later: the same bytes.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) struct Live {
    pub c0: u32,
    pub c1: u32,
    pub r0: u32,
    pub r1: u32,
    w: u32,
}

impl Live {
    /// Every point of a `w × h` grid.
    pub fn all(w: u32, h: u32) -> Live {
        Live {
            c0: 0,
            c1: w,
            r0: 0,
            r1: h,
            w,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.c0 >= self.c1 || self.r0 >= self.r1
    }

    /// Moves each edge past the rows and columns whose points have all
    /// finished (transmittance below `early`, the walker's own test). A
    /// scan stops at the first live point, so an edge that stays live
    /// costs a few loads per plane; each finished row or column is scanned
    /// whole once.
    pub fn shrink<N: Num>(&mut self, (accum, stride, t_index): (&[N], usize, usize), early: N) {
        let w = self.w as usize;
        let done = |c: u32, r: u32| {
            let i = (r as usize * w + c as usize) * stride + t_index;
            accum.get(i).is_some_and(|&t| t < early)
        };
        while self.r0 < self.r1 && (self.c0..self.c1).all(|c| done(c, self.r0)) {
            self.r0 += 1;
        }
        while self.r0 < self.r1 && (self.c0..self.c1).all(|c| done(c, self.r1 - 1)) {
            self.r1 -= 1;
        }
        while self.c0 < self.c1 && (self.r0..self.r1).all(|r| done(self.c0, r)) {
            self.c0 += 1;
        }
        while self.c0 < self.c1 && (self.r0..self.r1).all(|r| done(self.c1 - 1, r)) {
            self.c1 -= 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rectangle shrinks to the bounding box of the live points,
    /// whatever their pattern.
    #[test]
    fn shrinks_to_the_live_points() {
        let mut bits = crate::testing::xorshift(0x51ED_2701);
        for case in 0u32..2000 {
            let (w, h) = (1 + case % 13, 1 + case / 13 % 11);
            let stride = (1 + case % 3) as usize;
            let live_share = [0, 1, 5, 40, 100][case as usize % 5];
            let mut accum = [0.0f32; 13 * 11 * 3];
            let mut expect: Option<(u32, u32, u32, u32)> = None;
            for r in 0..h {
                for c in 0..w {
                    let live = bits.next().unwrap_or(0) % 100 < live_share;
                    accum[(r * w + c) as usize * stride + stride - 1] =
                        if live { 0.5 } else { 0.001 };
                    if live {
                        let e = expect.get_or_insert((c, c + 1, r, r + 1));
                        *e = (e.0.min(c), e.1.max(c + 1), e.2.min(r), e.3.max(r + 1));
                    }
                }
            }
            let mut live = Live::all(w, h);
            live.shrink((&accum, stride, stride - 1), 0.01f32);
            match expect {
                Some((c0, c1, r0, r1)) => {
                    assert_eq!(
                        (live.c0, live.c1, live.r0, live.r1),
                        (c0, c1, r0, r1),
                        "case {case}"
                    )
                }
                None => assert!(live.is_empty(), "case {case}: {live:?}"),
            }
        }
    }
}
