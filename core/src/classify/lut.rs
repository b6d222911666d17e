//! The transfer function as a lookup table in the numeric type, built once
//! per frame with the slab thickness and view-angle correction baked in.

use crate::num::Num;
use crate::scene::transfer::{alpha_to_tau, TransferFunction};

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
        if cfg!(target_os = "none") {
            // Bare metal: the smaller code (flash is the budget there).
            return core::array::from_fn(|c| at.value(c, sat));
        }
        // A loop: `array::from_fn`'s closure was left out of line in the
        // host's pixel stage (10 M instructions a frame on a head).
        let mut out = [N::ZERO; C];
        for (c, o) in out.iter_mut().enumerate() {
            *o = at.value(c, sat);
        }
        out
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
    use crate::scene::transfer::pt;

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
