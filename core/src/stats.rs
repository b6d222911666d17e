//! Frame statistics: the thesis's complexity counters (§4.3, §5.5) and the
//! fixed-point saturation count.

use core::ops::AddAssign;

/// Counters of one tile or frame. Counts of a tiled frame are the sums over
/// its tiles (sheet regions of neighbouring tiles overlap, so they exceed a
/// single full-frame render's counts slightly).
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Stats {
    /// `N_splat`: voxel projections. Per-voxel splatting counts one per
    /// (voxel, slice weight) with non-zero density; the separable path counts
    /// every (voxel, slice weight) it combines.
    pub splats: u64,
    /// `N_sheet`: sheet buffer locations written by projections (for the
    /// separable path: by the final pass along the sheet columns).
    pub sheet_samples: u64,
    /// Ray-casting samples (reconstructions along rays).
    pub ray_samples: u64,
    /// Pixel visits of the high-resolution methods that read the sheet
    /// (those inside the plane's region — trimmed to the bricks that may
    /// show — and the sheet, and not finished).
    pub pixel_visits: u64,
    /// Fixed-point results that did not fit and were clamped (always 0 for
    /// the float types, except NaN conversions).
    pub saturations: u64,
}

impl AddAssign for Stats {
    fn add_assign(&mut self, o: Stats) {
        self.splats += o.splats;
        self.sheet_samples += o.sheet_samples;
        self.ray_samples += o.ray_samples;
        self.pixel_visits += o.pixel_visits;
        self.saturations += o.saturations;
    }
}
