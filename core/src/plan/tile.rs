//! One tile's context, handed to every stage that works for it.

use super::{Plan, Rect, Region};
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
    pub stats: Stats,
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
        Tile {
            plan,
            rect,
            inter,
            stats: Stats::default(),
            sat: 0,
        }
    }

    /// The tile's counters, saturations included.
    pub fn finish(mut self) -> Stats {
        self.stats.saturations += self.sat as u64;
        self.stats
    }
}
