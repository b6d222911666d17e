//! The methods: each renders one tile from the frame's tables into the
//! tile's work buffer, and says how much of that buffer it needs.
//!
//! Enters: a [`Frame`] (plan, volume, tables) and a tile. Leaves: the
//! tile's linear colours, pixel by pixel, and its [`Stats`].
//!
//! - `raycast`: the reference — point samples along every ray.
//! - `standard`: Westover splatting of classified, shaded voxels.
//! - `highres`: fast, complete, intermediate and wavelet splatting — the
//!   plane loop (reconstruct a sheet, classify, shade, warp, composite);
//!   `pixels` is its per-pixel stage.

mod highres;
mod pixels;
mod raycast;
mod standard;

use crate::classify::{segment::Segments, Lut};
use crate::composite::final_colour;
use crate::error::{check_len, Buffer, Error};
use crate::frame::Frame;
use crate::num::Num;
use crate::plan::{checked_mul, Memory, Plan, Rect};
use crate::reconstruct::footprint::z_table_len;
use crate::reconstruct::synthesis;
use crate::scene::{Classify, Method, Splat};
use crate::stats::Stats;
use crate::wavelet::PHI;

impl Plan {
    /// Buffer lengths for tiles of at most `w × h` pixels.
    pub fn memory(&self, w: u32, h: u32) -> Result<Memory, Error> {
        if w == 0 || h == 0 {
            return Err(Error::ZeroSize);
        }
        let colour = self.colour();
        let px = checked_mul(w as usize, h as usize)?;
        let acc_ch = if colour { 4 } else { 1 };
        let mut m = Memory {
            lut: checked_mul(self.lut_rows, Lut::<f32>::channels(colour))?,
            ..Memory::default()
        };
        if let Some(side) = self.scene.preintegration {
            let side = side as usize;
            m.segments = checked_mul(side * side, Segments::<f32>::channels(colour))?;
        }
        match self.scene.method {
            Method::Raycast => {}
            Method::Standard => {
                m.footprint = self.std_side * self.std_side;
                m.accum = checked_mul(px, acc_ch)?;
                m.view_sheet = checked_mul(px, acc_ch)?;
            }
            _ => {
                m.footprint = 2 * self.half_width + 1 + z_table_len(self);
                m.accum = checked_mul(px, self.accum_stride())?;
                let (dens, need) = self.sheet_bounds(w, h);
                let ring = self.ring();
                m.sheets = checked_mul(ring, checked_mul(dens[0], dens[1])?)?;
                let need_len = checked_mul(need[0], need[1])?;
                match self.scene.classify {
                    Classify::Sheet => m.classified = checked_mul(acc_ch, need_len)?,
                    Classify::Pixel if ring > 1 => m.gradients = checked_mul(3, need_len)?,
                    Classify::Pixel => {}
                }
                if let Some(sh) = &self.pyramid {
                    m.pyramid = sh.tables_len();
                    if self.scene.splat == Splat::Separable {
                        m.scratch = synthesis::scratch_len(sh, sh.table[sh.fin][PHI].1, dens);
                    }
                } else if self.scene.splat == Splat::Separable {
                    let ni = self.voxel_bound(dens[0]);
                    let nj = self.voxel_bound(dens[1]);
                    m.scratch = checked_mul(ni, nj)?
                        .checked_add(checked_mul(ni, dens[1])?)
                        .ok_or(Error::TooLarge)?;
                }
            }
        }
        m.tables().checked_add(m.work()).ok_or(Error::TooLarge)?;
        Ok(m)
    }
}

impl<N: Num> Frame<'_, N> {
    /// Renders `tile` using `work` (at least `plan.memory(tile.w,
    /// tile.h)?.work()` elements) and calls `emit(x, y, rgb)` once per pixel
    /// of the tile, row by row, with the linear colour (background
    /// composited; for absorption-only scenes `1 - transmittance` in every
    /// channel).
    pub fn render_tile(
        &self,
        tile: Rect,
        work: &mut [N],
        mut emit: impl FnMut(u32, u32, [f32; 3]),
    ) -> Result<Stats, Error> {
        self.plan.check_tile(tile)?;
        let mem = self.plan.memory(tile.w, tile.h)?;
        check_len(Buffer::Work, mem.work(), work.len())?;
        let mut stats = Stats::default();
        if self.plan.scene.method == Method::Raycast {
            raycast::render(self, tile, &mut stats, &mut emit);
            return Ok(stats);
        }
        let (accum, rest) = work.split_at_mut(mem.accum);
        let ch = if self.plan.colour() { 4 } else { 1 };
        for px in accum.chunks_exact_mut(self.plan.accum_stride()) {
            px.fill(N::ZERO);
            px[ch - 1] = N::ONE;
            if px.len() > ch {
                // No previous plane yet (plane indices start at 0).
                px[ch + 1] = N::from_f64(-2.0, &mut 0);
            }
        }
        match self.plan.scene.method {
            Method::Standard => {
                standard::render(self, tile, accum, &mut rest[..mem.view_sheet], &mut stats)
            }
            _ => highres::render(self, tile, &mem, accum, rest, &mut stats),
        }
        self.emit_accum(tile, accum, &mut emit);
        Ok(stats)
    }

    fn emit_accum(&self, tile: Rect, accum: &[N], emit: &mut impl FnMut(u32, u32, [f32; 3])) {
        let colour = self.plan.colour();
        let bg = self.plan.scene.background;
        for (i, px) in accum
            .chunks_exact(self.plan.accum_stride())
            .take(tile.area())
            .enumerate()
        {
            let (x, y) = (tile.x + (i as u32 % tile.w), tile.y + (i as u32 / tile.w));
            emit(x, y, final_colour(colour, px, bg));
        }
    }
}
