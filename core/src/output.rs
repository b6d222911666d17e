//! Output: linear colour to 8 bits, tiles drawn into any
//! `embedded_graphics` [`DrawTarget`], and an 8-bit image magnified.

use core::fmt;

use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::Point;
use embedded_graphics_core::pixelcolor::Rgb888;
use embedded_graphics_core::Pixel;

use crate::error::{check_len, Buffer, Error};
use crate::frame::Frame;
use crate::num::Num;
use crate::plan::Rect;
use crate::stats::Stats;

/// `round(clamp(v, 0, 1) * 255)` (docs/DESIGN.md, "Error metric"); NaN maps to 0.
#[inline]
pub fn to_u8(v: f32) -> u8 {
    let c = if v > 0.0 { v.min(1.0) } else { 0.0 };
    (c * 255.0 + 0.5) as u8
}

/// An 8-bit RGB triple from linear colour.
#[inline]
pub fn to_rgb8(c: [f32; 3]) -> [u8; 3] {
    c.map(to_u8)
}

/// Rendering into a display failed.
#[derive(Clone, Copy, PartialEq, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum DrawError<E> {
    /// The core refused the tile.
    Render(Error),
    /// The display reported an error.
    Target(E),
}

impl<E: fmt::Debug> fmt::Display for DrawError<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DrawError::Render(e) => write!(f, "render: {e}"),
            DrawError::Target(e) => write!(f, "display: {e:?}"),
        }
    }
}

impl<E: fmt::Debug> core::error::Error for DrawError<E> {}

/// Renders `tile` and draws it at its image position into `target`, whose
/// colour type converts from [`Rgb888`] (Rgb888, Rgb565, Gray8, …).
///
/// ```
/// use embedded_graphics_core::{draw_target::DrawTarget, geometry::{OriginDimensions, Size}};
/// use embedded_graphics_core::pixelcolor::{Rgb888, RgbColor};
/// use embedded_graphics_core::Pixel;
/// use hisplat_core::*;
///
/// /// A 16×16 framebuffer.
/// struct Screen([Rgb888; 256]);
/// impl OriginDimensions for Screen {
///     fn size(&self) -> Size { Size::new(16, 16) }
/// }
/// impl DrawTarget for Screen {
///     type Color = Rgb888;
///     type Error = core::convert::Infallible;
///     fn draw_iter<I: IntoIterator<Item = Pixel<Rgb888>>>(&mut self, px: I) -> Result<(), Self::Error> {
///         for Pixel(p, c) in px {
///             self.0[(p.y * 16 + p.x) as usize] = c;
///         }
///         Ok(())
///     }
/// }
///
/// let samples = [200u8; 6 * 6 * 6];
/// let vol = Volume::new(Samples::U8(&samples), [6, 6, 6])?;
/// let tf = TransferFunction::new(&[
///     ControlPoint { density: 0.0, rgb: [0.0; 3], alpha: 0.0 },
///     ControlPoint { density: 1.0, rgb: [1.0, 0.5, 0.0], alpha: 1.0 },
/// ])?;
/// let mut scene = Scene::new(Method::Complete, tf);
/// (scene.width, scene.height) = (16, 16);
/// let plan = Plan::new(&scene, vol.dims(), vol.spacing())?;
/// let mem = plan.memory(16, 4)?;
/// let (mut tables, mut work) = (vec![0f32; mem.tables()], vec![0f32; mem.work()]);
/// let frame = Frame::new(&plan, vol, &mut tables)?;
/// let mut screen = Screen([Rgb888::new(0, 0, 0); 256]);
/// for band in plan.full_frame().tiles(16, 4) {
///     draw_tile(&frame, band, &mut work, &mut screen).unwrap();
/// }
/// // The middle shows the opaque volume: orange at density 200/255.
/// let c = screen.0[8 * 16 + 8];
/// assert!(c.r() > 150 && c.g() > 60 && c.b() == 0, "{c:?}");
/// # Ok::<(), Error>(())
/// ```
pub fn draw_tile<N, D>(
    frame: &Frame<N>,
    tile: Rect,
    work: &mut [N],
    target: &mut D,
) -> Result<Stats, DrawError<D::Error>>
where
    N: Num,
    D: DrawTarget,
    D::Color: From<Rgb888>,
{
    let mut failed = None;
    let stats = frame
        .render_tile(tile, work, |x, y, c| {
            if failed.is_some() {
                return;
            }
            let [r, g, b] = to_rgb8(c);
            let px = Pixel(
                Point::new(x as i32, y as i32),
                D::Color::from(Rgb888::new(r, g, b)),
            );
            if let Err(e) = target.draw_iter(core::iter::once(px)) {
                failed = Some(e);
            }
        })
        .map_err(DrawError::Render)?;
    match failed {
        Some(e) => Err(DrawError::Target(e)),
        None => Ok(stats),
    }
}

/// Magnifies the 8-bit RGB image `src` (`from` = (width, height), rows top
/// to bottom) bilinearly to `to`, calling `emit(x, y, rgb)` for every output
/// pixel in row order: a frame rendered at fewer pixels shown at the
/// display's size (shear-warp's final warp, at the image's end). Pixel
/// centres align — output pixel `x` samples the source at `(x + ½) ·
/// from / to − ½`, clamped to its edge pixels — with weights in 1/256ths and
/// integer arithmetic only, so every platform emits the same bytes. A
/// `to` equal to `from` copies the image.
pub fn magnify(
    src: &[u8],
    from: (u32, u32),
    to: (u32, u32),
    emit: impl FnMut(u32, u32, [u8; 3]),
) -> Result<(), Error> {
    magnify_rows(src, from, to, 0..to.1, emit)
}

/// [`magnify`] of the output rows `rows` only (clamped to the image): each
/// row's bytes are [`magnify`]'s, so bands of rows can be magnified on
/// several cores.
pub fn magnify_rows(
    src: &[u8],
    from: (u32, u32),
    to: (u32, u32),
    rows: core::ops::Range<u32>,
    mut emit: impl FnMut(u32, u32, [u8; 3]),
) -> Result<(), Error> {
    if from.0 == 0 || from.1 == 0 || to.0 == 0 || to.1 == 0 {
        return Err(Error::ZeroSize);
    }
    let len = (from.0 as usize)
        .checked_mul(from.1 as usize)
        .and_then(|n| n.checked_mul(3))
        .ok_or(Error::TooLarge)?;
    check_len(Buffer::Image, len, src.len())?;
    let line = 3 * from.0 as usize;
    let (first, end) = (rows.start.min(to.1), rows.end.min(to.1));
    let mut ys = Axis::new(from.1, to.1);
    // The rows before the band, stepped over (positions are stepped).
    for _ in 0..first {
        ys.next();
    }
    for y in first..end {
        let (y0, y1, fy) = ys.next();
        // The two source rows (within `len`, checked above).
        let (top, bottom) = (&src[y0 * line..][..line], &src[y1 * line..][..line]);
        let mut cols = Axis::new(from.0, to.0);
        for x in 0..to.0 {
            let (x0, x1, fx) = cols.next();
            let (a, b) = (&top[3 * x0..][..3], &top[3 * x1..][..3]);
            let (c, d) = (&bottom[3 * x0..][..3], &bottom[3 * x1..][..3]);
            // (A loop, not `array::from_fn`: its closure was left out of
            // line, twice the instructions.)
            let mut rgb = [0u8; 3];
            for (k, o) in rgb.iter_mut().enumerate() {
                let t = a[k] as u32 * (256 - fx) + b[k] as u32 * fx;
                let u = c[k] as u32 * (256 - fx) + d[k] as u32 * fx;
                // At most 255 · 2^16: the sum and its rounding fit in u32.
                *o = ((t * (256 - fy) + u * fy + (1 << 15)) >> 16) as u8;
            }
            emit(x, y, rgb);
        }
    }
    Ok(())
}

/// The source positions of the output pixels along one axis of `n` source
/// and `m` output pixels, in order: output `i` samples `((2i + 1) n - m) /
/// 2m`, rounded to the nearest 1/256th (the weights are then off by at most
/// 1/512 of a pixel's step: half a grey level, and half more for the
/// rounding of the sum) and clamped to `[0, n - 1]`. Stepped by addition —
/// two divisions an axis, none a pixel (64-bit division is a library call
/// on 32-bit cores).
struct Axis {
    n: i64,
    /// `floor(N / 2m)` and its remainder, for the numerator `N = 256 ((2i
    /// + 1) n - m) + m` of the current output pixel.
    q: i64,
    r: i64,
    /// One pixel's step of `N` (`512 n`), as `2m · a + b`.
    a: i64,
    b: i64,
    two_m: i64,
}

impl Axis {
    fn new(n: u32, m: u32) -> Axis {
        let (n, m) = (n as i64, m as i64);
        let (first, step, two_m) = (256 * (n - m) + m, 512 * n, 2 * m);
        Axis {
            n,
            q: first.div_euclid(two_m),
            r: first.rem_euclid(two_m),
            a: step / two_m,
            b: step % two_m,
            two_m,
        }
    }

    /// The next output pixel's lower source pixel, upper one and the upper
    /// one's weight in 1/256ths.
    fn next(&mut self) -> (usize, usize, u32) {
        let s = self.q.clamp(0, (self.n - 1) * 256);
        (self.q, self.r) = (self.q + self.a, self.r + self.b);
        if self.r >= self.two_m {
            (self.q, self.r) = (self.q + 1, self.r - self.two_m);
        }
        let lo = (s >> 8) as usize;
        (lo, (lo + 1).min(self.n as usize - 1), (s & 255) as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every output pixel of `src` magnified from `from` to `to` (the
    /// first `3 · to.0 · to.1` bytes).
    fn magnified(src: &[u8], from: (u32, u32), to: (u32, u32)) -> [u8; 1024] {
        let mut out = [0u8; 1024];
        magnify(src, from, to, |x, y, c| {
            out[3 * (y * to.0 + x) as usize..][..3].copy_from_slice(&c)
        })
        .unwrap();
        out
    }

    /// Bands of rows magnified apart are the whole image's rows, whatever
    /// the bands (and rows past the image are none).
    #[test]
    fn bands_of_rows_are_the_whole_images_rows() {
        let src: [u8; 3 * 7 * 5] = core::array::from_fn(|i| (i * 53 % 251) as u8);
        let (from, to) = ((7, 5), (17, 13));
        let whole = magnified(&src, from, to);
        for cut in [0, 1, 6, 12, 13, 20] {
            let mut out = [0u8; 1024];
            for rows in [0..cut, cut..40] {
                magnify_rows(&src, from, to, rows, |x, y, c| {
                    out[3 * (y * to.0 + x) as usize..][..3].copy_from_slice(&c)
                })
                .unwrap();
            }
            assert_eq!(out, whole, "cut at row {cut}");
        }
    }

    #[test]
    fn magnifying_to_the_same_size_copies() {
        let src: [u8; 3 * 7 * 5] = core::array::from_fn(|i| (i * 37 % 256) as u8);
        assert_eq!(magnified(&src, (7, 5), (7, 5))[..src.len()], src);
    }

    /// A ramp along x magnified 2x is the linear interpolation of its
    /// values at the aligned centres (within the rounding), constant down
    /// the columns, and flat past the edge centres.
    #[test]
    fn a_ramp_is_interpolated_linearly() {
        let (n, m) = (16u32, 32u32);
        let src: [u8; 3 * 16 * 4] = core::array::from_fn(|k| {
            let (x, c) = ((k / 3) as u32 % n, k % 3);
            [(x * 16) as u8, 200, (255 - x * 16) as u8][c]
        });
        let out = magnified(&src, (n, 4), (m, 9));
        for y in 0..9 {
            for x in 0..m {
                let s = ((x as f64 + 0.5) * n as f64 / m as f64 - 0.5).clamp(0.0, (n - 1) as f64);
                let want = [s * 16.0, 200.0, 255.0 - s * 16.0];
                let got = &out[3 * (y * m + x) as usize..][..3];
                for c in 0..3 {
                    assert!(
                        (got[c] as f64 - want[c]).abs() <= 0.5 + 1e-9,
                        "({x},{y}) {c}: {got:?} vs {want:?}"
                    );
                }
            }
        }
    }

    /// Against bilinear interpolation in f64, on noise at odd ratios (up
    /// and down): within one grey level.
    #[test]
    fn matches_bilinear_interpolation_in_f64() {
        let mut bits = crate::testing::xorshift(0x0BAD_5EED);
        for (from, to) in [
            ((5, 3), (13, 11)),
            ((9, 9), (4, 7)),
            ((1, 1), (3, 2)),
            ((6, 4), (6, 9)),
        ] {
            let mut src = [0u8; 3 * 81];
            src.iter_mut()
                .for_each(|v| *v = bits.next().unwrap_or(0) as u8);
            let out = magnified(&src, from, to);
            let pos = |i: u32, n: u32, m: u32| {
                ((i as f64 + 0.5) * n as f64 / m as f64 - 0.5).clamp(0.0, (n - 1) as f64)
            };
            for y in 0..to.1 {
                for x in 0..to.0 {
                    let (sx, sy) = (pos(x, from.0, to.0), pos(y, from.1, to.1));
                    let (x0, y0) = (libm::floor(sx) as u32, libm::floor(sy) as u32);
                    let (x1, y1) = ((x0 + 1).min(from.0 - 1), (y0 + 1).min(from.1 - 1));
                    let (ax, ay) = (sx - x0 as f64, sy - y0 as f64);
                    for c in 0..3 {
                        let v = |x: u32, y: u32| src[(3 * (y * from.0 + x)) as usize + c] as f64;
                        let want = (v(x0, y0) * (1.0 - ax) + v(x1, y0) * ax) * (1.0 - ay)
                            + (v(x0, y1) * (1.0 - ax) + v(x1, y1) * ax) * ay;
                        let got = out[(3 * (y * to.0 + x)) as usize + c] as f64;
                        assert!(
                            (got - want).abs() <= 1.0,
                            "{from:?}->{to:?} ({x},{y}): {got} vs {want}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn refuses_empty_sizes_and_short_images() {
        let src = [0u8; 12];
        assert_eq!(
            magnify(&src, (0, 2), (4, 4), |_, _, _| {}),
            Err(Error::ZeroSize)
        );
        assert_eq!(
            magnify(&src, (2, 2), (4, 0), |_, _, _| {}),
            Err(Error::ZeroSize)
        );
        assert_eq!(
            magnify(&src, (3, 2), (4, 4), |_, _, _| {}),
            Err(Error::BufferTooSmall {
                buffer: Buffer::Image,
                needed: 18,
                got: 12
            })
        );
        assert_eq!(
            magnify(&src, (u32::MAX, u32::MAX), (4, 4), |_, _, _| {}),
            Err(Error::TooLarge)
        );
    }

    #[test]
    fn quantisation_rounds_and_clamps() {
        assert_eq!(to_u8(0.0), 0);
        assert_eq!(to_u8(1.0), 255);
        assert_eq!(to_u8(2.0), 255);
        assert_eq!(to_u8(-1.0), 0);
        assert_eq!(to_u8(f32::NAN), 0);
        assert_eq!(to_u8(0.5 / 255.0), 1);
        assert_eq!(to_u8(0.49 / 255.0), 0);
    }
}
