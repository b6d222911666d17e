//! Transfer functions as users state them: presets, colour maps, files
//! from ParaView and 3D Slicer, and one fitted to the volume's histogram —
//! over normalised density or over the data's own values (Hounsfield units
//! for a CT), resolved through the volume's window once it is known.
//!
//! The core's table is over density `d = (v - lo) / (hi - lo)` of the
//! window `(lo, hi)`. A function stated in data units is mapped through the
//! window and cut at its ends (the part of it inside the window is kept
//! exactly); `ct-bone` therefore works on an int16 CT with its default
//! window (the data range), without typing one.

use std::path::Path;

use hisplat_core::{ControlPoint, TransferFunction, Volume, MAX_POINTS};

use crate::error::{Error, Result};

/// What a transfer function's positions are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Units {
    /// Normalised density, 0…1 over the window.
    Density,
    /// The data's own values (after any rescale: HU for a CT).
    Data,
    /// From the first to the last point spans the window (a ParaView
    /// preset, which ParaView rescales to the data range the same way).
    Relative,
}

/// Control points `[x, r, g, b, alpha]` over `units`.
#[derive(Clone, Debug, PartialEq)]
pub struct Spec {
    /// Points, by increasing `x`.
    pub points: Vec<[f64; 5]>,
    /// What `x` is.
    pub units: Units,
}

/// Named transfer functions: `(name, units, d,r,g,b,a;…, what it is for)`.
/// The CT presets are in Hounsfield units.
pub const PRESETS: [(&str, Units, &str, &str); 6] = [
    (
        "ripples-surface",
        Units::Density,
        crate::scene::RIPPLES_TF,
        "the Marschner–Lobb iso-surface band",
    ),
    (
        "ct-bone",
        Units::Data,
        "-1024,0,0,0,0;327,0,0,0,0;450,0.9,0.8,0.6,0.3;1024,1,0.95,0.85,0.9;3071,1,1,1,0.95",
        "bone above ~300 HU (Hounsfield units)",
    ),
    (
        "ct-skin",
        Units::Data,
        "-1024,0,0,0,0;-164,0,0,0,0;-82,0.9,0.6,0.45,0.6;82,0.9,0.6,0.45,0;327,0,0,0,0;450,1,1,0.9,0.6;3071,1,1,1,0.9",
        "skin (~-100 HU) and bone (Hounsfield units)",
    ),
    (
        "mri-head",
        Units::Density,
        "0,0,0,0,0;0.12,0,0,0,0;0.2,0.8,0.55,0.45,0.15;0.45,0.95,0.85,0.75,0.4;1,1,1,1,0.6",
        "soft tissue of a T1 head over its window",
    ),
    (
        "xray",
        Units::Density,
        "0,1,1,1,0;1,1,1,1,0.3",
        "linear attenuation for --absorption-only",
    ),
    (
        "diverging",
        Units::Density,
        BAND_TF,
        "signed values around 0.5: blue below, red above, clear near it (--band's default)",
    ),
];

/// A diverging table for signed fields windowed symmetrically (a wavelet
/// band: 0.5 is a zero coefficient): clear within ±0.03 of the middle,
/// blue below, red above, more opaque towards the ends.
pub const BAND_TF: &str =
    "0,0.1,0.3,1,0.9;0.35,0.3,0.6,1,0.3;0.47,0.6,0.8,1,0;0.53,1,0.8,0.6,0;0.65,1,0.6,0.3,0.3;1,1,0.3,0.1,0.9";

/// Colour maps, nine stops each from 0 to 1 (matplotlib's, sampled at
/// k/8; `grey` is linear).
pub const COLOUR_MAPS: [(&str, [[f32; 3]; 9]); 6] = [
    (
        "grey",
        [
            [0.0, 0.0, 0.0],
            [0.125, 0.125, 0.125],
            [0.25, 0.25, 0.25],
            [0.375, 0.375, 0.375],
            [0.5, 0.5, 0.5],
            [0.625, 0.625, 0.625],
            [0.75, 0.75, 0.75],
            [0.875, 0.875, 0.875],
            [1.0, 1.0, 1.0],
        ],
    ),
    (
        "viridis",
        [
            [0.2670, 0.0049, 0.3294],
            [0.2788, 0.1755, 0.4834],
            [0.2297, 0.3224, 0.5457],
            [0.1727, 0.4488, 0.5579],
            [0.1276, 0.5669, 0.5506],
            [0.1579, 0.6838, 0.5017],
            [0.3692, 0.7889, 0.3829],
            [0.6785, 0.8637, 0.1895],
            [0.9932, 0.9062, 0.1439],
        ],
    ),
    (
        "magma",
        [
            [0.0015, 0.0005, 0.0139],
            [0.1131, 0.0655, 0.2768],
            [0.3167, 0.0717, 0.4854],
            [0.5128, 0.1482, 0.5076],
            [0.7164, 0.2150, 0.4753],
            [0.9043, 0.3196, 0.3881],
            [0.9867, 0.5356, 0.3822],
            [0.9969, 0.7696, 0.5349],
            [0.9871, 0.9914, 0.7495],
        ],
    ),
    (
        "inferno",
        [
            [0.0015, 0.0005, 0.0139],
            [0.1293, 0.0473, 0.2908],
            [0.3415, 0.0623, 0.4294],
            [0.5409, 0.1347, 0.4151],
            [0.7357, 0.2159, 0.3302],
            [0.8943, 0.3534, 0.1936],
            [0.9784, 0.5579, 0.0349],
            [0.9746, 0.7977, 0.2063],
            [0.9884, 0.9984, 0.6449],
        ],
    ),
    (
        "hot",
        [
            [0.0416, 0.0, 0.0],
            [0.3710, 0.0, 0.0],
            [0.7005, 0.0, 0.0],
            [1.0, 0.0299, 0.0],
            [1.0, 0.3593, 0.0],
            [1.0, 0.6887, 0.0],
            [1.0, 1.0, 0.0272],
            [1.0, 1.0, 0.5213],
            [1.0, 1.0, 1.0],
        ],
    ),
    (
        "coolwarm",
        [
            [0.2298, 0.2987, 0.7537],
            [0.3837, 0.5102, 0.9178],
            [0.5543, 0.6901, 0.9955],
            [0.7240, 0.8149, 0.9757],
            [0.8674, 0.8644, 0.8626],
            [0.9595, 0.7670, 0.6741],
            [0.9567, 0.5980, 0.4773],
            [0.8654, 0.3711, 0.2958],
            [0.7057, 0.0156, 0.1502],
        ],
    ),
];

/// The stops of colour map `name`.
pub fn colour_map(name: &str) -> Result<&'static [[f32; 3]; 9]> {
    COLOUR_MAPS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, m)| m)
        .ok_or_else(|| {
            let names: Vec<&str> = COLOUR_MAPS.iter().map(|m| m.0).collect();
            Error::usage(format!(
                "unknown colour map `{name}` ({})",
                names.join(", ")
            ))
        })
}

/// Parses `x,r,g,b,a;x,r,g,b,a;…`.
fn parse_points(s: &str) -> Result<Vec<[f64; 5]>> {
    let mut pts = Vec::new();
    for (i, p) in s.split(';').filter(|p| !p.trim().is_empty()).enumerate() {
        let v: Vec<f64> = p
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| Error::usage(format!("transfer-function point {}: `{p}`: {e}", i + 1)))?;
        let v: [f64; 5] = v.try_into().map_err(|v: Vec<f64>| {
            Error::usage(format!(
                "transfer-function point {} `{p}` has {} values; expected d,r,g,b,a",
                i + 1,
                v.len()
            ))
        })?;
        pts.push(v);
    }
    Ok(pts)
}

/// A transfer function over normalised density from `d,r,g,b,a;…`.
pub fn parse_tf(s: &str) -> Result<TransferFunction> {
    core_tf(&parse_points(s)?)
}

fn core_tf(points: &[[f64; 5]]) -> Result<TransferFunction> {
    let pts: Vec<ControlPoint> = points
        .iter()
        .map(|v| ControlPoint {
            density: v[0] as f32,
            rgb: [v[1] as f32, v[2] as f32, v[3] as f32],
            alpha: v[4] as f32,
        })
        .collect();
    Ok(TransferFunction::new(&pts)?)
}

/// The piecewise-linear value of `points` (by increasing `x`) at `x`,
/// constant beyond the ends; channels `1..5`.
fn eval(points: &[[f64; 5]], x: f64) -> [f64; 5] {
    let (Some(first), Some(last)) = (points.first(), points.last()) else {
        return [x, 0.0, 0.0, 0.0, 0.0];
    };
    let at = |p: &[f64; 5]| [x, p[1], p[2], p[3], p[4]];
    if x <= first[0] {
        return at(first);
    }
    if x >= last[0] {
        return at(last);
    }
    let k = points.partition_point(|p| p[0] <= x);
    let (a, b) = (points[k - 1], points[k]);
    let t = if b[0] > a[0] {
        (x - a[0]) / (b[0] - a[0])
    } else {
        0.0
    };
    std::array::from_fn(|c| if c == 0 { x } else { a[c] + t * (b[c] - a[c]) })
}

impl Spec {
    /// A preset name, a file (`.json`: `[d, r, g, b, a]` points over
    /// density, or a ParaView colour map with `RGBPoints`; `.vp`: a 3D
    /// Slicer volume property in data units) or `d,r,g,b,a;…` over density.
    pub fn parse(spec: &str) -> Result<Spec> {
        if let Some((_, units, points, _)) = PRESETS.iter().find(|p| p.0 == spec) {
            return Ok(Spec {
                points: parse_points(points)?,
                units: *units,
            });
        }
        let path = Path::new(spec);
        if spec.ends_with(".json") {
            return json(path);
        }
        if spec.ends_with(".vp") {
            return slicer(path);
        }
        if spec.contains(',') {
            return Ok(Spec {
                points: parse_points(spec)?,
                units: Units::Density,
            });
        }
        let names: Vec<&str> = PRESETS.iter().map(|p| p.0).collect();
        Err(Error::usage(format!(
            "unknown transfer function `{spec}` (presets: {}, auto; or a .json or .vp file, or d,r,g,b,a;…)",
            names.join(", ")
        )))
    }

    /// Fitted to the histogram of the volume's densities (through its
    /// window): transparent up to the end of the background's peak (the
    /// most common density — a scan's air, a map's zero — and as far above
    /// it as the histogram stays over a twentieth of that peak), then an
    /// opacity ramp to 0.3 per unit at the 99th percentile of what lies
    /// above; grey, brighter with density. (Below the background stays
    /// transparent: a signed map shows its positive side.)
    pub fn auto(vol: &Volume) -> Spec {
        const BINS: usize = 256;
        let mut h = [0u64; BINS];
        let n: usize = vol.dims().iter().product();
        for i in 0..n {
            let d = vol.density_f64(i).clamp(0.0, 1.0);
            h[((d * (BINS - 1) as f64).round() as usize).min(BINS - 1)] += 1;
        }
        let bin = |k: usize| k as f64 / (BINS - 1) as f64;
        let mode = (0..BINS)
            .max_by_key(|&k| (h[k], std::cmp::Reverse(k)))
            .unwrap_or(0);
        let end = (mode..BINS).find(|&k| h[k] * 20 < h[mode]).unwrap_or(mode);
        let above: u64 = h[end..].iter().sum();
        let mut seen = 0;
        let top = (end..BINS)
            .find(|&k| {
                seen += h[k];
                seen * 100 >= above * 99
            })
            .unwrap_or(BINS - 1)
            .max(end + 1)
            .min(BINS - 1);
        let (lo, hi) = (bin(end), bin(top).max(bin(end) + 1e-3));
        let mut points = vec![[0.0, 0.0, 0.0, 0.0, 0.0]];
        if lo > 0.0 {
            points.push([lo, 0.0, 0.0, 0.0, 0.0]);
        }
        points.push([hi.min(1.0), 1.0, 1.0, 1.0, 0.3]);
        if hi < 1.0 {
            points.push([1.0, 1.0, 1.0, 1.0, 0.3]);
        }
        Spec {
            points,
            units: Units::Density,
        }
    }

    /// Over normalised density through `window` (data units) — a function
    /// in data units mapped and cut at the window's ends.
    pub fn density_points(&self, (lo, hi): (f64, f64)) -> Vec<[f64; 5]> {
        let (x0, x1) = match self.units {
            Units::Density => return self.points.clone(),
            Units::Data => (lo, hi),
            Units::Relative => (
                self.points.first().map_or(0.0, |p| p[0]),
                self.points.last().map_or(1.0, |p| p[0]),
            ),
        };
        let span = if x1 > x0 { x1 - x0 } else { 1.0 };
        let mut out = vec![eval(&self.points, x0)];
        out.extend(
            self.points
                .iter()
                .filter(|p| p[0] > x0 && p[0] < x1)
                .copied(),
        );
        out.push(eval(&self.points, x1));
        for p in &mut out {
            p[0] = ((p[0] - x0) / span).clamp(0.0, 1.0);
        }
        out.dedup_by(|b, a| a[..] == b[..]);
        out
    }

    /// The core's transfer function through `window` (data units), its
    /// colours replaced by `colours` (a map over density) when given: the
    /// opacities stay as they are, the colours follow the map.
    pub fn resolve(
        &self,
        window: (f64, f64),
        colours: Option<&[[f32; 3]; 9]>,
    ) -> Result<TransferFunction> {
        let mut pts = self.density_points(window);
        if let Some(map) = colours {
            pts = with_colours(&pts, map);
        }
        core_tf(&pts)
    }
}

/// `points` (over density) with the colours of `map`: the points and as
/// many of the map's stops as fit in the core's limit.
fn with_colours(points: &[[f64; 5]], map: &[[f32; 3]; 9]) -> Vec<[f64; 5]> {
    let mut xs: Vec<f64> = points.iter().map(|p| p[0]).collect();
    let free = MAX_POINTS.saturating_sub(xs.len());
    // Every stop when they fit, else evenly spaced ones (both ends first).
    let stops: Vec<usize> = if free >= 9 {
        (0..9).collect()
    } else {
        (0..free)
            .map(|i| if free > 1 { i * 8 / (free - 1) } else { 8 })
            .collect()
    };
    xs.extend(stops.iter().map(|&k| k as f64 / 8.0));
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    xs.into_iter()
        .map(|x| {
            let a = eval(points, x)[4];
            let t = x.clamp(0.0, 1.0) * 8.0;
            let k = (t.floor() as usize).min(7);
            let f = t - k as f64;
            let c: [f64; 3] =
                std::array::from_fn(|i| map[k][i] as f64 * (1.0 - f) + map[k + 1][i] as f64 * f);
            [x, c[0], c[1], c[2], a]
        })
        .collect()
}

/// A `.json` transfer function: `[d, r, g, b, a]` (or `{d, r, g, b, a}`)
/// points over density, or a ParaView colour map (an object, or an array
/// of them, with `RGBPoints` `[x, r, g, b, …]` and optionally opacity
/// `Points` `[x, a, midpoint, sharpness, …]`; spanning the window as
/// ParaView rescales a preset to the data range; without `Points` an
/// opacity ramp from 0 to 0.3 per unit).
fn json(path: &Path) -> Result<Spec> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| Error::format(path, e))?;
    let paraview = match &v {
        serde_json::Value::Object(_) => Some(&v),
        serde_json::Value::Array(a) => a.first().filter(|f| f.get("RGBPoints").is_some()),
        _ => None,
    };
    let nums = |x: &serde_json::Value| -> Option<Vec<f64>> {
        x.as_array()?.iter().map(|v| v.as_f64()).collect()
    };
    if let Some(pv) = paraview {
        let rgb = pv
            .get("RGBPoints")
            .and_then(nums)
            .filter(|r| r.len() >= 4 && r.len() % 4 == 0)
            .ok_or_else(|| {
                Error::format(
                    path,
                    "a ParaView colour map needs RGBPoints [x, r, g, b, …]",
                )
            })?;
        let colours: Vec<[f64; 5]> = rgb
            .chunks_exact(4)
            .map(|c| [c[0], c[1], c[2], c[3], 0.0])
            .collect();
        let (x0, x1) = (colours[0][0], colours[colours.len() - 1][0]);
        let opacity: Vec<[f64; 5]> = match pv.get("Points").and_then(nums) {
            Some(p) if p.len() >= 4 && p.len() % 4 == 0 => p
                .chunks_exact(4)
                .map(|c| [c[0], 0.0, 0.0, 0.0, c[1]])
                .collect(),
            _ => vec![[x0, 0.0, 0.0, 0.0, 0.0], [x1, 0.0, 0.0, 0.0, 0.3]],
        };
        return merged(path, &colours, &opacity, Units::Relative);
    }
    let arr = v.as_array().ok_or_else(|| {
        Error::format(
            path,
            "expected a JSON array of control points or a ParaView colour map",
        )
    })?;
    let mut points = Vec::new();
    for (i, p) in arr.iter().enumerate() {
        let vals = match p {
            serde_json::Value::Array(_) => nums(p).filter(|v| v.len() == 5),
            serde_json::Value::Object(_) => ["d", "r", "g", "b", "a"]
                .iter()
                .map(|k| p.get(*k).and_then(|x| x.as_f64()))
                .collect(),
            _ => None,
        }
        .ok_or_else(|| {
            Error::format(
                path,
                format!(
                    "point {} is not [d, r, g, b, a] or {{d, r, g, b, a}}",
                    i + 1
                ),
            )
        })?;
        points.push([vals[0], vals[1], vals[2], vals[3], vals[4]]);
    }
    Ok(Spec {
        points,
        units: Units::Density,
    })
}

/// A 3D Slicer volume property (`.vp`): interpolation, shading, ambient,
/// diffuse, specular and power lines, then the scalar opacity (`2n x a …`),
/// the gradient opacity (ignored) and the colour (`4n x r g b …`), in data
/// units.
fn slicer(path: &Path) -> Result<Spec> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    let list = |i: usize, per: usize, what: &str| -> Result<Vec<f64>> {
        let line = lines
            .get(i)
            .ok_or_else(|| Error::format(path, format!("no {what} line (line {})", i + 1)))?;
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|x| x.parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| Error::format(path, format!("{what}: {e}")))?;
        match v.split_first() {
            Some((&n, rest))
                if n as usize == rest.len() && rest.len() % per == 0 && !rest.is_empty() =>
            {
                Ok(rest.to_vec())
            }
            _ => Err(Error::format(
                path,
                format!("{what} is not a count and {per}-tuples"),
            )),
        }
    };
    let opacity: Vec<[f64; 5]> = list(6, 2, "scalar opacity")?
        .chunks_exact(2)
        .map(|c| [c[0], 0.0, 0.0, 0.0, c[1]])
        .collect();
    let colours: Vec<[f64; 5]> = list(8, 4, "colour")?
        .chunks_exact(4)
        .map(|c| [c[0], c[1], c[2], c[3], 0.0])
        .collect();
    merged(path, &colours, &opacity, Units::Data)
}

/// Colour points and opacity points (each by increasing x) as one list.
fn merged(path: &Path, colours: &[[f64; 5]], opacity: &[[f64; 5]], units: Units) -> Result<Spec> {
    let sorted = |v: &[[f64; 5]]| v.windows(2).all(|w| w[0][0] <= w[1][0]);
    if !sorted(colours) || !sorted(opacity) {
        return Err(Error::format(path, "points are not in increasing order"));
    }
    let mut xs: Vec<f64> = colours.iter().chain(opacity).map(|p| p[0]).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup();
    if xs.len() > MAX_POINTS {
        return Err(Error::format(
            path,
            format!("{} distinct positions: more than the {MAX_POINTS} points a transfer function holds", xs.len()),
        ));
    }
    let points = xs
        .into_iter()
        .map(|x| {
            let c = eval(colours, x);
            [x, c[1], c[2], c[3], eval(opacity, x)[4]]
        })
        .collect();
    Ok(Spec { points, units })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn data_units_map_through_the_window_and_are_cut_at_its_ends() {
        let s = Spec::parse("ct-bone").unwrap();
        // The window the presets were once stated in gives the old points.
        let p = s.density_points((-1024.0, 3071.0));
        let want = [0.0, 0.33, 0.36, 0.5, 1.0];
        for (got, w) in p.iter().zip(want) {
            assert!((got[0] - w).abs() < 2e-4, "{p:?}");
        }
        // A narrower window keeps the part inside, exactly.
        let p = s.density_points((0.0, 1024.0));
        assert_eq!(p.first().unwrap()[0], 0.0);
        assert_eq!(p.last().unwrap()[0], 1.0);
        let alpha_at_450 = p
            .iter()
            .find(|q| (q[0] - 450.0 / 1024.0).abs() < 1e-12)
            .unwrap()[4];
        assert_eq!(alpha_at_450, 0.3);
        let inside = eval(&s.points, 0.0);
        assert_eq!(p[0][1..], inside[1..]);
    }

    #[test]
    fn colour_maps_keep_the_opacities() {
        let s = Spec::parse("mri-head").unwrap();
        let map = colour_map("viridis").unwrap();
        let with = with_colours(&s.density_points((0.0, 1.0)), map);
        for x in [0.0, 0.1, 0.2, 0.33, 0.5, 0.9, 1.0] {
            assert!(
                (eval(&with, x)[4] - eval(&s.points, x)[4]).abs() < 1e-12,
                "{x}"
            );
        }
        assert_eq!(eval(&with, 0.5)[1..4], map[4].map(f64::from));
        assert!(with.len() <= MAX_POINTS);
        assert!(colour_map("jet").is_err());
    }
}
