//! Compositing: samples over a pixel's accumulator front to back, the warp
//! that carries a sheet into the tile, and a finished pixel's colour.
//!
//! Enters: premultiplied samples per pixel. Leaves: linear colour with the
//! background composited behind.

pub(crate) mod walker;

use crate::num::Num;

/// The linear colour of a finished pixel from its accumulator
/// (`[r, g, b, T, …]`, or `[T, …]` in absorption-only mode), background
/// composited, and its opacity `1 - T`.
#[inline]
pub(crate) fn final_colour<N: Num>(colour: bool, acc: &[N], bg: [f32; 3]) -> [f32; 4] {
    if colour {
        let t = acc[3].to_f32();
        let [r, g, b] = [0, 1, 2].map(|c| acc[c].to_f32() + t * bg[c]);
        [r, g, b, 1.0 - t]
    } else {
        let g = 1.0 - acc[0].to_f32();
        [g, g, g, g]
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
