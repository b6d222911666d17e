//! 8-bit RGB images and PNG files.

use crate::error::{Error, Result};
use std::fs::File;
use std::io::BufReader;
use std::path::Path;

/// An 8-bit RGB image, rows top to bottom.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `3 * width * height` bytes.
    pub rgb: Vec<u8>,
}

impl Image {
    /// A black image.
    pub fn new(width: u32, height: u32) -> Self {
        Image {
            width,
            height,
            rgb: vec![0; 3 * width as usize * height as usize],
        }
    }

    /// The image magnified (or reduced) bilinearly to `width × height` by
    /// [`hisplat_core::magnify`] — pixel centres aligned, integer weights:
    /// the bytes the firmware's magnified frame has — in bands of rows on
    /// `threads` threads (the same bytes for any count).
    pub fn magnified(&self, (width, height): (u32, u32), threads: usize) -> Result<Image> {
        let (from, to) = ((self.width, self.height), (width, height));
        // The core's own checks first (sizes, the source's length): an
        // empty band does nothing else.
        hisplat_core::magnify_rows(&self.rgb, from, to, 0..0, |_, _, _| {}).map_err(Error::Core)?;
        let mut out = Image::new(width, height);
        let line = 3 * width as usize;
        let rows = (height as usize).div_ceil(threads.clamp(1, height as usize));
        let bands: Vec<(u32, &mut [u8])> = out
            .rgb
            .chunks_mut(rows * line)
            .enumerate()
            .map(|(k, band)| ((k * rows) as u32, band))
            .collect();
        let src = &self.rgb;
        std::thread::scope(|s| {
            let jobs: Vec<_> = bands
                .into_iter()
                .map(|(y0, band)| {
                    s.spawn(move || {
                        let end = y0 + (band.len() / line) as u32;
                        hisplat_core::magnify_rows(src, from, to, y0..end, |x, y, c| {
                            let at = (y - y0) as usize * line + 3 * x as usize;
                            band[at..at + 3].copy_from_slice(&c);
                        })
                    })
                })
                .collect();
            jobs.into_iter()
                .try_for_each(|j| j.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
        })
        .map_err(Error::Core)?;
        Ok(out)
    }

    /// The image as PNG bytes (`path` names the file they are for, in
    /// errors).
    pub fn png(&self, path: &Path) -> Result<Vec<u8>> {
        let mut bytes = Vec::new();
        let mut enc = png::Encoder::new(&mut bytes, self.width, self.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(|e| Error::format(path, e))?;
        w.write_image_data(&self.rgb)
            .and_then(|()| w.finish())
            .map_err(|e| Error::format(path, e))?;
        Ok(bytes)
    }

    /// An animated PNG of `frames` (all of the first frame's size), each
    /// shown `delay_ms`, looping forever.
    pub fn apng(frames: &[Image], delay_ms: u16, path: &Path) -> Result<Vec<u8>> {
        let first = frames
            .first()
            .ok_or_else(|| Error::usage("an animation needs a frame"))?;
        let err = |e: png::EncodingError| Error::format(path, e);
        let mut bytes = Vec::new();
        let mut enc = png::Encoder::new(&mut bytes, first.width, first.height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let n = u32::try_from(frames.len()).map_err(|_| Error::usage("too many frames"))?;
        enc.set_animated(n, 0).map_err(err)?;
        enc.set_frame_delay(delay_ms, 1000).map_err(err)?;
        let mut w = enc.write_header().map_err(err)?;
        for f in frames {
            if (f.width, f.height) != (first.width, first.height) {
                return Err(Error::usage("animation frames differ in size"));
            }
            w.write_image_data(&f.rgb).map_err(err)?;
        }
        w.finish().map_err(err)?;
        Ok(bytes)
    }

    /// An RGBA PNG (8 or 16 bits a channel) of a frame's linear colours
    /// and opacities: straight (not premultiplied) colour, the `background`
    /// the colours were composited over taken out again, so the image can
    /// be laid over anything.
    pub fn png_rgba(
        (width, height): (u32, u32),
        (linear, alpha): (&[[f32; 3]], &[f32]),
        background: [f32; 3],
        bits: u8,
        path: &Path,
    ) -> Result<Vec<u8>> {
        let quantise = |v: f32| -> u16 {
            let c = if v > 0.0 { v.min(1.0) } else { 0.0 };
            if bits == 16 {
                (c * 65535.0).round() as u16
            } else {
                (c * 255.0).round() as u16
            }
        };
        let mut samples = Vec::with_capacity(linear.len() * 4 * bits as usize / 8);
        for (c, &a) in linear.iter().zip(alpha) {
            let straight: [f32; 3] = core::array::from_fn(|k| {
                if a > 0.0 {
                    (c[k] - (1.0 - a) * background[k]) / a
                } else {
                    0.0
                }
            });
            for v in [straight[0], straight[1], straight[2], a] {
                let q = quantise(v);
                if bits == 16 {
                    samples.extend(q.to_be_bytes());
                } else {
                    samples.push(q as u8);
                }
            }
        }
        let mut bytes = Vec::new();
        let mut enc = png::Encoder::new(&mut bytes, width, height);
        enc.set_color(png::ColorType::Rgba);
        enc.set_depth(if bits == 16 {
            png::BitDepth::Sixteen
        } else {
            png::BitDepth::Eight
        });
        let mut w = enc.write_header().map_err(|e| Error::format(path, e))?;
        w.write_image_data(&samples)
            .and_then(|()| w.finish())
            .map_err(|e| Error::format(path, e))?;
        Ok(bytes)
    }

    /// A 16-bit RGB PNG of linear colours (`width × height`, row-major):
    /// `round(clamp(v, 0, 1) · 65535)` per channel, 256 times finer steps
    /// than the 8-bit image.
    pub fn png16(width: u32, height: u32, linear: &[[f32; 3]], path: &Path) -> Result<Vec<u8>> {
        let samples: Vec<u8> = linear
            .iter()
            .flatten()
            .flat_map(|&v| {
                let c = if v > 0.0 { v.min(1.0) } else { 0.0 };
                ((c * 65535.0).round() as u16).to_be_bytes()
            })
            .collect();
        let mut bytes = Vec::new();
        let mut enc = png::Encoder::new(&mut bytes, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Sixteen);
        let mut w = enc.write_header().map_err(|e| Error::format(path, e))?;
        w.write_image_data(&samples)
            .and_then(|()| w.finish())
            .map_err(|e| Error::format(path, e))?;
        Ok(bytes)
    }

    /// Writes a PNG, whole or not at all ([`crate::output`]).
    pub fn write_png(&self, path: &Path) -> Result<()> {
        crate::output::write(path, &self.png(path)?)
    }

    /// Reads an 8-bit PNG (grey, RGB or RGBA; alpha is dropped).
    pub fn read_png(path: &Path) -> Result<Image> {
        let err = |e: &dyn std::fmt::Display| Error::format(path, e);
        let f = File::open(path).map_err(|e| Error::io(path, e))?;
        // The header's size is checked against the memory budget before
        // any pixel buffer is allocated (a 69-byte file may claim 200000²).
        let limits = png::Limits {
            bytes: usize::try_from(crate::budget::get()).unwrap_or(usize::MAX),
        };
        let mut dec = png::Decoder::new_with_limits(BufReader::new(f), limits);
        dec.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
        let mut reader = dec.read_info().map_err(|e| err(&e))?;
        let size = reader
            .output_buffer_size()
            .ok_or_else(|| err(&"image too large"))?;
        crate::budget::check(path.display(), Some(size as u64))?;
        let mut buf = vec![0; size];
        let info = reader.next_frame(&mut buf).map_err(|e| err(&e))?;
        let px = info.width as usize * info.height as usize;
        let rgb = match info.color_type {
            png::ColorType::Rgb => buf[..3 * px].to_vec(),
            png::ColorType::Rgba => buf[..4 * px]
                .chunks_exact(4)
                .flat_map(|c| [c[0], c[1], c[2]])
                .collect(),
            png::ColorType::Grayscale => buf[..px].iter().flat_map(|&g| [g, g, g]).collect(),
            png::ColorType::GrayscaleAlpha => buf[..2 * px]
                .chunks_exact(2)
                .flat_map(|c| [c[0]; 3])
                .collect(),
            png::ColorType::Indexed => return Err(err(&"indexed PNG was not expanded")),
        };
        Ok(Image {
            width: info.width,
            height: info.height,
            rgb,
        })
    }
}

/// An image is a drawing surface for embedded-graphics (used for plots;
/// pixels outside are ignored).
impl embedded_graphics::draw_target::DrawTarget for Image {
    type Color = embedded_graphics::pixelcolor::Rgb888;
    type Error = core::convert::Infallible;

    fn draw_iter<I>(&mut self, pixels: I) -> std::result::Result<(), Self::Error>
    where
        I: IntoIterator<Item = embedded_graphics::Pixel<Self::Color>>,
    {
        use embedded_graphics::pixelcolor::RgbColor;
        for embedded_graphics::Pixel(p, c) in pixels {
            if p.x >= 0 && p.y >= 0 && (p.x as u32) < self.width && (p.y as u32) < self.height {
                let i = 3 * (p.y as usize * self.width as usize + p.x as usize);
                self.rgb[i..i + 3].copy_from_slice(&[c.r(), c.g(), c.b()]);
            }
        }
        Ok(())
    }
}

impl embedded_graphics::geometry::OriginDimensions for Image {
    fn size(&self) -> embedded_graphics::geometry::Size {
        embedded_graphics::geometry::Size::new(self.width, self.height)
    }
}

/// [`contact_sheet`] with a caption under every image (white strip,
/// black text, cut to the cell's width).
pub fn labelled_sheet(images: &[Image], labels: &[String], cols: usize) -> Image {
    use embedded_graphics::mono_font::{ascii::FONT_6X10, MonoTextStyle};
    use embedded_graphics::pixelcolor::Rgb888;
    use embedded_graphics::prelude::*;
    use embedded_graphics::text::{Baseline, Text};
    const STRIP: u32 = 14;
    let cols = cols.max(1);
    let (w, h) = images.first().map_or((1, 1), |i| (i.width, i.height));
    let captioned: Vec<Image> = images
        .iter()
        .zip(labels.iter().map(Some).chain(std::iter::repeat(None)))
        .map(|(img, label)| {
            let mut cell = Image::new(w, h + STRIP);
            cell.rgb[3 * (w * h) as usize..].fill(255);
            for y in 0..img.height.min(h) {
                for x in 0..img.width.min(w) {
                    let (src, dst) = (3 * (y * img.width + x) as usize, 3 * (y * w + x) as usize);
                    cell.rgb[dst..dst + 3].copy_from_slice(&img.rgb[src..src + 3]);
                }
            }
            let fits: String = label
                .map(|l| l.chars().take((w / 6) as usize).collect())
                .unwrap_or_default();
            let style = MonoTextStyle::new(&FONT_6X10, Rgb888::BLACK);
            let at = Point::new(2, h as i32 + 2);
            let _ = Text::with_baseline(&fits, at, style, Baseline::Top).draw(&mut cell);
            cell
        })
        .collect();
    contact_sheet(&captioned, cols)
}

/// The images side by side, `cols` to a row, in the order given.
pub fn contact_sheet(images: &[Image], cols: usize) -> Image {
    let cols = cols.max(1);
    let (w, h) = images.first().map_or((1, 1), |i| (i.width, i.height));
    let rows = images.len().div_ceil(cols).max(1);
    let mut out = Image::new(w * cols as u32, h * rows as u32);
    for (k, img) in images.iter().enumerate() {
        let (ox, oy) = ((k % cols) as u32 * w, (k / cols) as u32 * h);
        for y in 0..img.height.min(h) {
            for x in 0..img.width.min(w) {
                let src = 3 * (y * img.width + x) as usize;
                let dst = 3 * ((oy + y) * out.width + ox + x) as usize;
                out.rgb[dst..dst + 3].copy_from_slice(&img.rgb[src..src + 3]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn contact_sheet_tiles_in_order() {
        let mut a = Image::new(2, 1);
        a.rgb = vec![1, 1, 1, 2, 2, 2];
        let mut b = Image::new(2, 1);
        b.rgb = vec![3, 3, 3, 4, 4, 4];
        let s = contact_sheet(&[a.clone(), b, a], 2);
        assert_eq!((s.width, s.height), (4, 2));
        assert_eq!(&s.rgb[..12], &[1, 1, 1, 2, 2, 2, 3, 3, 3, 4, 4, 4]);
        assert_eq!(&s.rgb[12..18], &[1, 1, 1, 2, 2, 2]);
        // Captions: a strip under each image, with text in it.
        let img = Image::new(60, 10);
        let l = labelled_sheet(&[img.clone(), img], &["complete".into(), "fast".into()], 2);
        assert_eq!((l.width, l.height), (120, 24));
        assert!(l.rgb[..3 * 120 * 10].iter().all(|&v| v == 0), "images kept");
        let strip = &l.rgb[3 * 120 * 10..];
        assert!(strip.contains(&0) && strip.contains(&255), "text on white");
    }
}
