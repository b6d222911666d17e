//! A frame: the shared tables built once, then any number of tiles.

use crate::error::{check_len, Buffer, Error};
use crate::field::Field;
use crate::footprint;
use crate::num::Num;
use crate::plan::{Method, Plan, Rect};
use crate::pyramid::Tables;
use crate::segment::Segments;
use crate::shade::Light;
use crate::sparse::Sparse;
use crate::stats::Stats;
use crate::transfer::Lut;
use crate::volume::Volume;
use crate::{highres, raycast, standard};

/// What a frame renders: volume samples, or the coefficients of a
/// (compressed) wavelet volume read in place, with their footprint tables.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Source<'a, N> {
    Samples(Volume<'a>),
    /// A closed-form field (ray casting only).
    Field(&'a dyn Field),
    Wavelet {
        coeffs: Sparse<'a>,
        tables: Tables<'a, N>,
    },
}

/// What the caller handed to a frame's constructor.
enum Given<'a> {
    Samples(Volume<'a>),
    Field(&'a dyn Field),
    Coeffs(Sparse<'a>),
}

/// One frame of a plan over a volume: the transfer-function table and the
/// footprint tables live in the caller's `tables` buffer; tiles are rendered
/// with [`Frame::render_tile`], each into its own work buffer, in any order
/// and on any thread.
#[derive(Clone, Copy, Debug)]
pub struct Frame<'a, N> {
    pub(crate) plan: &'a Plan,
    pub(crate) source: Source<'a, N>,
    pub(crate) lut: Lut<'a, N>,
    pub(crate) footprint: &'a [N],
    /// Per-frame slice weights (see `footprint::z_table_len`).
    pub(crate) ztable: &'a [N],
    pub(crate) light: Option<Light<N>>,
    pub(crate) segments: Option<Segments<'a, N>>,
    setup_saturations: u32,
}

impl<'a, N: Num> Frame<'a, N> {
    /// Builds the tables for `plan` into `tables`, which must hold at least
    /// `plan.memory(..)?.tables()` elements.
    pub fn new(plan: &'a Plan, vol: Volume<'a>, tables: &'a mut [N]) -> Result<Self, Error> {
        if vol.dims() != plan.dims || vol.spacing() != plan.spacing {
            return Err(Error::BadParameter("volume does not match the plan"));
        }
        if plan.scene.method == Method::Wavelet {
            return Err(Error::BadParameter(
                "a wavelet plan renders coefficients (Frame::wavelet)",
            ));
        }
        Self::build(plan, Given::Samples(vol), tables)
    }

    /// Like [`Frame::new`], for a [`Method::Raycast`] plan over a
    /// closed-form [`Field`] on the plan's box (a reference that is not
    /// limited by the samples).
    pub fn field(plan: &'a Plan, field: &'a dyn Field, tables: &'a mut [N]) -> Result<Self, Error> {
        if plan.scene.method != Method::Raycast {
            return Err(Error::BadParameter("a field is rendered by ray casting"));
        }
        Self::build(plan, Given::Field(field), tables)
    }

    /// Like [`Frame::new`], for a [`Method::Wavelet`] plan over compressed
    /// coefficients read in place (their shape must match the plan's
    /// dimensions and [`crate::Levels`]).
    pub fn wavelet(plan: &'a Plan, coeffs: Sparse<'a>, tables: &'a mut [N]) -> Result<Self, Error> {
        let lv = plan.scene.wavelet;
        if plan.scene.method != Method::Wavelet
            || coeffs.dims() != plan.dims
            || lv.is_none_or(|l| l.wavelet != coeffs.wavelet() || l.levels != coeffs.levels())
        {
            return Err(Error::BadParameter(
                "the coefficients do not match the wavelet plan",
            ));
        }
        Self::build(plan, Given::Coeffs(coeffs), tables)
    }

    fn build(plan: &'a Plan, given: Given<'a>, tables: &'a mut [N]) -> Result<Self, Error> {
        let mem = plan.memory(1, 1)?;
        check_len(Buffer::Tables, mem.tables(), tables.len())?;
        let (lut_buf, rest) = tables.split_at_mut(mem.lut);
        let (fp, rest) = rest.split_at_mut(mem.footprint);
        let (seg_buf, rest) = rest.split_at_mut(mem.segments);
        let pyr_buf = &mut rest[..mem.pyramid];
        let mut sat = 0;
        let s = &plan.scene;
        let slab_len = match s.method {
            Method::Raycast => s.step,
            _ => plan.slab_len(),
        };
        // Unshaded high-resolution sheets composite premultiplied colour
        // straight from the table.
        let premultiplied =
            plan.colour() && s.shading.is_none() && s.preintegration.is_none() && s.method.sheets();
        let lut = Lut::build(
            &s.transfer,
            plan.lut_rows,
            plan.colour(),
            premultiplied,
            slab_len,
            lut_buf,
            &mut sat,
        );
        let (fp, zt) = fp.split_at_mut(fp.len() - footprint::z_table_len(plan));
        match s.method {
            Method::Raycast => {}
            Method::Standard => footprint::build_view_footprint(plan, fp, &mut sat),
            _ => {
                footprint::build_values(s.kernel, plan.k, fp, &mut sat);
                footprint::build_z(plan, zt, &mut sat);
            }
        }
        let segments = s.preintegration.map(|side| {
            Segments::build(
                &s.transfer,
                side as usize,
                plan.colour(),
                slab_len,
                seg_buf,
                &mut sat,
            )
        });
        let light = match (s.shading, plan.colour()) {
            (Some(sh), true) => Some(Light::new(plan, sh, &mut sat)),
            _ => None,
        };
        let source = match (given, &plan.pyramid, &s.wavelet) {
            (Given::Samples(vol), ..) => Source::Samples(vol),
            (Given::Field(field), ..) => Source::Field(field),
            (Given::Coeffs(coeffs), Some(shape), Some(lv)) => {
                let bank = lv.wavelet.bank();
                let tables = Tables::build(shape, &bank, fp, pyr_buf, &mut sat);
                Source::Wavelet { coeffs, tables }
            }
            (Given::Coeffs(_), ..) => {
                return Err(Error::BadParameter("a wavelet frame needs a wavelet plan"))
            }
        };
        Ok(Frame {
            plan,
            source,
            lut,
            footprint: fp,
            ztable: zt,
            light,
            segments,
            setup_saturations: sat,
        })
    }

    /// The plan.
    pub fn plan(&self) -> &'a Plan {
        self.plan
    }

    /// Saturations while building the tables.
    pub fn setup_saturations(&self) -> u32 {
        self.setup_saturations
    }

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

    /// The early-termination threshold in `N` (`None` when off).
    pub(crate) fn early(&self) -> Option<N> {
        let t = self.plan.scene.early_termination;
        (t > 0.0).then(|| N::from_f64(t as f64, &mut 0))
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

/// The linear colour of a finished pixel from its accumulator
/// (`[r, g, b, T, …]`, or `[T, …]` in absorption-only mode).
#[inline]
pub(crate) fn final_colour<N: Num>(colour: bool, acc: &[N], bg: [f32; 3]) -> [f32; 3] {
    if colour {
        let t = acc[3].to_f32();
        [0, 1, 2].map(|c| acc[c].to_f32() + t * bg[c])
    } else {
        let g = 1.0 - acc[0].to_f32();
        [g; 3]
    }
}

/// Composites one sample `(premultiplied rgb, alpha)` into accumulator `acc`
/// front to back: `C += T c; T -= T a`.
#[inline(always)]
pub(crate) fn over<N: Num>(acc: &mut [N], sample: &[N], sat: &mut u32) {
    let last = acc.len() - 1;
    let t = acc[last];
    for c in 0..last {
        acc[c] = acc[c].mul_add(t, sample[c], sat);
    }
    acc[last] = t.sub(t.mul(sample[last], sat), sat).max(N::ZERO);
}
