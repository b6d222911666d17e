//! A volume cut into slabs across z for a distributed render (one slab per
//! rank): each slab's clip and the slices it reads, the order its partial
//! images composite in, and the compositing.
//!
//! A rank renders its slab with the core's [`Clip`] and a black
//! background, so its image is a *partial* one: per pixel the
//! premultiplied colour `C` and the transmittance `T` of its samples
//! alone. The clips tile z, so every sample of the full render falls in
//! exactly one slab, and for a parallel projection every ray crosses the
//! slabs in one order — the order along the view direction. Front to back,
//! `C = C_front + T_front C_back` and `T = T_front T_back` (the over
//! operator), then the background: `C + T bg`. The operator is
//! associative, its single-precision evaluation is not: the composited
//! image differs from the one-process render by the rounding of the
//! regrouped sums (a few units of 2^-24), and where early termination
//! stopped a pixel in a front slab the slabs behind still add what is left
//! of its light (at most the threshold).

use std::ops::Range;

use hisplat_core::Clip;

use crate::Rendered;

/// One slab: the samples it composites and the slices it reads.
#[derive(Clone, Debug, PartialEq)]
pub struct Slab {
    /// The samples whose z index coordinate lies in `[lo, hi)` (the first
    /// slab from −∞, the last to +∞).
    pub clip: Clip,
    /// The z slices its samples may read: the clip grown by the plan's
    /// reach ([`hisplat_core::Plan::reach`]), within the volume.
    pub slices: Range<usize>,
}

/// `parts` slabs of a volume of `nz` slices, as equal in slices as
/// integers allow, each reading `reach` slices beyond its clip. Slab `r`
/// keeps the slices `i` with `r nz / parts <= i + 1/2 < (r + 1) nz / parts`.
pub fn split(nz: usize, parts: usize, reach: usize) -> Vec<Slab> {
    let parts = parts.max(1);
    let bound = |r: usize| match r {
        0 => f64::NEG_INFINITY,
        r if r == parts => f64::INFINITY,
        r => (r * nz) as f64 / parts as f64 - 0.5,
    };
    (0..parts)
        .map(|r| {
            let (lo, hi) = (bound(r), bound(r + 1));
            let first = if lo.is_finite() {
                (lo.floor() as i64 - reach as i64).max(0) as usize
            } else {
                0
            };
            let last = if hi.is_finite() {
                ((hi.ceil() as i64).saturating_add(reach as i64 + 1)).max(0) as usize
            } else {
                nz
            };
            Slab {
                clip: Clip { axis: 2, lo, hi },
                slices: first.min(nz)..last.min(nz),
            }
        })
        .collect()
}

/// The slabs front to back for a view whose `eye` points towards the
/// viewer (world z is the volume's z): from the highest slab when the
/// viewer is above.
pub fn order(parts: usize, eye: [f64; 3]) -> Vec<usize> {
    let mut o: Vec<usize> = (0..parts).collect();
    if eye[2] > 0.0 {
        o.reverse();
    }
    o
}

/// A partial image: per pixel the premultiplied colour and the
/// transmittance, `[r, g, b, T]`.
pub type Partial = Vec<[f32; 4]>;

/// The partial image of a render with a black background (in
/// absorption-only mode the colour is `1 - T` itself: only `T` is kept).
pub fn partial(r: &Rendered, colour: bool) -> Partial {
    r.linear
        .iter()
        .zip(&r.alpha)
        .map(|(c, a)| {
            let t = 1.0 - a;
            if colour {
                [c[0], c[1], c[2], t]
            } else {
                [0.0, 0.0, 0.0, t]
            }
        })
        .collect()
}

/// Composites `back` behind `front`, in place.
pub fn over(front: &mut [[f32; 4]], back: &[[f32; 4]]) {
    for (f, b) in front.iter_mut().zip(back) {
        let t = f[3];
        for c in 0..3 {
            f[c] += t * b[c];
        }
        f[3] = t * b[3];
    }
}

/// The final linear colour and opacity of a composited image: the
/// background behind it (none in absorption-only mode, whose grey is
/// `1 - T`).
pub fn finish(image: &[[f32; 4]], colour: bool, bg: [f32; 3]) -> (Vec<[f32; 3]>, Vec<f32>) {
    image
        .iter()
        .map(|p| {
            let t = p[3];
            let c = if colour {
                [0, 1, 2].map(|c| p[c] + t * bg[c])
            } else {
                [1.0 - t; 3]
            };
            (c, 1.0 - t)
        })
        .unzip()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slabs_tile_z_and_read_their_reach() {
        for nz in [1usize, 2, 7, 189] {
            for parts in 1..=5 {
                let s = split(nz, parts, 3);
                assert_eq!(s.len(), parts);
                assert_eq!(s[0].clip.lo, f64::NEG_INFINITY);
                assert_eq!(s[parts - 1].clip.hi, f64::INFINITY);
                for w in s.windows(2) {
                    assert_eq!(w[0].clip.hi, w[1].clip.lo);
                }
                // Every slice belongs to one slab, which reads 3 beyond it.
                for i in 0..nz {
                    let z = i as f64;
                    let owners: Vec<&Slab> = s.iter().filter(|p| p.clip.holds(z)).collect();
                    assert_eq!(owners.len(), 1, "nz {nz}, {parts} parts, slice {i}");
                    let r = &owners[0].slices;
                    assert!(r.start <= i.saturating_sub(3) && r.end >= (i + 4).min(nz));
                }
            }
        }
        // As equal as integers allow: 189 slices in 2 → 94 + 95.
        let s = split(189, 2, 0);
        assert_eq!(s[0].clip.hi, 94.0);
    }

    #[test]
    fn over_is_front_to_back() {
        let mut f = vec![[0.2, 0.1, 0.0, 0.5]];
        over(&mut f, &[[0.4, 0.4, 0.4, 0.25]]);
        assert_eq!(f, vec![[0.4, 0.3, 0.2, 0.125]]);
        assert_eq!(order(3, [0.0, 0.0, 1.0]), vec![2, 1, 0]);
        assert_eq!(order(3, [0.0, 1.0, -0.1]), vec![0, 1, 2]);
    }
}
