//! What standard splatting's view-dependent footprint table needs: its
//! side, from the kernel's bounding sphere and the finest spacing.

use super::checked_mul;
use crate::error::Error;
use crate::scene::camera::dot;
use crate::scene::{Method, Scene};

/// [`Method::Standard`]'s footprint table: it covers the kernel's
/// bounding sphere, sampled per voxel of the finest spacing (so scaling the
/// spacing scales the table with it).
pub(super) struct StandardFootprint {
    /// Table side (0 for the other methods).
    pub side: usize,
    /// Radius of the bounding sphere in world units.
    pub half: f64,
    /// Table samples per world unit.
    pub res: f64,
}

impl StandardFootprint {
    pub fn new(s: &Scene, spacing: [f64; 3]) -> Result<Self, Error> {
        let radius = s.kernel.radius();
        let rs = [0, 1, 2].map(|i| radius * spacing[i]);
        let half = libm::sqrt(dot(rs, rs));
        let (side, res) = match s.method {
            Method::Standard { footprint_res } => {
                let res = footprint_res as f64 / spacing[0].min(spacing[1]).min(spacing[2]);
                // Table samples from the centre to the sphere's edge; NaN
                // (a zero radius over an infinite resolution) and beyond
                // usize are refused, not wrapped.
                let reach = libm::ceil(half * res);
                if !(reach >= 0.0 && reach < usize::MAX as f64) {
                    return Err(Error::TooLarge);
                }
                let side = (reach as usize)
                    .checked_mul(2)
                    .and_then(|v| v.checked_add(1))
                    .ok_or(Error::TooLarge)?;
                (side, res)
            }
            _ => (0, 0.0),
        };
        checked_mul(side, side)?;
        Ok(StandardFootprint { side, half, res })
    }
}
