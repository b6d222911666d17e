//! Classification: a density becomes premultiplied colour and opacity
//! through the transfer-function table, shaded when the scene is lit — one
//! path for every method (ray casting, standard splatting, the
//! high-resolution methods and wavelet splatting).
//!
//! Enters: a density in the numeric type and, asked for only when the
//! sample is visible and lit, its gradient. Leaves: `[r a, g a, b a, a]`
//! (or `[a]` in absorption-only mode), all zero when transparent.

mod lut;
pub(crate) mod segment;

pub(crate) use lut::Lut;

use crate::num::Num;
use crate::shade::Light;

/// How a sample's extinction becomes opacity.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Opacity<N> {
    /// A full slab's: the table's precomputed `1 - exp(-tau slab)`.
    Slab,
    /// Over this many world units: `1 - exp(-tau len)` (a ray step, a slab
    /// clipped to the box, a segment cut by a side face).
    Length(N),
}

/// The transfer-function table and the light of a frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Classifier<'a, N> {
    pub lut: Lut<'a, N>,
    pub light: Option<Light<N>>,
}

impl<N: Num> Classifier<'_, N> {
    /// Shades colour `rgb` with the gradient `g` yields, when the scene is
    /// lit (`g` is asked for only then).
    #[inline(always)]
    pub fn shade(
        &self,
        rgb: &mut [N; 3],
        g: impl FnOnce(&mut u32) -> Option<[N; 3]>,
        sat: &mut u32,
    ) {
        if let Some(light) = &self.light {
            if let Some(g) = g(sat) {
                light.apply(rgb, g, sat);
            }
        }
    }

    /// Shades premultiplied colour `rgb` of opacity `a` (a pre-integrated
    /// segment's), when the scene is lit and `g` is known.
    #[inline(always)]
    pub fn shade_premultiplied(&self, rgb: &mut [N], a: N, g: Option<[N; 3]>, sat: &mut u32) {
        if let (Some(light), Some(g)) = (&self.light, g) {
            light.apply_premultiplied(rgb, a, g, sat);
        }
    }

    /// Classifies density `d`: premultiplied `[r a, g a, b a, a]` (shaded
    /// with the gradient `g` yields, when it yields one), or `[a]` in
    /// absorption-only mode (`CH = 1`). Opacity is looked up before colour:
    /// a transparent sample is zero however it is lit, and asks for no
    /// gradient.
    #[inline(always)]
    pub fn sample<const CH: usize>(
        &self,
        d: N,
        opacity: Opacity<N>,
        g: impl FnOnce(&mut u32) -> Option<[N; 3]>,
        sat: &mut u32,
    ) -> [N; CH] {
        let mut out = [N::ZERO; CH];
        let lut = &self.lut;
        if CH == 1 {
            let [a, tau]: [N; 2] = lut.lookup(d, sat);
            out[0] = match opacity {
                Opacity::Slab => a,
                Opacity::Length(len) => over_length(tau, len, sat),
            };
            return out;
        }
        if lut.premultiplied() {
            // Unshaded colour straight from the table.
            match opacity {
                Opacity::Slab => {
                    let v: [N; 4] = lut.lookup(d, sat);
                    out[..4].copy_from_slice(&v);
                }
                Opacity::Length(len) => {
                    // Rescale the premultiplied colour to this opacity.
                    let v: [N; 5] = lut.lookup(d, sat);
                    let a = over_length(v[4], len, sat);
                    let scale = if v[3] > N::ZERO {
                        a.div(v[3], sat)
                    } else {
                        N::ZERO
                    };
                    let rgb = [v[0], v[1], v[2]].map(|c| c.mul(scale, sat));
                    out[..4].copy_from_slice(&[rgb[0], rgb[1], rgb[2], a]);
                }
            }
            return out;
        }
        let row = lut.at(d);
        let a = match opacity {
            Opacity::Slab => row.value(3, sat),
            Opacity::Length(len) => over_length(row.value(4, sat), len, sat),
        };
        if a == N::ZERO {
            return out;
        }
        let mut rgb: [N; 3] = core::array::from_fn(|c| row.value(c, sat));
        self.shade(&mut rgb, g, sat);
        out[..4].copy_from_slice(&premultiply(rgb, a, sat));
        out
    }
}

/// `1 - exp(-tau len)`.
#[inline(always)]
pub(crate) fn over_length<N: Num>(tau: N, len: N, sat: &mut u32) -> N {
    N::ONE.sub(tau.mul(len, sat).exp_neg(), sat)
}

/// `[r a, g a, b a, a]`.
#[inline(always)]
fn premultiply<N: Num>(rgb: [N; 3], a: N, sat: &mut u32) -> [N; 4] {
    [
        rgb[0].mul(a, sat),
        rgb[1].mul(a, sat),
        rgb[2].mul(a, sat),
        a,
    ]
}
