//! Standard (Westover) splatting for one tile (Alg 2): every voxel of a
//! slice is classified and shaded first, then its colour and extinction are
//! splatted with the view-dependent footprint into a sheet parallel to the
//! image, and the sheet is composited after each slice.

use crate::composite::over;
use crate::error::Error;
use crate::frame::{Frame, Source};
use crate::num::{bilerp, Num};
use crate::plan::{checked_mul, Memory, Plan, Tile};
use crate::scene::camera::dot;
use crate::shade::gradient;

/// Adds the footprint table and a tile's accumulators and view-aligned
/// sheet for tiles of `px` pixels.
pub(super) fn memory(plan: &Plan, px: usize, m: &mut Memory) -> Result<(), Error> {
    let ch = if plan.colour() { 4 } else { 1 };
    m.footprint = plan.std_side * plan.std_side;
    m.accum = checked_mul(px, ch)?;
    m.view_sheet = checked_mul(px, ch)?;
    Ok(())
}

pub(crate) fn render<N: Num>(
    f: &Frame<N>,
    t: &mut Tile,
    (accum, view): (&mut [N], &mut [N]),
    progress: &mut impl FnMut(u32),
) {
    let Source::Samples(vol) = &f.source else {
        return; // the plan routes wavelet volumes elsewhere
    };
    let plan = f.plan;
    let (tile, stats, sat) = (t.rect, &mut t.stats, &mut t.sat);
    let colour = plan.colour();
    let ch = if colour { 4 } else { 1 };
    let ax = plan.axes;
    let dims = plan.dims;
    let side = plan.std_side;
    let centre = (side / 2) as f32;
    let scale = (plan.pixel * plan.std_res) as f32;
    let reach = plan.std_half / plan.pixel;
    let image_centre = plan.centre();
    let (x_end, y_end) = ((tile.x + tile.w - 1) as f64, (tile.y + tile.h - 1) as f64);
    let grad_off = plan
        .scene
        .shading
        .map_or(1, |s| (libm::floor(s.offset as f64 + 0.5) as i64).max(1));
    let inv_span: [N; 3] = gradient::inverse_spans(grad_off as f64, plan.spacing, &mut *sat);
    let early = plan.early::<N>(&mut *sat);
    // A clip across a sheet axis: the pixels whose ray meets the plane
    // inside it are composited, from the voxels whose footprints reach
    // them (an in-plane offset shrinks by at most cos θ in the image).
    let cut = plan.clip().filter(|c| c.axis != ax.a);
    // (No closure: at opt-level "s" one called twice is not inlined, and
    // its clipped arm stayed in the firmware, 1.1 KB.)
    let (mut rows, mut cols) = ((0, dims[ax.c] as i64), (0, dims[ax.b] as i64));
    if let Some(c) = cut {
        let halo = plan.std_half / (plan.cos_theta * plan.spacing[c.axis]) + 1.0;
        let n = dims[c.axis] as f64;
        let lo = libm::floor(c.lo - halo).clamp(0.0, n) as i64;
        let reach = (lo, libm::ceil(c.hi + halo).clamp(0.0, n) as i64);
        if c.axis == ax.c {
            rows = reach;
        } else {
            cols = reach;
        }
    }
    let ((j0, j1), (i0, i1)) = (rows, cols);
    for p in 0..plan.planes {
        progress(1);
        let z = plan.plane_z(p);
        if plan.clips_plane(z) {
            continue;
        }
        let s = z as i64;
        // The first and last slabs are clipped to the box (half thick; a
        // one-slice box holds no medium), as for every splatting method.
        let (lo, hi) = plan.slab(z);
        let thickness = (hi - lo) / plan.plane_step;
        let clip = (thickness < 1.0).then(|| N::from_f64(thickness, &mut *sat));
        view.fill(N::ZERO);
        for j in j0..j1 {
            for i in i0..i1 {
                let mut pos = [0i64; 3];
                pos[ax.b] = i;
                pos[ax.c] = j;
                pos[ax.a] = s;
                let d: N = vol.density(pos, &mut *sat);
                let (mut rgb, mut tau) = f.classify.lut.colour_tau(d, &mut *sat);
                if let Some(t) = clip {
                    tau = tau.mul(t, &mut *sat);
                }
                if tau <= N::ZERO {
                    continue;
                }
                let world: [f64; 3] = core::array::from_fn(|a| {
                    (pos[a] as f64 - (dims[a] - 1) as f64 / 2.0) * plan.spacing[a]
                });
                let cx = dot(world, plan.basis.right) / plan.pixel + image_centre[0] - 0.5;
                let cy = image_centre[1] - 0.5 - dot(world, plan.basis.up) / plan.pixel;
                let xa = libm::ceil(cx - reach).max(tile.x as f64);
                let xb = libm::floor(cx + reach).min(x_end);
                let ya = libm::ceil(cy - reach).max(tile.y as f64);
                let yb = libm::floor(cy + reach).min(y_end);
                if xb < xa || yb < ya {
                    continue;
                }
                stats.splats += 1;
                // Splat [c tau, tau] (colour) or [tau].
                let mut val = [N::ZERO; 4];
                val[ch - 1] = tau;
                if colour {
                    let g = |sat: &mut u32| {
                        let d = |x, sat: &mut u32| vol.density(x, sat);
                        Some(gradient::around(&inv_span, pos, grad_off, d, sat))
                    };
                    f.classify.shade(&mut rgb, g, &mut *sat);
                    for c in 0..3 {
                        val[c] = rgb[c].mul(tau, &mut *sat);
                    }
                }
                let (cx, cy) = (cx as f32, cy as f32);
                for py in ya as u32..=yb as u32 {
                    let ty = centre - (cy - py as f32) * scale;
                    for px in xa as u32..=xb as u32 {
                        let tx = centre + (px as f32 - cx) * scale;
                        let fp = lookup2(f.footprint, side, tx, ty, &mut *sat);
                        if fp == N::ZERO {
                            continue;
                        }
                        stats.sheet_samples += 1;
                        let o = ((py - tile.y) * tile.w + (px - tile.x)) as usize * ch;
                        for c in 0..ch {
                            view[o + c] = view[o + c].mul_add(val[c], fp, &mut *sat);
                        }
                    }
                }
            }
        }
        // Composite the view sheet: opacity 1 - exp(-tau), colour c tau / tau.
        let inside = |i: usize| {
            cut.is_none_or(|c| {
                let (x, y) = (tile.x + i as u32 % tile.w, tile.y + i as u32 / tile.w);
                let w = plan.warp[if c.axis == ax.b { 0 } else { 1 }];
                let u = w.base + z * w.dz + x as f64 * w.dx + y as f64 * w.dy;
                c.holds(u / plan.k as f64)
            })
        };
        for (i, (acc, v)) in accum
            .chunks_exact_mut(ch)
            .zip(view.chunks_exact(ch))
            .enumerate()
        {
            let tau = v[ch - 1];
            if tau <= N::ZERO || !inside(i) {
                continue;
            }
            if let Some(e) = early {
                if acc[ch - 1] < e {
                    continue;
                }
            }
            let a = N::ONE.sub(tau.exp_neg(), &mut *sat);
            let mut sample = [N::ZERO; 4];
            sample[ch - 1] = a;
            for c in 0..ch - 1 {
                sample[c] = v[c].div(tau, &mut *sat).mul(a, &mut *sat);
            }
            if ch == 4 {
                over(acc, &sample, &mut *sat);
            } else {
                over(acc, &[sample[0]], &mut *sat);
            }
        }
    }
}

/// Bilinear lookup in a square table; zero outside.
#[inline(always)]
fn lookup2<N: Num>(t: &[N], side: usize, x: f32, y: f32, sat: &mut u32) -> N {
    let last = (side - 1) as f32;
    if !(x >= 0.0 && y >= 0.0 && x <= last && y <= last) {
        return N::ZERO;
    }
    let (i, j) = (x as usize, y as usize);
    let (i1, j1) = ((i + 1).min(side - 1), (j + 1).min(side - 1));
    let fx = N::from_fraction(x - i as f32, sat);
    let fy = N::from_fraction(y - j as f32, sat);
    let g = |a: usize, b: usize| t[b * side + a];
    bilerp([g(i, j), g(i1, j), g(i, j1), g(i1, j1)], fx, fy, sat)
}
