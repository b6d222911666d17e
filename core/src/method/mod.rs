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
use crate::composite::{final_colour, projected_colour, resample, UNSEEN};
use crate::error::{check_len, Buffer, Error};
use crate::frame::Frame;
use crate::num::Num;
use crate::plan::{checked_mul, Memory, Plan, Rect, Tile};
use crate::scene::Method;
use crate::stats::Stats;

impl Plan {
    /// The steps [`Frame::render_tile_observed`] reports for `tile`: its
    /// rows for ray casting, the planes for every other method.
    pub fn progress_steps(&self, tile: Rect) -> u32 {
        match self.scene.method {
            Method::Raycast { .. } => tile.h,
            _ => u32::try_from(self.planes).unwrap_or(u32::MAX),
        }
    }

    /// Buffer lengths for tiles of at most `w × h` pixels: nothing a scene
    /// does not use is asked for.
    ///
    /// ```
    /// use hisplat_core::*;
    /// let tf = TransferFunction::new(&[
    ///     ControlPoint { density: 0.0, rgb: [0.0; 3], alpha: 0.0 },
    ///     ControlPoint { density: 1.0, rgb: [1.0; 3], alpha: 0.5 },
    /// ])?;
    /// let mut scene = Scene::new(Method::Complete, tf.clone());
    /// let shaded = { scene.shading = Some(Shading::default()); scene.clone() };
    /// scene.shading = None;
    /// let unshaded = Plan::new(&scene, [16; 3], [1.0; 3])?.memory(32, 8)?;
    /// let lit = Plan::new(&shaded, [16; 3], [1.0; 3])?.memory(32, 8)?;
    /// assert_eq!(unshaded.gradients, 0); // no gradient sheet without shading
    /// assert!(lit.gradients > 0 && lit.work() > unshaded.work());
    /// let rays = Plan::new(&Scene::new(Method::RAYCAST, tf), [16; 3], [1.0; 3])?;
    /// assert_eq!(rays.memory(32, 8)?.work(), 0); // ray casting needs no tile memory
    /// # Ok::<(), Error>(())
    /// ```
    pub fn memory(&self, w: u32, h: u32) -> Result<Memory, Error> {
        if w == 0 || h == 0 {
            return Err(Error::ZeroSize);
        }
        let colour = self.colour();
        let px = checked_mul(w as usize, h as usize)?;
        let mut m = Memory {
            lut: checked_mul(self.lut_rows, Lut::<f32>::channels(colour))?,
            ..Memory::default()
        };
        if let Some(side) = self.scene.preintegration {
            let side = side as usize;
            m.segments = checked_mul(side * side, Segments::<f32>::channels(colour))?;
        }
        // Each method adds what its tiles need (ray casting: nothing).
        match self.scene.method {
            Method::Raycast { .. } => {}
            Method::Standard { .. } => standard::memory(self, px, &mut m)?,
            _ => highres::memory(self, w, h, &mut m)?,
        }
        if !m.fits() {
            return Err(Error::TooLarge);
        }
        Ok(m)
    }
}

impl<N: Num> Frame<'_, N> {
    /// Renders `tile` using `work` (at least `plan.memory(tile.w,
    /// tile.h)?.work()` elements) and calls `emit(x, y, rgb)` once per pixel
    /// of the tile, row by row, with the linear colour (background
    /// composited; for absorption-only scenes `1 - transmittance` in every
    /// channel). Tiles of any shape assemble into exactly the full frame.
    ///
    /// ```
    /// use hisplat_core::*;
    /// let tf = TransferFunction::new(&[
    ///     ControlPoint { density: 0.0, rgb: [0.0; 3], alpha: 0.0 },
    ///     ControlPoint { density: 1.0, rgb: [1.0; 3], alpha: 0.5 },
    /// ])?;
    /// let samples: Vec<u8> = (0..8 * 8 * 8).map(|i| (i * 7 % 256) as u8).collect();
    /// let vol = Volume::new(Samples::U8(&samples), [8, 8, 8])?;
    /// let mut scene = Scene::new(Method::Complete, tf);
    /// (scene.width, scene.height) = (12, 10);
    /// let plan = Plan::new(&scene, vol.dims(), vol.spacing())?;
    /// let mut tables = vec![0f32; plan.memory(12, 10)?.tables()];
    /// let frame = Frame::new(&plan, vol, &mut tables)?;
    /// let render = |w, h| -> Result<Vec<[f32; 3]>, Error> {
    ///     let mut work = vec![0f32; plan.memory(w, h)?.work()];
    ///     let mut image = vec![[0f32; 3]; 120];
    ///     for tile in plan.full_frame().tiles(w, h) {
    ///         frame.render_tile(tile, &mut work, |x, y, c| image[(y * 12 + x) as usize] = c)?;
    ///     }
    ///     Ok(image)
    /// };
    /// assert_eq!(render(12, 10)?, render(5, 3)?); // the same bits
    /// # Ok::<(), Error>(())
    /// ```
    pub fn render_tile(
        &self,
        tile: Rect,
        work: &mut [N],
        mut emit: impl FnMut(u32, u32, [f32; 3]),
    ) -> Result<Stats, Error> {
        let rgb = |x, y, c: [f32; 4]| emit(x, y, [c[0], c[1], c[2]]);
        self.render_tile_observed(tile, work, rgb, |_| {})
    }

    /// [`Frame::render_tile`] with each pixel's opacity, `1 - T`, as a
    /// fourth channel (the colour still has the background composited), and
    /// `progress(1)` called at every step of the tile — each plane, or each
    /// image row for ray casting; [`Plan::progress_steps`] says how many
    /// there are (a progress bar that moves in units a user can read, from
    /// any thread).
    pub fn render_tile_observed(
        &self,
        tile: Rect,
        work: &mut [N],
        mut emit: impl FnMut(u32, u32, [f32; 4]),
        mut progress: impl FnMut(u32),
    ) -> Result<Stats, Error> {
        self.plan.check_tile(tile)?;
        let mem = self.plan.memory(tile.w, tile.h)?;
        check_len(Buffer::Work, mem.work(), work.len())?;
        let mut t = Tile::new(self.plan, tile);
        if let Method::Raycast { step } = self.plan.scene.method {
            raycast::render(self, &mut t, step, &mut emit, &mut progress);
            return Ok(t.finish());
        }
        let (accum, rest) = work.split_at_mut(mem.accum);
        let ch = if self.plan.colour() { 4 } else { 1 };
        let stride = self.plan.accum_stride();
        // Warping once, the accumulators are the tile's intermediate
        // samples (the plan sizes them for the largest tile).
        let once = self.plan.once();
        let used = if once {
            t.inter.width().saturating_mul(t.inter.height())
        } else {
            tile.area()
        };
        let accum = &mut accum[..used.saturating_mul(stride).min(mem.accum)];
        // A projection keeps its extreme density in the first value, from a
        // sentinel no density reaches (the pixel's ray missed the volume).
        let extreme = self.plan.projection().map(|max| {
            let v = if max { -UNSEEN } else { UNSEEN };
            N::from_f64(v, &mut t.sat)
        });
        // Cleared at once, then each point's own values (clearing each
        // point's slice called memset per point: 2.4 % of a lateral frame
        // of the MNI head in one tile).
        accum.fill(N::ZERO);
        for px in accum.chunks_exact_mut(stride) {
            px[ch - 1] = N::ONE;
            if let Some(v) = extreme {
                px[0] = v;
            }
            if px.len() > ch {
                // No previous plane yet (plane indices start at 0).
                px[ch + 1] = N::from_f64(-2.0, &mut t.sat);
            }
        }
        match self.plan.scene.method {
            Method::Standard { .. } => standard::render(
                self,
                &mut t,
                (accum, &mut rest[..mem.view_sheet]),
                &mut progress,
            ),
            _ => highres::render(self, &mut t, &mem, (accum, rest), &mut progress),
        }
        if once {
            resample(
                self.plan,
                (tile, t.inter),
                (accum, stride),
                &mut t.sat,
                &mut emit,
            );
        } else {
            self.emit_accum((tile, &mut t.sat), accum, &mut emit);
        }
        Ok(t.finish())
    }

    fn emit_accum(
        &self,
        (tile, sat): (Rect, &mut u32),
        accum: &[N],
        emit: &mut impl FnMut(u32, u32, [f32; 4]),
    ) {
        let colour = self.plan.colour();
        let bg = self.plan.scene.background;
        for (i, px) in accum
            .chunks_exact(self.plan.accum_stride())
            .take(tile.area())
            .enumerate()
        {
            let (x, y) = (tile.x + (i as u32 % tile.w), tile.y + (i as u32 / tile.w));
            let c = match self.plan.projection() {
                Some(_) => projected_colour(&self.classify.lut, px[0], bg, sat),
                None => final_colour(colour, px, bg),
            };
            emit(x, y, c);
        }
    }
}
