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

use hisplat_core::{Bricks, Clip, TransferFunction, BRICK};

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
/// integers allow, each reading `reach` slices beyond its clip.
pub fn split(nz: usize, parts: usize, reach: usize) -> Vec<Slab> {
    balanced(&vec![1.0; nz], parts, reach)
}

/// `parts` slabs of the `work.len()` slices whose shares of `work` (slice
/// `z`'s estimated cost) are as equal as whole slices allow: slab `r` ends
/// at the first slice where the running sum reaches `r + 1` parts of the
/// total. Slab `r` keeps the slices `i` with `c_r <= i + 1/2 < c_(r+1)`
/// (its cuts), reading `reach` slices beyond; the first starts at −∞, the
/// last ends at +∞. A slab may be empty when there are more parts than
/// slices.
pub fn balanced(work: &[f64], parts: usize, reach: usize) -> Vec<Slab> {
    let (nz, parts) = (work.len(), parts.max(1));
    let total: f64 = work.iter().map(|w| w.max(0.0)).sum();
    let mut cuts = vec![0usize; parts + 1];
    let (mut sum, mut z) = (0.0, 0);
    for (r, cut) in cuts.iter_mut().enumerate().skip(1) {
        let target = total * r as f64 / parts as f64;
        while z < nz && (sum < target || r == parts) {
            sum += work[z].max(0.0);
            z += 1;
        }
        *cut = z;
    }
    cuts[parts] = nz;
    let bound = |r: usize| match r {
        0 => f64::NEG_INFINITY,
        r if r == parts => f64::INFINITY,
        r => cuts[r] as f64 - 0.5,
    };
    (0..parts)
        .map(|r| {
            let (lo, hi) = (bound(r), bound(r + 1));
            let first = if r == 0 {
                0
            } else {
                cuts[r].saturating_sub(reach + 1)
            };
            let last = if r + 1 == parts {
                nz
            } else {
                cuts[r + 1].saturating_add(reach)
            };
            Slab {
                clip: Clip { axis: 2, lo, hi },
                slices: first.min(nz)..last.min(nz),
            }
        })
        .collect()
}

/// Each slice's estimated share of a frame's work: the bricks of its layer
/// that the transfer function `tf` may show (whose density range meets a
/// visible part of it), plus a twentieth of a layer's bricks (a slice costs
/// something even where nothing shows). The frame's work follows the
/// visible bricks: the others are skipped.
pub fn work(bricks: &Bricks, tf: &TransferFunction) -> Vec<f64> {
    let c = bricks.count();
    let layer = (c[0] * c[1]) as f64;
    // Counted once per brick layer, shared by its slices.
    let per_layer: Vec<f64> = (0..c[2])
        .map(|bz| {
            let shown = (0..c[1])
                .flat_map(|y| (0..c[0]).map(move |x| [x, y, bz]))
                .filter(|&b| bricks.range(b).is_some_and(|r| may_show(tf, r)))
                .count();
            shown as f64 + layer / 20.0
        })
        .collect();
    (0..bricks.dims()[2])
        .map(|z| per_layer[z / BRICK])
        .collect()
}

/// Whether some density in `[r[0], r[1]]` has a non-zero opacity in `tf`
/// (linear between its points, constant beyond them).
fn may_show(tf: &TransferFunction, r: [f32; 2]) -> bool {
    let p = tf.points();
    let (lo, hi) = (r[0] as f64, r[1] as f64);
    // An empty brick (`[∞, −∞]`) or a NaN range shows nothing.
    if lo > hi || lo.is_nan() || hi.is_nan() || p.is_empty() {
        return false;
    }
    let first = p[0].density as f64;
    let last = p[p.len() - 1].density as f64;
    (lo < first && p[0].alpha > 0.0)
        || (hi > last && p[p.len() - 1].alpha > 0.0)
        || p.windows(2).any(|w| {
            let (a, b) = (w[0].density as f64, w[1].density as f64);
            hi >= a && lo <= b && (w[0].alpha > 0.0 || w[1].alpha > 0.0)
        })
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
        // As equal as integers allow: 189 slices in 2 → 95 + 94.
        let s = split(189, 2, 0);
        assert_eq!(s[0].clip.hi, 94.5);
    }

    #[test]
    fn balanced_slabs_share_the_work() {
        // Work in the first quarter only: the cuts crowd there.
        let mut w = vec![0.0; 40];
        w[..10].fill(1.0);
        let s = balanced(&w, 2, 1);
        assert_eq!(s[0].clip.hi, 4.5);
        assert_eq!((s[0].slices.clone(), s[1].slices.clone()), (0..6, 3..40));
        // More parts than slices: the last ones are empty, none is lost.
        let s = balanced(&[1.0; 2], 4, 0);
        let kept: Vec<usize> = (0..2)
            .map(|i| s.iter().filter(|p| p.clip.holds(i as f64)).count())
            .collect();
        assert_eq!(kept, vec![1, 1]);
    }

    #[test]
    fn work_counts_the_bricks_that_may_show() {
        use hisplat_core::{ControlPoint, Samples, Volume};
        let mut v = vec![0u8; 16 * 16 * 32];
        v[16 * 16 * 20..16 * 16 * 21].fill(200); // slice 20: brick layer 2
        let vol = Volume::new(Samples::U8(&v), [16, 16, 32]).unwrap();
        let mut buf = vec![[0f32; 2]; Bricks::len(vol.dims())];
        let b = Bricks::build(&vol, &mut buf).unwrap();
        let pt = |density, alpha| ControlPoint {
            density,
            rgb: [1.0; 3],
            alpha,
        };
        let tf = TransferFunction::new(&[pt(0.0, 0.0), pt(0.5, 0.0), pt(0.6, 0.5)]).unwrap();
        let w = work(&b, &tf);
        // Layer 2 (slices 16..24) shows in its 4 bricks; the layers beside
        // it read 3 voxels around, not as far as slice 20.
        assert_eq!((w[16], w[20], w[23]), (4.2, 4.2, 4.2));
        assert_eq!((w[0], w[15], w[24], w[31]), (0.2, 0.2, 0.2, 0.2));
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
