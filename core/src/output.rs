//! Output: linear colour to 8 bits, and tiles drawn into any
//! `embedded_graphics` [`DrawTarget`].

use core::fmt;

use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::Point;
use embedded_graphics_core::pixelcolor::Rgb888;
use embedded_graphics_core::Pixel;

use crate::error::Error;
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

#[cfg(test)]
mod tests {
    use super::*;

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
