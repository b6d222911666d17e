//! The error metric of docs/DESIGN.md: per-channel absolute differences on the
//! 0–255 scale over all pixels and RGB channels.

use crate::error::{Error, Result};
use serde::Serialize;

use crate::image::Image;

/// Mean and maximum absolute error and RMSE, in grey levels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ImageError {
    /// Mean absolute difference.
    pub mean_abs: f64,
    /// Largest absolute difference.
    pub max_abs: f64,
    /// Root mean square difference.
    pub rmse: f64,
}

/// Compares two 8-bit images of the same size.
pub fn compare(a: &Image, b: &Image) -> Result<ImageError> {
    if (a.width, a.height) != (b.width, b.height) {
        return Err(Error::usage(format!(
            "image sizes differ: {}x{} and {}x{}",
            a.width, a.height, b.width, b.height
        )));
    }
    Ok(compare_values(
        a.rgb.iter().map(|&v| v as f64),
        b.rgb.iter().map(|&v| v as f64),
    ))
}

/// Compares two equally long sequences of values on the 0–255 scale.
pub fn compare_values(a: impl Iterator<Item = f64>, b: impl Iterator<Item = f64>) -> ImageError {
    let (mut n, mut sum, mut sq, mut max) = (0usize, 0.0, 0.0, 0.0f64);
    for (x, y) in a.zip(b) {
        let d = (x - y).abs();
        n += 1;
        sum += d;
        sq += d * d;
        max = max.max(d);
    }
    let n = n.max(1) as f64;
    ImageError {
        mean_abs: sum / n,
        max_abs: max,
        rmse: (sq / n).sqrt(),
    }
}

/// A contrast-enhanced difference image (the thesis's Fig 4.15): per pixel
/// the largest channel difference, scaled so the largest difference in the
/// image is white; returns the image and the gain used.
pub fn difference(a: &Image, b: &Image) -> Result<(Image, f64)> {
    compare(a, b)?;
    let d: Vec<u8> = a
        .rgb
        .chunks_exact(3)
        .zip(b.rgb.chunks_exact(3))
        .map(|(p, q)| (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0))
        .collect();
    let top = d.iter().copied().max().unwrap_or(0);
    let gain = if top == 0 { 1.0 } else { 255.0 / top as f64 };
    let rgb = d
        .iter()
        .flat_map(|&v| [((v as f64 * gain).round().min(255.0)) as u8; 3])
        .collect();
    Ok((
        Image {
            width: a.width,
            height: a.height,
            rgb,
        },
        gain,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metric_of_known_images() {
        let a = Image {
            width: 2,
            height: 1,
            rgb: vec![0, 0, 0, 10, 10, 10],
        };
        let b = Image {
            width: 2,
            height: 1,
            rgb: vec![0, 0, 6, 10, 10, 10],
        };
        let e = compare(&a, &b).unwrap();
        assert_eq!(e.mean_abs, 1.0);
        assert_eq!(e.max_abs, 6.0);
        assert!((e.rmse - 6.0f64.sqrt()).abs() < 1e-12);
        assert!(compare(&a, &Image::new(1, 1)).is_err());
        let (d, gain) = difference(&a, &b).unwrap();
        assert_eq!(gain, 255.0 / 6.0);
        assert_eq!(d.rgb, vec![255, 255, 255, 0, 0, 0]);
    }
}
