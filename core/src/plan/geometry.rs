//! Image and sheet rectangles, and where a tile's pixels meet each
//! plane's sheet.

use super::{Affine, Plan};
use crate::error::Error;

/// A rectangle of image pixels.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Rect {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width.
    pub w: u32,
    /// Height.
    pub h: u32,
}

impl Rect {
    /// A rectangle.
    pub const fn new(x: u32, y: u32, w: u32, h: u32) -> Self {
        Rect { x, y, w, h }
    }
    /// Pixels in the rectangle.
    pub fn area(&self) -> usize {
        self.w as usize * self.h as usize
    }
    /// The rectangle cut into tiles of at most `w × h` pixels (a zero side
    /// counts as one), row by row from the top left: they cover it without
    /// overlap, the last column and row of tiles taking what is left.
    pub fn tiles(self, w: u32, h: u32) -> impl Iterator<Item = Rect> {
        let (w, h) = (w.max(1), h.max(1));
        let (x1, y1) = (self.x.saturating_add(self.w), self.y.saturating_add(self.h));
        (self.y..y1).step_by(h as usize).flat_map(move |y| {
            (self.x..x1)
                .step_by(w as usize)
                .map(move |x| Rect::new(x, y, w.min(x1 - x), h.min(y1 - y)))
        })
    }
}

/// Samples in `lo..=hi`: 0 when empty, whatever the bounds (an empty
/// region may hold `i64::MAX..=i64::MIN`, whose difference overflows).
#[inline(always)]
fn span(lo: i64, hi: i64) -> usize {
    if hi < lo {
        0
    } else {
        (hi.wrapping_sub(lo) as u64).saturating_add(1) as usize
    }
}

/// A rectangle of sheet samples, inclusive bounds.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) struct Region {
    pub m0: i64,
    pub m1: i64,
    pub n0: i64,
    pub n1: i64,
}

impl Region {
    pub const EMPTY: Region = Region {
        m0: 0,
        m1: -1,
        n0: 0,
        n1: -1,
    };
    pub fn is_empty(&self) -> bool {
        self.m1 < self.m0 || self.n1 < self.n0
    }
    /// Whether the cell with corners `(i, j)` and `(i1, j1)` lies in the
    /// region.
    #[inline(always)]
    pub fn contains_cell(&self, [i, j, i1, j1]: [i64; 4]) -> bool {
        i >= self.m0 && i1 <= self.m1 && j >= self.n0 && j1 <= self.n1
    }
    #[inline(always)]
    pub fn width(&self) -> usize {
        span(self.m0, self.m1)
    }
    #[inline(always)]
    pub fn height(&self) -> usize {
        span(self.n0, self.n1)
    }
    pub fn union(self, o: Region) -> Region {
        if o.is_empty() {
            return self;
        }
        if self.is_empty() {
            return o;
        }
        self.hull(o)
    }
    /// The smallest region whose bounds contain both regions' bounds, empty
    /// or not (of two regions clamped to the same bounds: the clamped hull
    /// of the unclamped ones).
    pub fn hull(self, o: Region) -> Region {
        Region {
            m0: self.m0.min(o.m0),
            m1: self.m1.max(o.m1),
            n0: self.n0.min(o.n0),
            n1: self.n1.max(o.n1),
        }
    }
    /// The samples in both regions.
    pub fn intersect(self, o: Region) -> Region {
        let r = Region {
            m0: self.m0.max(o.m0),
            m1: self.m1.min(o.m1),
            n0: self.n0.max(o.n0),
            n1: self.n1.min(o.n1),
        };
        if r.is_empty() {
            Region::EMPTY
        } else {
            r
        }
    }
    /// Grows by `d` samples on every side (past the sheet's edge, too).
    pub fn grow(self, d: i64) -> Region {
        if self.is_empty() {
            return self;
        }
        Region {
            m0: self.m0 - d,
            m1: self.m1 + d,
            n0: self.n0 - d,
            n1: self.n1 + d,
        }
    }
}

impl Plan {
    /// Sheet samples that the pixels of `tile` read at plane `z` (bilinear
    /// neighbours and one sample of slack for rounding), clipped to the sheet.
    pub(crate) fn needed(&self, tile: Rect, z: f64) -> Region {
        let corners = |aff: &Affine| {
            let (x0, x1) = (tile.x as f64, (tile.x + tile.w - 1) as f64);
            let (y0, y1) = (tile.y as f64, (tile.y + tile.h - 1) as f64);
            let b = aff.base + z * aff.dz;
            let at = |x: f64, y: f64| b + x * aff.dx + y * aff.dy;
            // Rounded products and sums are monotone in each operand, so the
            // extremes over the tile's four corners are the corners the
            // signs of dx and dy pick (two evaluations in software double
            // precision on a single-precision FPU, not four and six
            // comparisons).
            let ((xl, xh), (yl, yh)) = (
                if aff.dx >= 0.0 { (x0, x1) } else { (x1, x0) },
                if aff.dy >= 0.0 { (y0, y1) } else { (y1, y0) },
            );
            let (lo, hi) = (at(xl, yl), at(xh, yh));
            if lo.is_nan() || hi.is_nan() {
                return (i64::MAX, i64::MIN); // nothing is needed
            }
            (
                (libm::floor(lo) as i64).saturating_sub(1),
                (libm::floor(hi) as i64).saturating_add(2),
            )
        };
        self.on_sheet(corners(&self.warp[0]), corners(&self.warp[1]))
    }

    /// The intermediate samples the pixels of `tile` read when the sheets
    /// are composited in sheet space ([`crate::Warp::Once`]): intermediate
    /// sample `(a, b)` is the ray through sheet coordinate `(a, b)` at
    /// plane position 0, so pixel `(x, y)` sits at the warp's base plane
    /// and reads its four neighbours there.
    pub(crate) fn intermediate(&self, tile: Rect) -> Region {
        let span = |aff: &Affine| {
            let (x0, x1) = (tile.x as f64, (tile.x + tile.w - 1) as f64);
            let (y0, y1) = (tile.y as f64, (tile.y + tile.h - 1) as f64);
            let at = |x: f64, y: f64| aff.base + x * aff.dx + y * aff.dy;
            let ((xl, xh), (yl, yh)) = (
                if aff.dx >= 0.0 { (x0, x1) } else { (x1, x0) },
                if aff.dy >= 0.0 { (y0, y1) } else { (y1, y0) },
            );
            let (lo, hi) = (at(xl, yl), at(xh, yh));
            if lo.is_nan() || hi.is_nan() {
                return (i64::MAX, i64::MIN);
            }
            // Rounding of the per-pixel f32 coordinates: one sample of slack.
            (
                (libm::floor(lo) as i64).saturating_sub(1),
                (libm::floor(hi) as i64).saturating_add(2),
            )
        };
        // Only samples whose ray meets the sheet at some plane matter.
        let reach = |aff: &Affine, side: usize| {
            let drift = aff.dz * (self.dims[self.axes.a] - 1) as f64;
            // (Saturating: a grazing view's drift may pass every i64.)
            (
                (libm::floor(-drift.max(0.0)) as i64).saturating_sub(1),
                (libm::ceil(side as f64 - 1.0 - drift.min(0.0)) as i64).saturating_add(1),
            )
        };
        let ((m0, m1), (n0, n1)) = (span(&self.warp[0]), span(&self.warp[1]));
        let ((rm0, rm1), (rn0, rn1)) = (
            reach(&self.warp[0], self.sheet[0]),
            reach(&self.warp[1], self.sheet[1]),
        );
        Region {
            m0: m0.max(rm0),
            m1: m1.min(rm1),
            n0: n0.max(rn0),
            n1: n1.min(rn1),
        }
        // The walker keeps intermediate coordinates in i32 and f32: beyond
        // 2^30 an f32 coordinate is 64 samples coarse and meets no sheet
        // meaningfully, so the rectangle stops there (one clamp, which the
        // walk and the resample both see).
        .intersect(Region {
            m0: -(1 << 30),
            m1: 1 << 30,
            n0: -(1 << 30),
            n1: 1 << 30,
        })
    }

    /// A plane's whole-sample offset of the intermediate image
    /// (`Warp::Once`): intermediate sample `a` reads sheet coordinate
    /// `a + z dz`, whose whole part is `a + whole` (the walker rounds the
    /// sum in f32, within a sample of it).
    fn plane_offset(&self, z: f64) -> [i64; 2] {
        self.warp.map(|aff| {
            let whole = libm::floor(aff.dz * z);
            if !whole.is_finite() {
                return i64::MAX / 4;
            }
            whole.clamp(-((1u64 << 40) as f64), (1u64 << 40) as f64) as i64
        })
    }

    /// Sheet samples the intermediate samples `inter` read at plane `z`,
    /// clipped to the sheet.
    pub(crate) fn needed_once(&self, inter: Region, z: f64) -> Region {
        if inter.is_empty() {
            return Region::EMPTY;
        }
        // The walker's f32 coordinate a + offset may round across an
        // integer: one sample of slack on each side of the cells.
        let [iu, iv] = self.plane_offset(z);
        self.on_sheet(
            (
                inter.m0.saturating_add(iu).saturating_sub(1),
                inter.m1.saturating_add(iu).saturating_add(2),
            ),
            (
                inter.n0.saturating_add(iv).saturating_sub(1),
                inter.n1.saturating_add(iv).saturating_add(2),
            ),
        )
        .intersect(Region {
            m0: 0,
            m1: self.sheet[0] as i64 - 1,
            n0: 0,
            n1: self.sheet[1] as i64 - 1,
        })
    }

    /// Upper bound of the intermediate samples of a tile of `w × h` pixels
    /// (columns, rows).
    pub(crate) fn intermediate_bound(&self, w: u32, h: u32) -> [usize; 2] {
        let bound = |aff: &Affine, side: usize| {
            let ext = libm::fabs(aff.dx) * (w - 1) as f64 + libm::fabs(aff.dy) * (h - 1) as f64;
            let drift = libm::fabs(aff.dz * (self.dims[self.axes.a] - 1) as f64);
            let tile = (libm::ceil(ext) as usize).saturating_add(5);
            let all = (libm::ceil(drift) as usize)
                .saturating_add(side)
                .saturating_add(5);
            tile.min(all)
        };
        [
            bound(&self.warp[0], self.sheet[0]),
            bound(&self.warp[1], self.sheet[1]),
        ]
    }

    /// The sample ranges `m0..=m1` and `n0..=n1` clipped to the sheet.
    fn on_sheet(&self, (m0, m1): (i64, i64), (n0, n1): (i64, i64)) -> Region {
        let (w, h) = (self.sheet[0] as i64, self.sheet[1] as i64);
        Region {
            m0: m0.max(0),
            m1: m1.min(w - 1),
            n0: n0.max(0),
            n1: n1.min(h - 1),
        }
    }

    /// Upper bounds of `needed` width and height for a tile of `w × h`
    /// pixels, widened by `extra_z` plane steps of drift and `grow` samples on
    /// each side.
    fn region_bound(&self, w: u32, h: u32, extra_z: f64, grow: usize) -> [usize; 2] {
        let bound = |aff: &Affine, full: usize| {
            let ext = libm::fabs(aff.dx) * (w - 1) as f64
                + libm::fabs(aff.dy) * (h - 1) as f64
                + libm::fabs(aff.dz) * extra_z;
            // floor(hi)+2 - (floor(lo)-1) + 1 <= ext + 5; warping once, the
            // intermediate samples carry that slack, their cells one sample
            // more and the rounding one on each side (`needed_once`).
            // (Saturating: a huge extent is clipped to the sheet below.)
            let slack = if self.once() { 8 } else { 5 };
            let n = (libm::ceil(ext) as usize).saturating_add(slack);
            n.min(full) + 2 * grow
        };
        [
            bound(&self.warp[0], self.sheet[0]),
            bound(&self.warp[1], self.sheet[1]),
        ]
    }

    /// Density sheets kept at once: the plane and, for z gradients, the
    /// `grad_reach` planes either side — and at least the plane before,
    /// when pre-integrated segments skip what cannot show (a point passed
    /// over there reads its density back).
    pub(crate) fn ring(&self) -> usize {
        let ring = 2 * self.grad_reach + 1;
        if cfg!(feature = "skip-empty") && self.scene.preintegration.is_some() {
            ring.max(2)
        } else {
            ring
        }
    }

    /// The largest move of a tile's points across the sheet from one plane
    /// to the next, in samples (rounded up).
    pub(crate) fn plane_shift(&self) -> i64 {
        let d = self
            .warp
            .map(|w| libm::fabs(w.dz * self.plane_step))
            .iter()
            .fold(0.0f64, |a, &b| a.max(b));
        if d.is_finite() && d < (1u64 << 40) as f64 {
            libm::ceil(d) as i64
        } else {
            i64::MAX / 4
        }
    }

    /// Sheet regions (density, classified) bounds for a tile size.
    pub(crate) fn sheet_bounds(&self, w: u32, h: u32) -> ([usize; 2], [usize; 2]) {
        let need = self.region_bound(w, h, 0.0, 0);
        let dens = if self.grad_reach > 0 {
            let span = 2.0 * self.grad_reach as f64 * self.plane_step;
            self.region_bound(w, h, span, self.grad_offset)
        } else {
            need
        };
        (dens, need)
    }

    /// Voxels (along one sheet axis) whose footprints reach a region of
    /// `len` sheet samples (not clipped to the volume: under the periodic
    /// boundary the range wraps around).
    pub(crate) fn voxel_bound(&self, len: usize) -> usize {
        (len + 2 * self.half_width) / self.k as usize + 2
    }

    /// Checks that `tile` lies inside the image and is not empty.
    pub(crate) fn check_tile(&self, tile: Rect) -> Result<(), Error> {
        let (w, h) = (self.scene.width as u64, self.scene.height as u64);
        let right = tile.x as u64 + tile.w as u64;
        let bottom = tile.y as u64 + tile.h as u64;
        if tile.w == 0 || tile.h == 0 || right > w || bottom > h {
            return Err(Error::BadTile);
        }
        Ok(())
    }

    /// Where the volume's centre appears in the image, in pixel coordinates:
    /// the image's centre moved by the camera's pan.
    pub(crate) fn centre(&self) -> [f64; 2] {
        let (w, h) = (self.scene.width as f64, self.scene.height as f64);
        let [px, py] = self.scene.camera.pan;
        [w / 2.0 + px, h / 2.0 + py]
    }

    /// World position of pixel centre `(px, py)` on the image plane through
    /// the volume centre.
    pub(crate) fn pixel_origin(&self, px: u32, py: u32) -> [f64; 3] {
        let [cx, cy] = self.centre();
        let x = (px as f64 + 0.5 - cx) * self.pixel;
        let y = (cy - (py as f64 + 0.5)) * self.pixel;
        let (r, u) = (self.basis.right, self.basis.up);
        [0, 1, 2].map(|i| x * r[i] + y * u[i])
    }

    /// Index-space position of world point `p`.
    pub(crate) fn to_index(&self, p: [f64; 3]) -> [f64; 3] {
        [0, 1, 2].map(|i| p[i] / self.spacing[i] + (self.dims[i] - 1) as f64 / 2.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::camera::Camera;
    use crate::scene::transfer::{ControlPoint, TransferFunction};
    use crate::scene::{Method, Scene};

    /// `needed` as defined: the extremes over all four tile corners.
    fn needed_by_definition(plan: &Plan, tile: Rect, z: f64) -> Region {
        let corners = |aff: &Affine| {
            let xs = [tile.x as f64, (tile.x + tile.w - 1) as f64];
            let ys = [tile.y as f64, (tile.y + tile.h - 1) as f64];
            let b = aff.base + z * aff.dz;
            let vals = ys.map(|y| xs.map(|x| b + x * aff.dx + y * aff.dy));
            let lo = vals.iter().flatten().fold(f64::INFINITY, |a, &v| a.min(v));
            let hi = vals
                .iter()
                .flatten()
                .fold(f64::NEG_INFINITY, |a, &v| a.max(v));
            (
                (libm::floor(lo) as i64).saturating_sub(1),
                (libm::floor(hi) as i64).saturating_add(2),
            )
        };
        plan.on_sheet(corners(&plan.warp[0]), corners(&plan.warp[1]))
    }

    #[test]
    fn needed_picks_the_extreme_corners() {
        let p = |density, alpha| ControlPoint {
            density,
            rgb: [1.0; 3],
            alpha,
        };
        let tf = TransferFunction::new(&[p(0.0, 0.0), p(1.0, 1.0)]).unwrap();
        let mut scene = Scene::new(Method::Complete, tf);
        (scene.width, scene.height) = (97, 61);
        let mut checked = 0;
        // Every octant and the axis-aligned views (zero dx or dy).
        for azimuth in (-180..180).step_by(15) {
            for elevation in (-90..=90).step_by(15) {
                scene.camera = Camera {
                    azimuth: azimuth as f64,
                    elevation: elevation as f64,
                    zoom: 1.0 + (azimuth + 180) as f64 / 360.0,
                    pan: [0.0; 2],
                    roll: 0.0,
                };
                let plan = Plan::new(&scene, [19, 23, 17], [1.0, 0.7, 1.3]).unwrap();
                let tiles = Rect::new(0, 0, 97, 61)
                    .tiles(13, 7)
                    .chain([Rect::new(5, 9, 1, 1)]);
                for tile in tiles {
                    for q in (0..plan.planes).step_by(3) {
                        let z = plan.plane_z(q);
                        assert_eq!(plan.needed(tile, z), needed_by_definition(&plan, tile, z));
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 10_000, "{checked}");
    }
}
