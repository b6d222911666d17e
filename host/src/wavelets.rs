//! Whole-volume wavelet work on the host: transforms and compression with
//! the measured reconstruction error.

use crate::budget;
use crate::error::{Error, Result};
use hisplat_core::coarse::Coarse;
use hisplat_core::compress::{keep_fraction, threshold, BasisMax, Compression};
use hisplat_core::order::{Entry, Order};
use hisplat_core::sparse::{encode, encoded_len, Sparse};
use hisplat_core::wavelet::{decompose, recompose, scratch_len, Wavelet};
use hisplat_core::{Bricks, Input, Method, Plan, Splat, BRICK, REACH};
use serde::Serialize;

/// A wavelet family by its CLI name.
pub fn parse_wavelet(s: &str) -> Result<Wavelet> {
    Ok(match s {
        "haar" => Wavelet::Haar,
        "daub4" => Wavelet::Daub4,
        "bspline2" => Wavelet::BSpline2,
        "bspline3" => Wavelet::BSpline3,
        "bspline4" => Wavelet::BSpline4,
        _ => {
            return Err(Error::usage(format!(
                "unknown wavelet `{s}` (haar, daub4, bspline2, bspline3, bspline4)"
            )))
        }
    })
}

/// The name [`parse_wavelet`] reads.
pub fn wavelet_name(w: Wavelet) -> &'static str {
    match w {
        Wavelet::Haar => "haar",
        Wavelet::Daub4 => "daub4",
        Wavelet::BSpline2 => "bspline2",
        Wavelet::BSpline3 => "bspline3",
        Wavelet::BSpline4 => "bspline4",
    }
}

/// The kernel whose splats reconstruct what a family's scaling
/// coefficients describe: its scaling function — the box for Haar, the
/// centred B-spline of order m for the B-spline wavelets (tent, quadratic,
/// cubic). Daubechies' D4 scaling function has no closed form and is not
/// symmetric; the tent (the same support width, 2 samples, centred) stands
/// in for it.
pub fn matched_kernel(w: Wavelet) -> hisplat_core::Kernel {
    use hisplat_core::Kernel;
    match w {
        Wavelet::Haar => Kernel::Box,
        Wavelet::Daub4 | Wavelet::BSpline2 => Kernel::Tent,
        Wavelet::BSpline3 => Kernel::Quadratic,
        Wavelet::BSpline4 => Kernel::Cubic,
    }
}

/// A number of decomposition levels, or `auto`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LevelCount {
    /// The most levels the volume allows ([`LevelCount::resolve`]).
    Auto,
    /// Exactly this many.
    Exactly(u32),
}

impl std::str::FromStr for LevelCount {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "auto" => Ok(LevelCount::Auto),
            n => n
                .parse()
                .map(LevelCount::Exactly)
                .map_err(|_| format!("`{n}` is neither a number of levels nor `auto`")),
        }
    }
}

/// Fewest samples the coarsest band keeps along every axis under `auto`:
/// coarser bands are shorter than the B-spline and Daubechies filters, so
/// the periodic transform would wrap them around the volume.
pub const COARSEST: usize = 8;

impl LevelCount {
    /// The levels for a volume of `dims`: `auto` is the deepest level
    /// (at least one, at most the core's limit) whose coarsest band keeps
    /// [`COARSEST`] samples along every axis — after padding each axis to a
    /// multiple of 2^levels when `padded` (compression pads), or among the
    /// levels that divide every axis when not (the plain transform).
    pub fn resolve(self, dims: [usize; 3], padded: bool) -> u32 {
        let ok = |l: u32| {
            dims.iter().all(|&d| {
                let step = 1usize << l;
                d.div_ceil(step) >= COARSEST && (padded || d % step == 0)
            })
        };
        match self {
            LevelCount::Exactly(n) => n,
            LevelCount::Auto => (1..=hisplat_core::compress::MAX_LEVELS as u32)
                .take_while(|&l| ok(l))
                .last()
                .unwrap_or(1),
        }
    }
}

impl std::fmt::Display for LevelCount {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LevelCount::Auto => write!(f, "auto"),
            LevelCount::Exactly(n) => write!(f, "{n}"),
        }
    }
}

/// Forward (`inverse = false`) or inverse transform of a whole volume.
pub fn transform(
    dims: [usize; 3],
    data: &[f64],
    w: Wavelet,
    levels: u32,
    inverse: bool,
) -> Result<Vec<f64>> {
    let need = budget::bytes(data.len(), 8).zip(budget::bytes(scratch_len(dims), 8));
    budget::check(
        format!("a transform of {}x{}x{}", dims[0], dims[1], dims[2]),
        need.and_then(|(a, b)| a.checked_add(b)),
    )?;
    let mut out = data.to_vec();
    let mut scratch = vec![0.0; scratch_len(dims)];
    let r = if inverse {
        recompose(w, &mut out, dims, levels, &mut scratch, &mut 0)
    } else {
        decompose(w, &mut out, dims, levels, &mut scratch, &mut 0)
    };
    r.map_err(|e| {
        Error::usage(format!(
            "wavelet transform of a {}x{}x{} volume: {e}",
            dims[0], dims[1], dims[2]
        ))
    })?;
    Ok(out)
}

/// How to drop coefficients.
#[derive(Clone, Copy, Debug)]
pub enum Drop {
    /// Drop details with `|d| < t`.
    Threshold(f64),
    /// Keep at most this fraction of all coefficients.
    Keep(f64),
}

/// What a compression did.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Report {
    /// Coefficients kept (approximation included).
    pub kept: usize,
    /// All coefficients.
    pub total: usize,
    /// `kept / total`.
    pub retained: f64,
    /// L∞ bound of the dropped part.
    pub linf_bound: f64,
    /// Measured mean absolute reconstruction error (density units).
    pub mean_abs_error: f64,
    /// Measured largest absolute reconstruction error.
    pub max_abs_error: f64,
    /// Size of the compressed file in bytes.
    pub bytes: usize,
}

/// Compresses a volume: transform, drop, encode (`.hwv` bytes), and measure
/// the reconstruction from exactly what was encoded.
pub fn compress(
    dims: [usize; 3],
    data: &[f64],
    w: Wavelet,
    levels: u32,
    how: Drop,
) -> Result<(Vec<u8>, Report)> {
    compress_with(dims, data, w, levels, how, &|_| {})
}

/// The stages of [`compress_with`], in order.
pub const STAGES: [&str; 4] = ["transform", "drop", "encode", "measure"];

/// [`compress`], calling `done(stage)` after each of [`STAGES`] (for a
/// progress bar: large volumes take seconds).
pub fn compress_with(
    dims: [usize; 3],
    data: &[f64],
    w: Wavelet,
    levels: u32,
    how: Drop,
    done: &dyn Fn(&str),
) -> Result<(Vec<u8>, Report)> {
    // Any size: transformed at the dimensions padded to multiples of
    // 2^levels, the samples beyond the volume zero (its box is recorded).
    let volume = dims;
    if dims.iter().try_fold(1usize, |a, &d| a.checked_mul(d)) != Some(data.len()) {
        return Err(Error::usage(format!(
            "{} values for a {}x{}x{} volume",
            data.len(),
            dims[0],
            dims[1],
            dims[2]
        )));
    }
    let dims = hisplat_core::wavelet::padded(volume, levels)
        .ok_or_else(|| Error::usage("the padded wavelet volume overflows"))?;
    let padded_data;
    let data_p: &[f64] = if dims == volume {
        data
    } else {
        padded_data = pad(volume, data, dims)?;
        &padded_data
    };
    let mut c = transform(dims, data_p, w, levels, false)?;
    done(STAGES[0]);
    let mut scratch = vec![0.0; 2 * dims.iter().copied().max().unwrap_or(0)];
    let basis = BasisMax::new(w, dims, levels, &mut scratch)?;
    let stats: Compression = match how {
        Drop::Threshold(t) => threshold(&mut c, &basis, t),
        Drop::Keep(f) => keep_fraction(&mut c, &basis, f),
    }?;
    done(STAGES[1]);
    // What is stored is f32.
    let stored: Vec<f32> = c.iter().map(|&v| v as f32).collect();
    let mut bytes = vec![0u8; encoded_len(&stored)];
    let n = encode(&stored, dims, w, levels, &mut bytes)?;
    bytes.truncate(n);
    if dims != volume {
        bytes.extend_from_slice(BOX_MARK);
        for d in volume {
            bytes.extend_from_slice(&(d as u32).to_le_bytes());
        }
    }
    let n = bytes.len();
    done(STAGES[2]);
    let back = decode(&bytes)?.1;
    let (mut sum, mut max) = (0.0, 0.0f64);
    for (a, b) in back.iter().zip(data) {
        let e = (a - b).abs();
        sum += e;
        max = max.max(e);
    }
    let report = Report {
        kept: stats.kept,
        total: stats.total,
        retained: stats.retained(),
        linf_bound: stats.linf_bound,
        mean_abs_error: sum / data.len().max(1) as f64,
        max_abs_error: max,
        bytes: n,
    };
    done(STAGES[3]);
    Ok((bytes, report))
}

/// Marks the trailer after a `.hwv`'s entries that records the volume's
/// own box when its coefficients cover it padded: `HWVB` and three u32
/// (little-endian). Readers that do not know it (older builds, the
/// firmware) see the padded volume; the entries are unchanged.
const BOX_MARK: &[u8; 4] = b"HWVB";

/// Marks the trailer that records the volume's spacing when it is not one
/// unit along every axis: `HWVS` and three f64 (little-endian), after the
/// box's trailer (so readers that know only the box still find it first).
const SPACING_MARK: &[u8; 4] = b"HWVS";

/// Marks the trailer that stores the brick summary of the volume the
/// coefficients reconstruct ([`reconstruction_bricks`] over the box):
/// `HWVK`, a u32 count of bricks, then `[min, max]` per brick as two f32
/// (little-endian), x fastest. Written last, so readers that stop at it
/// have read the box and the spacing already. Trusted like the
/// coefficients: a frame skips what it says cannot show.
const BRICKS_MARK: &[u8; 4] = b"HWVK";

/// The trailers after a `.hwv`'s entries: each mark and its payload, up to
/// the first unknown or short one.
fn trailers(bytes: &[u8]) -> Result<Vec<(&[u8], &[u8])>> {
    let mut at = Sparse::parse(bytes)?.entries_end();
    let mut found = Vec::new();
    while let Some(mark) = bytes.get(at..at + 4) {
        let len = match mark {
            m if m == BOX_MARK => 12,
            m if m == SPACING_MARK => 24,
            m if m == BRICKS_MARK => match bytes.get(at + 4..at + 8) {
                Some(n) => {
                    let n = u32::from_le_bytes([n[0], n[1], n[2], n[3]]) as usize;
                    n.saturating_mul(8).saturating_add(4)
                }
                None => break,
            },
            _ => break,
        };
        let Some(payload) = bytes.get(at + 4..at + 4 + len) else {
            break;
        };
        found.push((mark, payload));
        at += 4 + len;
    }
    Ok(found)
}

/// The default window of a band-pass render of detail level `band` (0
/// coarsest): `±` the 99th percentile, over the band's stored
/// coefficients, of the largest value each adds to the volume (`k_max |c|`,
/// the compression's own bound) — zero at 0.5 of a symmetric diverging
/// table; the few beyond it saturate its ends instead of squeezing the
/// rest towards the clear middle (the largest is 1.6-2.1x the percentile
/// in every band of the MNI head at 5 % kept and of the phantom).
/// An empty band gets `±1` (its frame is clear).
pub fn band_window(c: &Sparse, band: u32) -> Result<[f32; 2]> {
    let dims = c.dims();
    let levels = c.levels();
    let longest = dims.iter().copied().max().unwrap_or(0);
    let basis = BasisMax::new(c.wavelet(), dims, levels, &mut vec![0.0; 2 * longest])?;
    let depth = levels.saturating_sub(band);
    let mut peaks: Vec<f64> = c
        .entries()
        .filter(|&(i, _)| basis.band(i).is_some_and(|(d, _)| d == depth))
        .map(|(i, v)| basis.k_max(i) * f64::from(v.abs()))
        .filter(|p| p.is_finite() && *p > 0.0)
        .collect();
    peaks.sort_by(f64::total_cmp);
    let w = match peaks.len() {
        0 => 1.0,
        n => peaks[(n - 1) * 99 / 100] as f32,
    };
    Ok([-w, w])
}

/// The box of the volume a `.hwv` holds: the recorded one, else the
/// coefficients' dimensions.
pub fn volume_box(bytes: &[u8]) -> Result<[usize; 3]> {
    let s = Sparse::parse(bytes)?;
    let Some((_, t)) = trailers(bytes)?.into_iter().find(|(m, _)| *m == BOX_MARK) else {
        return Ok(s.dims());
    };
    let d = |k: usize| u32::from_le_bytes([t[k], t[k + 1], t[k + 2], t[k + 3]]) as usize;
    let b = [d(0), d(4), d(8)];
    if hisplat_core::wavelet::padded(b, s.levels()) != Some(s.dims()) {
        return Err(Error::usage(format!(
            "a .hwv box {b:?} that its {:?} coefficients do not pad",
            s.dims()
        )));
    }
    Ok(b)
}

/// The spacing of the volume a `.hwv` holds: the recorded one, else one
/// unit along every axis (files written before it was recorded, or of
/// unit spacing).
pub fn volume_spacing(bytes: &[u8]) -> Result<[f64; 3]> {
    let found = trailers(bytes)?;
    let Some((_, t)) = found.into_iter().find(|(m, _)| *m == SPACING_MARK) else {
        return Ok([1.0; 3]);
    };
    let v: [f64; 3] = core::array::from_fn(|i| {
        let b: [u8; 8] = t[8 * i..8 * i + 8].try_into().unwrap_or([0; 8]);
        f64::from_le_bytes(b)
    });
    if v.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
        return Err(Error::usage(format!(
            "a .hwv spacing {v:?}: every component must be finite and positive"
        )));
    }
    Ok(v)
}

/// Appends the brick summary of what `bytes`' coefficients reconstruct
/// over their box (after every other trailer: call it last), so that a
/// render skips empty space from its first frame instead of synthesising
/// the whole volume for the summary first.
pub fn with_bricks(bytes: &mut Vec<u8>) -> Result<()> {
    let summary = reconstruction_bricks(&Sparse::parse(bytes)?, volume_box(bytes)?)?;
    bytes.extend_from_slice(BRICKS_MARK);
    bytes.extend_from_slice(&(summary.len() as u32).to_le_bytes());
    for r in summary.iter().flatten() {
        bytes.extend_from_slice(&r.to_le_bytes());
    }
    Ok(())
}

/// The brick summary a `.hwv` stores, if it stores one.
pub fn stored_bricks(bytes: &[u8]) -> Result<Option<Vec<[f32; 2]>>> {
    let found = trailers(bytes)?;
    let Some((_, t)) = found.into_iter().find(|(m, _)| *m == BRICKS_MARK) else {
        return Ok(None);
    };
    let f = |k: usize| f32::from_le_bytes([t[k], t[k + 1], t[k + 2], t[k + 3]]);
    Ok(Some(
        (0..(t.len() - 4) / 8)
            .map(|i| [f(4 + 8 * i), f(8 + 8 * i)])
            .collect(),
    ))
}

/// Records `spacing` in a `.hwv` byte image (nothing for unit spacing).
pub fn with_spacing(bytes: &mut Vec<u8>, spacing: [f64; 3]) {
    if spacing != [1.0; 3] {
        bytes.extend_from_slice(SPACING_MARK);
        for v in spacing {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
}

/// `data` (x fastest, `dims`) inside a zero volume of `to`.
fn pad(dims: [usize; 3], data: &[f64], to: [usize; 3]) -> Result<Vec<f64>> {
    let n = to.iter().try_fold(1usize, |a, &d| a.checked_mul(d));
    budget::check(
        format!("a {}x{}x{} padded volume", to[0], to[1], to[2]),
        n.and_then(|n| budget::bytes(n, 8)),
    )?;
    let mut out = vec![0.0; n.unwrap_or(0)];
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            let src = dims[0] * (y + dims[1] * z);
            let dst = to[0] * (y + to[1] * z);
            out[dst..dst + dims[0]].copy_from_slice(&data[src..src + dims[0]]);
        }
    }
    Ok(out)
}

/// Reconstructs the volume a `.hwv` byte image holds (its own box).
pub fn decode(bytes: &[u8]) -> Result<([usize; 3], Vec<f64>)> {
    let s = Sparse::parse(bytes)?;
    let dims = s.dims();
    let inner = volume_box(bytes)?;
    let n = dims.iter().try_fold(1usize, |a, &d| a.checked_mul(d));
    // The coefficients, their synthesis and its scratch.
    let need = n.and_then(|n| budget::bytes(n, 16));
    budget::check(
        format!("a {}x{}x{} wavelet volume", dims[0], dims[1], dims[2]),
        need,
    )?;
    let mut c = vec![0.0f64; n.unwrap_or(0)];
    s.decode_into(&mut c, &mut 0)?;
    let full = transform(dims, &c, s.wavelet(), s.levels(), true)?;
    if inner == dims {
        return Ok((dims, full));
    }
    let mut out = Vec::with_capacity(inner.iter().product());
    for z in 0..inner[2] {
        for y in 0..inner[1] {
            let at = dims[0] * (y + dims[1] * z);
            out.extend_from_slice(&full[at..at + inner[0]]);
        }
    }
    Ok((inner, out))
}

/// A wavelet volume's caches for a plan's slicing axis, built once for
/// any number of frames of the same plan: its coefficients sorted
/// ([`Order`]: the planes find theirs without a search; the same bytes),
/// the bands above the finest few synthesised into a grid ([`Coarse`]:
/// the planes read its slices instead of combining and synthesising those
/// bands, each tile again; the same image to rounding), and optionally the
/// brick summary of the reconstruction (empty space skipped; the same
/// bytes). MNI head at 5 % kept (lateral, 256², two threads): the order
/// takes a frame from 4.7 s to 0.48 s, the grid of all but the finest
/// level on to 0.37 s, the summary to about 0.1 s.
#[derive(Default)]
pub struct Caches {
    entries: Vec<Entry>,
    starts: Vec<u32>,
    coarse: Vec<f32>,
    /// The brick summary of the reconstruction, when asked for (the
    /// volume's, not the axis's: built once).
    bricks: Vec<[f32; 2]>,
}

impl Caches {
    /// `input` with the caches `plan` reads built and attached (unchanged
    /// when they are attached already, or when it reads none): the finest
    /// `sparse` kept levels stay coefficients, the coarser ones are
    /// synthesised into a grid (none with `sparse` at least the levels
    /// kept; `auto`: the fewest levels whose grid takes at most a quarter
    /// of the memory budget); with `skip` the brick summary of what it
    /// reconstructs ([`reconstruction_bricks`]) unless one is attached.
    pub fn attach<'a>(
        &'a mut self,
        plan: &Plan,
        input: Input<'a>,
        skip: bool,
        sparse: LevelCount,
    ) -> Result<Input<'a>> {
        let (Input::Coeffs(c), Method::Wavelet(lv)) = (input, plan.scene().method) else {
            return Ok(input);
        };
        let axis = plan.axes().a;
        if plan.scene().splat != Splat::Separable || c.order(axis).is_some() {
            return Ok(input);
        }
        let (ne, ns) = Order::lens(&c, axis);
        let kept = c.levels().saturating_sub(lv.lod_drop);
        let fits = |g: u32| {
            Coarse::lens(&c, g).is_ok_and(|(v, s)| {
                budget::bytes(v.saturating_add(s), 4).is_some_and(|b| b <= budget::get() / 4)
            })
        };
        let sparse = match sparse {
            LevelCount::Exactly(n) => n,
            LevelCount::Auto => (0..kept).find(|&n| fits(kept - n)).unwrap_or(kept),
        };
        // A band-pass render keeps no approximation to stand in for.
        let grid = (lv.band.is_none() && sparse < kept).then(|| kept - sparse);
        let (nv, nsc) = match grid {
            Some(g) => Coarse::lens(&c, g)?,
            None => (0, 0),
        };
        let need = [
            budget::bytes(ne, std::mem::size_of::<Entry>()),
            budget::bytes(ns, 4),
            budget::bytes(nv.saturating_add(nsc), 4),
        ]
        .into_iter()
        .try_fold(0u64, |a, b| b.and_then(|b| a.checked_add(b)));
        budget::check("the wavelet volume sorted and its coarse levels", need)?;
        self.entries = vec![Entry::default(); ne];
        self.starts = vec![0; ns];
        let order = Order::build(&c, axis, &mut self.entries, &mut self.starts)?;
        let mut c = c.with_order(order)?;
        // The summary bounds the whole reconstruction: a render that drops
        // levels or keeps one band reconstructs something else.
        let whole = lv.band.is_none() && lv.lod_drop == 0;
        let coarse = match grid {
            Some(g) => {
                self.coarse = vec![0.0; nv];
                let mut scratch = vec![0.0; nsc];
                Some(Coarse::build(&c, g, axis, &mut self.coarse, &mut scratch)?)
            }
            None => None,
        };
        if skip && whole && c.bricks().is_none() {
            // A grid of every level is the volume itself: summarised as it is.
            self.bricks = match coarse.filter(|g| g.grid() == c.levels()) {
                Some(g) => summary(c.dims(), plan.dims(), |p| g.value(p)),
                None => reconstruction_bricks(&c, plan.dims())?,
            };
            c = c.with_bricks(Bricks::view(&self.bricks, plan.dims())?);
        }
        match coarse {
            Some(g) => Ok(c.with_coarse(g)?.into()),
            None => Ok(c.into()),
        }
    }
}

/// What rounding can move a reconstructed density between the whole
/// volume's f32 synthesis and wavelet splatting's (f32, or Q15.16: four
/// levels of filters, 2⁻¹⁷ a product): far below this.
const SYNTHESIS_ROUNDING: f32 = 2e-3;

/// The brick summary ([`Bricks::view`]) of the volume `c` reconstructs,
/// over the box `dims` it renders: each brick's range over its voxels
/// and [`REACH`] around read periodically — past the box the pad, past
/// the pad the opposite face, as wavelet splatting's kernels see them —
/// widened by 2e-3 (the synthesis's rounding). Frames over `c` then skip what the
/// transfer function makes transparent (the same image). Needs the whole
/// volume synthesised once (4 bytes a voxel, twice, while it is built).
pub fn reconstruction_bricks(c: &Sparse, dims: [usize; 3]) -> Result<Vec<[f32; 2]>> {
    let (nv, ns) = Coarse::lens(c, c.levels())?;
    let need = budget::bytes(nv.saturating_add(ns), 4);
    budget::check("the wavelet volume synthesised for its brick summary", need)?;
    let mut full = vec![0f32; nv];
    Coarse::build(c, c.levels(), 2, &mut full, &mut vec![0f32; ns])?;
    let pd = c.dims();
    Ok(summary(pd, dims, |[x, y, z]| {
        full[x + pd[0] * (y + pd[1] * z)]
    }))
}

/// The summary of [`reconstruction_bricks`] over the box `dims` of a
/// periodic volume of `pd` whose voxel `p` is `at(p)`.
fn summary(pd: [usize; 3], dims: [usize; 3], at: impl Fn([usize; 3]) -> f32) -> Vec<[f32; 2]> {
    let count = dims.map(|n| n.div_ceil(BRICK));
    // One axis at a time: the range over each brick's window along x for
    // every row, then along y, then z (ranges of ranges are ranges).
    let window = |b: usize, n: usize| {
        let lo = (b * BRICK) as i64 - REACH as i64;
        (lo..lo + (BRICK + 2 * REACH) as i64).map(move |p| p.rem_euclid(n as i64) as usize)
    };
    let fold = |r: [f32; 2], v: [f32; 2]| [r[0].min(v[0]), r[1].max(v[1])];
    let empty = [f32::INFINITY, f32::NEG_INFINITY];
    let mut along_x = vec![empty; count[0] * pd[1] * pd[2]];
    let mut row = vec![0f32; pd[0]];
    for (yz, out) in along_x.chunks_exact_mut(count[0]).enumerate() {
        for (x, v) in row.iter_mut().enumerate() {
            *v = at([x, yz % pd[1], yz / pd[1]]);
        }
        for (bx, o) in out.iter_mut().enumerate() {
            *o = window(bx, pd[0]).fold(empty, |r, x| fold(r, [row[x]; 2]));
        }
    }
    let mut along_y = vec![empty; count[0] * count[1] * pd[2]];
    for z in 0..pd[2] {
        for by in 0..count[1] {
            for bx in 0..count[0] {
                along_y[bx + count[0] * (by + count[1] * z)] = window(by, pd[1])
                    .fold(empty, |r, y| {
                        fold(r, along_x[bx + count[0] * (y + pd[1] * z)])
                    });
            }
        }
    }
    let mut out = vec![empty; Bricks::len(dims)];
    for bz in 0..count[2] {
        for by in 0..count[1] {
            for bx in 0..count[0] {
                let r = window(bz, pd[2]).fold(empty, |r, z| {
                    fold(r, along_y[bx + count[0] * (by + count[1] * z)])
                });
                out[bx + count[0] * (by + count[1] * bz)] =
                    [r[0] - SYNTHESIS_ROUNDING, r[1] + SYNTHESIS_ROUNDING];
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `--levels auto` by hand: the MNI head (197 x 233 x 189) padded
    /// keeps ceil(189 / 16) = 12 >= 8 samples at four levels and 6 at
    /// five; 41³ keeps 11 at two, 6 at three; unpadded, 64 x 64 x 48
    /// stops at two (48 / 8 = 6 < 8) and 7³ still gets one.
    #[test]
    fn auto_levels_keep_eight_coarse_samples() {
        let auto = LevelCount::Auto;
        assert_eq!(auto.resolve([197, 233, 189], true), 4);
        assert_eq!(auto.resolve([41; 3], true), 2);
        assert_eq!(auto.resolve([64, 64, 48], false), 2);
        assert_eq!(auto.resolve([64, 64, 50], false), 1);
        assert_eq!(auto.resolve([1 << 20; 3], true), 16);
        assert_eq!(auto.resolve([7; 3], true), 1);
        assert_eq!(LevelCount::Exactly(5).resolve([7; 3], true), 5);
        assert_eq!("auto".parse(), Ok(auto));
        assert_eq!("3".parse(), Ok(LevelCount::Exactly(3)));
        // What clap prints as the default parses back to it.
        for c in [auto, LevelCount::Exactly(3)] {
            assert_eq!(c.to_string().parse(), Ok(c));
        }
        assert!("three".parse::<LevelCount>().is_err());
    }
    use crate::phantom;

    #[test]
    fn compression_reports_its_stages_in_order() {
        let p = phantom::ripples(8);
        let data: Vec<f64> = p.data.iter().map(|&v| v as f64).collect();
        let seen = std::cell::RefCell::new(Vec::new());
        let done = |s: &str| seen.borrow_mut().push(s.to_string());
        compress_with(p.dims, &data, Wavelet::Haar, 1, Drop::Keep(0.5), &done).unwrap();
        assert_eq!(*seen.borrow(), STAGES.map(String::from).to_vec());
    }

    #[test]
    fn compression_error_stays_within_its_bound() {
        let p = phantom::ripples(32);
        let data: Vec<f64> = p.data.iter().map(|&v| v as f64).collect();
        for w in [Wavelet::Haar, Wavelet::BSpline2, Wavelet::BSpline4] {
            let (_, exact) = compress(p.dims, &data, w, 3, Drop::Threshold(0.0)).unwrap();
            // Only the f32 storage separates it from the original.
            assert!(exact.max_abs_error < 1e-6, "{w:?}: {exact:?}");
            for how in [Drop::Threshold(0.01), Drop::Keep(0.05)] {
                let (bytes, r) = compress(p.dims, &data, w, 3, how).unwrap();
                assert!(
                    r.max_abs_error <= r.linf_bound + 1e-6,
                    "{w:?} {how:?}: {r:?}"
                );
                assert_eq!(bytes.len(), r.bytes);
                if let Drop::Keep(f) = how {
                    assert!(r.retained <= f, "{r:?}");
                }
            }
        }
        // Any size compresses (padded) and decodes to its own box; data of
        // the wrong length are refused.
        let (bytes, _) = compress(
            [41; 3],
            &vec![0.5; 41 * 41 * 41],
            Wavelet::Haar,
            2,
            Drop::Keep(0.1),
        )
        .unwrap();
        assert_eq!(decode(&bytes).unwrap().0, [41; 3]);
        assert!(compress([41; 3], &[0.0; 10], Wavelet::Haar, 2, Drop::Keep(0.1)).is_err());
    }
}
