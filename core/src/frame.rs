//! A frame: the shared tables built once (the classification table, the
//! footprints, the pre-integrated segments, the light), then any number of
//! tiles (`Frame::render_tile`, the methods' stage).

use crate::classify::{segment::Segments, Classifier, Lut};
use crate::error::{check_len, Buffer, Error, Mismatch};
use crate::input::{Field, Input, Volume};
use crate::num::Num;
use crate::plan::Plan;
use crate::reconstruct::footprint;
use crate::reconstruct::occupancy::Occupancy;
use crate::reconstruct::pyramid::Tables;
use crate::scene::Method;
use crate::shade::Light;
use crate::wavelet::sparse::Sparse;

/// What a frame renders: volume samples, or the coefficients of a
/// (compressed) wavelet volume read in place, with their footprint tables.
// One per frame, never in a collection: its size does not matter.
#[allow(clippy::large_enum_variant)]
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

/// One frame of a plan over a volume: the transfer-function table and the
/// footprint tables live in the caller's `tables` buffer; tiles are rendered
/// with [`Frame::render_tile`], each into its own work buffer, in any order
/// and on any thread.
#[derive(Clone, Copy, Debug)]
pub struct Frame<'a, N> {
    pub(crate) plan: &'a Plan,
    pub(crate) source: Source<'a, N>,
    /// The transfer-function table and the light.
    pub(crate) classify: Classifier<'a, N>,
    pub(crate) footprint: &'a [N],
    /// Per-frame slice weights (see `footprint::z_table_len`).
    pub(crate) ztable: &'a [N],
    pub(crate) segments: Option<Segments<'a, N>>,
    /// Which bricks may show (with a brick summary: for ray casting with
    /// the B-splines, and the high-resolution methods without
    /// pre-integrated segments).
    pub(crate) occupancy: Option<Occupancy<'a>>,
    setup_saturations: u32,
}

impl<'a, N: Num> Frame<'a, N> {
    /// Builds the tables for `plan` into `tables`, which must hold at least
    /// `plan.memory(..)?.tables()` elements; a shorter buffer is an error
    /// that says how much is needed.
    ///
    /// ```
    /// use hisplat_core::*;
    /// let tf = TransferFunction::new(&[
    ///     ControlPoint { density: 0.0, rgb: [0.0; 3], alpha: 0.0 },
    ///     ControlPoint { density: 1.0, rgb: [1.0; 3], alpha: 0.5 },
    /// ])?;
    /// let samples = [0u8; 4 * 4 * 4];
    /// let vol = Volume::new(Samples::U8(&samples), [4, 4, 4])?;
    /// let plan = Plan::new(&Scene::new(Method::Fast, tf), vol.dims(), vol.spacing())?;
    /// let needed = plan.memory(1, 1)?.tables();
    /// let mut short = vec![0f32; needed - 1];
    /// assert_eq!(
    ///     Frame::new(&plan, vol, &mut short).err(),
    ///     Some(Error::BufferTooSmall { buffer: Buffer::Tables, needed, got: needed - 1 })
    /// );
    /// let mut tables = vec![0f32; needed];
    /// assert!(Frame::new(&plan, vol, &mut tables).is_ok());
    /// # Ok::<(), Error>(())
    /// ```
    pub fn new(plan: &'a Plan, vol: Volume<'a>, tables: &'a mut [N]) -> Result<Self, Error> {
        Self::from_input(plan, Input::Samples(vol), tables)
    }

    /// Like [`Frame::new`], for a [`Method::Raycast`] plan over a
    /// closed-form [`Field`] on the plan's box (a reference that is not
    /// limited by the samples).
    pub fn field(plan: &'a Plan, field: &'a dyn Field, tables: &'a mut [N]) -> Result<Self, Error> {
        Self::from_input(plan, Input::Field(field), tables)
    }

    /// Like [`Frame::new`], for a [`Method::Wavelet`] plan over compressed
    /// coefficients read in place (their shape must match the plan's
    /// dimensions and [`crate::Levels`]).
    pub fn wavelet(plan: &'a Plan, coeffs: Sparse<'a>, tables: &'a mut [N]) -> Result<Self, Error> {
        Self::from_input(plan, Input::Coeffs(coeffs), tables)
    }

    /// A frame of `plan` over any [`Input`]: samples for every method but
    /// wavelet splatting, a field for ray casting, coefficients for
    /// wavelet splatting — each matching the plan's volume.
    pub fn from_input(
        plan: &'a Plan,
        input: Input<'a>,
        tables: &'a mut [N],
    ) -> Result<Self, Error> {
        let method = plan.scene.method;
        match input {
            Input::Samples(vol) => {
                if vol.dims() != plan.dims || vol.spacing() != plan.spacing {
                    return Err(Error::Mismatch(Mismatch::VolumeAndPlan));
                }
                if matches!(method, Method::Wavelet(_)) {
                    return Err(Error::Mismatch(Mismatch::WaveletNeedsCoefficients));
                }
            }
            Input::Field(_) if !matches!(method, Method::Raycast { .. }) => {
                return Err(Error::Mismatch(Mismatch::FieldNeedsRaycast));
            }
            Input::Field(_) => {}
            Input::Coeffs(coeffs) => {
                let same_levels = match method {
                    Method::Wavelet(l) => {
                        l.wavelet == coeffs.wavelet() && l.levels == coeffs.levels()
                    }
                    _ => false,
                };
                // The coefficients cover the plan's box, padded.
                let padded = plan.pyramid.as_ref().map(|p| p.dims());
                if !same_levels || Some(coeffs.dims()) != padded {
                    return Err(Error::Mismatch(Mismatch::CoefficientsAndPlan));
                }
            }
        }
        Self::build(plan, input, tables)
    }

    fn build(plan: &'a Plan, input: Input<'a>, tables: &'a mut [N]) -> Result<Self, Error> {
        let mem = plan.memory(1, 1)?;
        check_len(Buffer::Tables, mem.tables(), tables.len())?;
        let (lut_buf, rest) = tables.split_at_mut(mem.lut);
        let (fp, rest) = rest.split_at_mut(mem.footprint);
        let (seg_buf, rest) = rest.split_at_mut(mem.segments);
        let pyr_buf = &mut rest[..mem.pyramid];
        let mut sat = 0;
        let s = &plan.scene;
        let slab_len = match s.method {
            Method::Raycast { step } => step,
            _ => plan.slab_len(),
        };
        // Unshaded high-resolution sheets composite premultiplied colour
        // straight from the table.
        // (A projection looks up plain colours at the end.)
        let premultiplied = plan.colour()
            && s.shading.is_none()
            && s.preintegration.is_none()
            && s.method.sheets()
            && plan.projection().is_none();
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
            Method::Raycast { .. } => {}
            Method::Standard { .. } => footprint::build_view_footprint(plan, fp, &mut sat),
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
            // Projections are not lit.
            _ if plan.projection().is_some() => None,
            (Some(sh), true) => Some(Light::new(plan, sh, &mut sat)),
            _ => None,
        };
        let source = match (input, &plan.pyramid, &s.method) {
            (Input::Samples(vol), ..) => Source::Samples(vol),
            (Input::Field(field), ..) => Source::Field(field),
            (Input::Coeffs(coeffs), Some(shape), Method::Wavelet(lv)) => {
                let bank = lv.wavelet.bank();
                let tables = Tables::build(shape, &bank, fp, pyr_buf, &mut sat);
                Source::Wavelet { coeffs, tables }
            }
            (Input::Coeffs(_), ..) => return Err(Error::Mismatch(Mismatch::CoefficientsAndPlan)),
        };
        // Which bricks may show, when a summary can bound the sheets.
        // (A core built without `skip-empty` leaves the skipping out.)
        let bricks = match source {
            Source::Samples(vol)
                if cfg!(feature = "skip-empty")
                    && vol.boundary() == crate::input::Boundary::Zero =>
            {
                vol.bricks()
            }
            // Its summary already covers the periodic reach; it bounds the
            // whole reconstruction, not fewer levels or one band.
            Source::Wavelet { coeffs, .. }
                if cfg!(feature = "skip-empty")
                    && plan
                        .pyramid
                        .is_some_and(|p| p.approx && p.first == 0 && p.fin == p.levels) =>
            {
                coeffs.bricks()
            }
            _ => None,
        };
        // A projection shows densities whatever their opacity: no brick is
        // transparent to it.
        let bricks = bricks.filter(|_| plan.projection().is_none());
        let occupancy = bricks.and_then(|b| match s.method {
            Method::Raycast { .. } => Occupancy::for_rays(plan, b, lut.visible()),
            // A segment reaches from one plane's density to the next: only
            // the densities below the visible range bound it.
            m if m.sheets() => Occupancy::new(plan, b, lut.visible(), fp).map(|o| {
                if segments.is_some() {
                    o.below_only()
                } else {
                    o
                }
            }),
            _ => None,
        });
        Ok(Frame {
            plan,
            source,
            occupancy,
            classify: Classifier { lut, light },
            footprint: fp,
            ztable: zt,
            segments,
            setup_saturations: sat,
        })
    }

    /// Which bricks may show: `None` without a summary, and always in a core
    /// built without `skip-empty` (whose skipping code is then left out).
    #[inline(always)]
    pub(crate) fn occupancy(&self) -> Option<&Occupancy<'a>> {
        self.occupancy
            .as_ref()
            .filter(|_| cfg!(feature = "skip-empty"))
    }

    /// The plan.
    pub fn plan(&self) -> &'a Plan {
        self.plan
    }

    /// Saturations while building the tables.
    pub fn setup_saturations(&self) -> u32 {
        self.setup_saturations
    }
}
