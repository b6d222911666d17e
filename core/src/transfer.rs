//! Transfer function: density → (colour, extinction), and its lookup table.

use crate::error::Error;
use crate::num::Num;

/// Maximum number of control points.
pub const MAX_POINTS: usize = 16;

/// Largest extinction per unit length: `alpha = 1` maps here (`20 ln 2`, an
/// optical depth at which one unit of material lets through `2^-20`).
pub const TAU_MAX: f64 = 20.0 * core::f64::consts::LN_2;

/// One control point.
#[derive(Clone, Copy, PartialEq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ControlPoint {
    /// Density in `[0, 1]`.
    pub density: f32,
    /// Emitted colour (linear RGB in `[0, 1]`), per unit opacity.
    pub rgb: [f32; 3],
    /// Opacity of a slab one world unit thick, in `[0, 1]`.
    pub alpha: f32,
}

/// A piecewise-linear transfer function (VTK's unit-distance convention).
#[derive(Clone, Debug, PartialEq)]
pub struct TransferFunction {
    points: heapless::Vec<ControlPoint, MAX_POINTS>,
}

impl TransferFunction {
    /// From control points, densities ascending (equal densities make a
    /// step).
    pub fn new(points: &[ControlPoint]) -> Result<Self, Error> {
        if points.is_empty() || points.len() > MAX_POINTS {
            return Err(Error::BadTransferFunction);
        }
        let in01 = |v: f32| (0.0..=1.0).contains(&v);
        let mut prev = 0.0f32;
        for p in points {
            if !in01(p.density) || !in01(p.alpha) || !p.rgb.iter().all(|&c| in01(c)) {
                return Err(Error::BadTransferFunction);
            }
            if p.density < prev {
                return Err(Error::BadTransferFunction);
            }
            prev = p.density;
        }
        let mut v = heapless::Vec::new();
        for p in points {
            // Capacity checked above.
            let _ = v.push(*p);
        }
        Ok(TransferFunction { points: v })
    }

    /// The control points.
    pub fn points(&self) -> &[ControlPoint] {
        &self.points
    }

    /// `(r, g, b, alpha)` at density `d` (clamped to the end points).
    pub fn eval(&self, d: f64) -> [f64; 4] {
        let p = &self.points;
        let get = |c: &ControlPoint| {
            [
                c.rgb[0] as f64,
                c.rgb[1] as f64,
                c.rgb[2] as f64,
                c.alpha as f64,
            ]
        };
        if d <= p[0].density as f64 {
            return get(&p[0]);
        }
        for w in p.windows(2) {
            let (a, b) = (w[0].density as f64, w[1].density as f64);
            if d <= b {
                if b <= a {
                    return get(&w[1]);
                }
                let t = (d - a) / (b - a);
                let (ca, cb) = (get(&w[0]), get(&w[1]));
                return core::array::from_fn(|i| ca[i] + t * (cb[i] - ca[i]));
            }
        }
        get(&p[p.len() - 1])
    }

    /// Extinction per world unit at density `d`: `-ln(1 - alpha)`.
    pub fn extinction(&self, d: f64) -> f64 {
        alpha_to_tau(self.eval(d)[3])
    }
}

/// `-ln(1 - alpha)`, with alpha = 1 mapped to [`TAU_MAX`].
pub fn alpha_to_tau(alpha: f64) -> f64 {
    if !(alpha > 0.0) {
        return 0.0;
    }
    let tau = -libm::log1p(-alpha);
    if tau < TAU_MAX {
        tau
    } else {
        TAU_MAX
    }
}

/// Lookup table: `len` rows of [`Lut::channels`] values, density `i/(len-1)`.
///
/// With colour a row is `[c_r, c_g, c_b, a, tau]`, absorption-only `[a,
/// tau]`. `tau` is the extinction per world unit, `a` the opacity of one
/// full slab `1 - exp(-tau * slab_len)` — the thickness and view-angle
/// correction (§4.2.2, `t^(1/cos θ)`) baked in once per frame. When
/// `premultiplied`, `c = rgb * a` (what an unshaded sheet composites);
/// otherwise `c = rgb` (to be shaded first).
#[derive(Clone, Copy, Debug)]
pub struct Lut<'a, N> {
    rows: &'a [N],
    channels: usize,
    premultiplied: bool,
    visible: (N, N),
}

impl<'a, N: Num> Lut<'a, N> {
    /// Values per row.
    pub const fn channels(colour: bool) -> usize {
        if colour {
            5
        } else {
            2
        }
    }

    /// Fills `out` (exactly `len * channels` long) from the transfer function.
    pub fn build(
        tf: &TransferFunction,
        len: usize,
        colour: bool,
        premultiplied: bool,
        slab_len: f64,
        out: &'a mut [N],
        sat: &mut u32,
    ) -> Lut<'a, N> {
        let ch = Self::channels(colour);
        let last = (len - 1) as f64;
        for (i, row) in out.chunks_exact_mut(ch).enumerate() {
            let d = i as f64 / last;
            let v = tf.eval(d);
            let tau = alpha_to_tau(v[3]);
            let a = -libm::expm1(-tau * slab_len);
            let m = if premultiplied { a } else { 1.0 };
            let vals = [v[0] * m, v[1] * m, v[2] * m, a, tau];
            let src = if colour { &vals[..] } else { &vals[3..] };
            for (o, s) in row.iter_mut().zip(src) {
                *o = N::from_f64(*s, sat);
            }
        }
        // Densities at or below `lo` (or at or above `hi`) interpolate
        // between rows that are both transparent.
        let rows = out.len() / ch;
        let opaque = |r: &[N]| r[ch - 2] > N::ZERO || r[ch - 1] > N::ZERO;
        let first = out.chunks_exact(ch).position(opaque);
        let last = out.chunks_exact(ch).rposition(opaque);
        let density = |row: usize| row as f64 / (rows - 1) as f64;
        // The end rows extend to every density beyond them.
        let (lo, hi) = match (first, last) {
            (Some(a), Some(b)) => (
                if a == 0 { -1.0 } else { density(a - 1) },
                if b == rows - 1 { 2.0 } else { density(b + 1) },
            ),
            _ => (1.0, 0.0),
        };
        let visible = (N::from_f64(lo, sat), N::from_f64(hi, sat));
        Lut {
            rows: out,
            channels: ch,
            premultiplied,
            visible,
        }
    }

    /// `(lo, hi)`: every density `d <= lo` or `d >= hi` is transparent
    /// (`lo >= hi` when the whole table is).
    pub fn visible(&self) -> (N, N) {
        self.visible
    }

    /// Whether colours are stored premultiplied by the slab opacity.
    pub fn premultiplied(&self) -> bool {
        self.premultiplied
    }

    /// The first `C` values of the row interpolated at density `d`.
    #[inline(always)]
    pub fn lookup<const C: usize>(&self, d: N, sat: &mut u32) -> [N; C] {
        let at = self.at(d);
        core::array::from_fn(|c| at.value(c, sat))
    }

    /// The two rows around density `d`, to interpolate channel by channel
    /// (each as [`Lut::lookup`] would).
    #[inline(always)]
    pub fn at(&self, d: N) -> Between<'_, N> {
        let ch = self.channels;
        let rows = self.rows.len() / ch;
        let (i, f) = d.table_pos(rows - 1);
        Between {
            lo: &self.rows[i * ch..][..ch],
            hi: &self.rows[(i + 1) * ch..][..ch],
            f,
        }
    }

    /// Colour (zero without colour channels) and extinction at density `d`.
    #[inline(always)]
    pub fn colour_tau(&self, d: N, sat: &mut u32) -> ([N; 3], N) {
        if self.channels == 5 {
            let r: [N; 5] = self.lookup(d, sat);
            ([r[0], r[1], r[2]], r[4])
        } else {
            let r: [N; 2] = self.lookup(d, sat);
            ([N::ZERO; 3], r[1])
        }
    }
}

/// A density's place between two table rows.
pub struct Between<'a, N> {
    lo: &'a [N],
    hi: &'a [N],
    f: N,
}

impl<N: Num> Between<'_, N> {
    /// Channel `c`, interpolated.
    #[inline(always)]
    pub fn value(&self, c: usize, sat: &mut u32) -> N {
        let (lo, hi) = (self.lo[c], self.hi[c]);
        lo.lerp(hi, self.f, sat)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(d: f32, a: f32) -> ControlPoint {
        ControlPoint {
            density: d,
            rgb: [d, 1.0 - d, 0.5],
            alpha: a,
        }
    }

    #[test]
    fn validation() {
        assert!(TransferFunction::new(&[]).is_err());
        assert!(TransferFunction::new(&[pt(0.5, 0.1), pt(0.2, 0.1)]).is_err());
        assert!(TransferFunction::new(&[pt(0.5, 1.5)]).is_err());
        assert!(TransferFunction::new(&[pt(f32::NAN, 0.5)]).is_err());
        assert!(TransferFunction::new(&[pt(0.0, 0.0); 17]).is_err());
        assert!(TransferFunction::new(&[pt(0.0, 0.0); 16]).is_ok());
    }

    #[test]
    fn eval_interpolates_and_clamps() {
        let tf = TransferFunction::new(&[pt(0.2, 0.0), pt(0.6, 0.8)]).unwrap();
        assert_eq!(tf.eval(0.0)[3], 0.0);
        assert!((tf.eval(0.4)[3] - 0.4).abs() < 1e-7);
        assert!((tf.eval(1.0)[3] - 0.8).abs() < 1e-7);
        assert_eq!(alpha_to_tau(1.0), TAU_MAX);
        assert!((tf.extinction(1.0) - -libm::log(1.0 - 0.8f32 as f64)).abs() < 1e-12);
    }

    #[test]
    fn lut_hits_nodes_exactly() {
        let tf = TransferFunction::new(&[pt(0.0, 0.0), pt(1.0, 0.5)]).unwrap();
        let mut buf = [0f32; 5 * 256];
        let lut = Lut::build(&tf, 256, true, false, 2.0, &mut buf, &mut 0);
        let row: [f32; 5] = lut.lookup(f32::from_unorm8(128), &mut 0);
        let a = tf.eval(128.0 / 255.0)[3];
        let tau = alpha_to_tau(a);
        assert!((row[4] as f64 - tau).abs() < 1e-6);
        assert!((row[3] as f64 - (1.0 - (1.0 - a) * (1.0 - a))).abs() < 1e-6);
        assert!((row[0] as f64 - 128.0 / 255.0).abs() < 1e-6);
    }
}
