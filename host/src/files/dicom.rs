//! DICOM: a folder holding one series of slices, or one multi-frame file
//! (through `dicom-object` and `dicom-pixeldata`: native, RLE and JPEG
//! transfer syntaxes).
//!
//! Slices are sorted by their position along the slice normal (the cross
//! product of `ImageOrientationPatient`'s row and column directions), not
//! by file name or instance number; each slice's samples pass through its
//! own `RescaleSlope`/`RescaleIntercept` (so a CT is in Hounsfield units
//! and `--window` is given in them). The slice spacing comes from the
//! positions. A folder with more than one series, slices of different
//! sizes or orientations, duplicated or missing positions or unequal
//! spacing is refused with what was found.

use std::path::{Path, PathBuf};

use dicom_core::Tag;
use dicom_dictionary_std::tags;
use dicom_object::mem::InMemElement;
use dicom_object::{open_file, InMemDicomObject};
use dicom_pixeldata::PixelDecoder;

use super::{count, fail, finish, Data, Loaded, Orientation, Res};
use crate::budget;
use crate::error::Error;

/// Relative tolerance on equal slice spacing (and on a direction cosine).
const TOLERANCE: f64 = 1e-3;

/// One decoded image plane.
struct Slice {
    position: [f64; 3],
    row: [f64; 3],
    col: [f64; 3],
    /// Between rows, between columns (`PixelSpacing`).
    pixel: [f64; 2],
    size: [usize; 2],
    series: String,
    file: PathBuf,
    values: Vec<f32>,
}

/// Whether `path` looks like a DICOM file (the `DICM` mark after the
/// 128-byte preamble).
pub(super) fn is_dicom(path: &Path) -> bool {
    use std::io::Read;
    let mut head = [0u8; 132];
    // Only regular files: opening a FIFO would wait for a writer.
    std::fs::metadata(path).is_ok_and(|m| m.is_file())
        && std::fs::File::open(path)
            .and_then(|mut f| f.read_exact(&mut head))
            .is_ok()
        && &head[128..] == b"DICM"
}

/// Reads a folder of one series (or of the series `series` names), or one
/// (multi-frame) file.
pub(super) fn read(path: &Path, series: Option<&str>) -> Res<Loaded> {
    let files: Vec<PathBuf> = if path.is_dir() {
        let mut v: Vec<PathBuf> = std::fs::read_dir(path)
            .map_err(|e| Error::io(path, e))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file() && is_dicom(p))
            .collect();
        v.sort();
        v
    } else {
        vec![path.to_path_buf()]
    };
    if files.is_empty() {
        return fail(
            path,
            "a folder without DICOM files (none has the DICM mark)",
        );
    }
    let total: u64 = files
        .iter()
        .filter_map(|f| std::fs::metadata(f).ok())
        .map(|m| m.len())
        .sum();
    // Decoded f32 slices, then the volume: up to 8 bytes per 2-byte sample.
    budget::check(path.display(), Some(total.saturating_mul(4)))?;
    let mut slices = Vec::new();
    for f in &files {
        slices.extend(slices_of(f)?);
    }
    if slices.is_empty() {
        return fail(path, "no image slices (files without pixel data only)");
    }
    if let Some(uid) = series {
        slices.retain(|s| s.series == uid);
        if slices.is_empty() {
            return fail(path, format!("no slice of series {uid}"));
        }
    }
    let files = files
        .into_iter()
        .filter(|f| slices.iter().any(|s| &s.file == f))
        .collect();
    assemble(path, slices, files)
}

fn slices_of(file: &Path) -> Res<Vec<Slice>> {
    let obj = open_file(file)
        .map_err(|e| Error::format(file, format!("not a readable DICOM file ({e})")))?;
    if obj.element_opt(tags::PIXEL_DATA).ok().flatten().is_none() {
        return Ok(Vec::new()); // a DICOMDIR, a report, a presentation state
    }
    // Functional groups of an enhanced multi-frame file: per frame, else
    // shared, else the top level.
    let shared = items(&obj, tags::SHARED_FUNCTIONAL_GROUPS_SEQUENCE)
        .first()
        .cloned();
    let per_frame = items(&obj, tags::PER_FRAME_FUNCTIONAL_GROUPS_SEQUENCE);
    let nested = |groups: Option<&InMemDicomObject>, sq, tag, n| {
        groups
            .and_then(|g| items(g, sq).first().cloned())
            .and_then(|item| floats(&item, tag, n))
    };
    let in_groups = |frame: usize, sq, tag, n| {
        nested(per_frame.get(frame), sq, tag, n)
            .or_else(|| nested(shared.as_ref(), sq, tag, n))
            .or_else(|| floats(&obj, tag, n))
    };
    let series = get(&obj, tags::SERIES_INSTANCE_UID)
        .and_then(|e| {
            e.to_str()
                .ok()
                .map(|s| s.trim_end_matches('\0').trim().to_string())
        })
        .unwrap_or_default();
    let syntax = obj
        .meta()
        .transfer_syntax()
        .trim_end_matches('\0')
        .to_string();
    let pixels = obj.decode_pixel_data().map_err(|e| {
        Error::format(
            file,
            format!("pixel data not decodable in transfer syntax {syntax} ({e})"),
        )
    })?;
    if pixels.samples_per_pixel() != 1 {
        return fail(
            file,
            "colour images are not volumes (SamplesPerPixel is not 1)",
        );
    }
    let size = [pixels.columns() as usize, pixels.rows() as usize];
    let frames = pixels.number_of_frames() as usize;
    // Modality LUT (rescale slope and intercept, per frame) applied; 32-bit
    // samples (an RT dose grid) as stored, times their scaling.
    let values: Vec<f32> = match pixels.bits_allocated() {
        32 => {
            let signed = obj
                .element_opt(tags::PIXEL_REPRESENTATION)
                .ok()
                .flatten()
                .and_then(|e| e.to_int::<u16>().ok())
                == Some(1);
            let slope = floats(&obj, tags::RESCALE_SLOPE, 1)
                .or_else(|| floats(&obj, tags::DOSE_GRID_SCALING, 1))
                .map_or(1.0, |v| v[0]);
            let inter = floats(&obj, tags::RESCALE_INTERCEPT, 1).map_or(0.0, |v| v[0]);
            // Explicit VR big endian keeps the stored byte order.
            let big = syntax == "1.2.840.10008.1.2.2";
            pixels
                .data()
                .chunks_exact(4)
                .map(|c| {
                    // (Read as 16-bit words in native order: a big-endian
                    // file's high word comes first.)
                    let w = if big {
                        [c[2], c[3], c[0], c[1]]
                    } else {
                        [c[0], c[1], c[2], c[3]]
                    };
                    let v = if signed {
                        i32::from_le_bytes(w) as f64
                    } else {
                        u32::from_le_bytes(w) as f64
                    };
                    (v * slope + inter) as f32
                })
                .collect()
        }
        _ => pixels
            .to_vec()
            .map_err(|e| Error::format(file, format!("pixel data not convertible ({e})")))?,
    };
    if size[0] * size[1] * frames != values.len() || values.is_empty() {
        return fail(
            file,
            "pixel data do not match Rows x Columns x NumberOfFrames",
        );
    }
    let between = floats(&obj, tags::SPACING_BETWEEN_SLICES, 1).map(|v| v[0]);
    // An RT dose grid: each frame's offset along the normal from the first.
    let offsets = get(&obj, tags::GRID_FRAME_OFFSET_VECTOR)
        .and_then(|e| e.to_multi_float64().ok())
        .filter(|v| v.len() == frames && v.iter().all(|x| x.is_finite()));
    let mut out = Vec::with_capacity(frames);
    for (f, plane) in values.chunks_exact(size[0] * size[1]).enumerate() {
        let Some(o) = in_groups(
            f,
            tags::PLANE_ORIENTATION_SEQUENCE,
            tags::IMAGE_ORIENTATION_PATIENT,
            6,
        ) else {
            return fail(
                file,
                "no ImageOrientationPatient: the slice's place in the patient is unknown",
            );
        };
        let pixel = in_groups(f, tags::PIXEL_MEASURES_SEQUENCE, tags::PIXEL_SPACING, 2)
            .unwrap_or(vec![1.0, 1.0]);
        let first = in_groups(
            f,
            tags::PLANE_POSITION_SEQUENCE,
            tags::IMAGE_POSITION_PATIENT,
            3,
        );
        let position = match (first, per_frame.is_empty(), frames, between) {
            // One position per frame (or per file).
            (Some(p), false, _, _) | (Some(p), true, 1, _) => p,
            (Some(p), true, _, _) if offsets.is_some() => {
                let (n, d) = (normal(&o), offsets.as_ref().map_or(0.0, |v| v[f]));
                (0..3).map(|a| p[a] + n[a] * d).collect()
            }
            // A legacy multi-frame file: frames `between` apart along the normal.
            (Some(p), true, _, Some(d)) => {
                let n = normal(&o);
                (0..3).map(|a| p[a] + n[a] * d * f as f64).collect()
            }
            _ => return fail(file, "no ImagePositionPatient for each frame"),
        };
        out.push(Slice {
            position: [position[0], position[1], position[2]],
            row: [o[0], o[1], o[2]],
            col: [o[3], o[4], o[5]],
            pixel: [pixel[0], pixel[1]],
            size,
            series: series.clone(),
            file: file.to_path_buf(),
            values: plane.to_vec(),
        });
    }
    Ok(out)
}

fn get(o: &InMemDicomObject, tag: Tag) -> Option<&InMemElement> {
    o.element_opt(tag).ok().flatten()
}

/// `n` finite numbers of element `tag`.
fn floats(o: &InMemDicomObject, tag: Tag, n: usize) -> Option<Vec<f64>> {
    get(o, tag)
        .and_then(|e| e.to_multi_float64().ok())
        .filter(|v| v.len() == n && v.iter().all(|x| x.is_finite()))
}

/// The items of sequence `tag` (none when absent).
fn items(o: &InMemDicomObject, tag: Tag) -> Vec<InMemDicomObject> {
    get(o, tag)
        .and_then(|e| e.items())
        .map(|i| i.to_vec())
        .unwrap_or_default()
}

fn normal(o: &[f64]) -> [f64; 3] {
    [
        o[1] * o[5] - o[2] * o[4],
        o[2] * o[3] - o[0] * o[5],
        o[0] * o[4] - o[1] * o[3],
    ]
}

fn assemble(path: &Path, mut slices: Vec<Slice>, files: Vec<PathBuf>) -> Res<Loaded> {
    let mut series: Vec<(&str, usize)> = Vec::new();
    for s in &slices {
        match series.iter_mut().find(|(id, _)| *id == s.series) {
            Some(e) => e.1 += 1,
            None => series.push((&s.series, 1)),
        }
    }
    if series.len() > 1 {
        let list: Vec<String> = series
            .iter()
            .map(|(id, n)| format!("{id} ({n} slices)"))
            .collect();
        return fail(
            path,
            format!(
                "{} series mixed in one folder: {}; choose one with --series UID",
                series.len(),
                list.join(", ")
            ),
        );
    }
    let first = &slices[0];
    let (size, row, col, pixel) = (first.size, first.row, first.col, first.pixel);
    for s in &slices {
        if s.size != size {
            return fail(
                &s.file,
                format!(
                    "a {}x{} slice in a series of {}x{}",
                    s.size[0], s.size[1], size[0], size[1]
                ),
            );
        }
        let same = |a: [f64; 3], b: [f64; 3]| (0..3).all(|i| (a[i] - b[i]).abs() < TOLERANCE);
        if !same(s.row, row) || !same(s.col, col) {
            return fail(&s.file, "slices of different orientations in one series");
        }
    }
    if !(pixel.iter().all(|p| p.is_finite() && *p > 0.0)) {
        return fail(
            &first.file,
            format!("PixelSpacing {pixel:?} is not positive"),
        );
    }
    let n = normal(&[row[0], row[1], row[2], col[0], col[1], col[2]]);
    let along = |s: &Slice| (0..3).map(|a| s.position[a] * n[a]).sum::<f64>();
    slices.sort_by(|a, b| along(a).total_cmp(&along(b)));
    let d: Vec<f64> = slices
        .windows(2)
        .map(|w| along(&w[1]) - along(&w[0]))
        .collect();
    let step = if d.is_empty() {
        1.0
    } else {
        let mut sorted = d.clone();
        sorted.sort_by(f64::total_cmp);
        sorted[sorted.len() / 2]
    };
    for (i, gap) in d.iter().enumerate() {
        let (a, b) = (&slices[i], &slices[i + 1]);
        if *gap <= TOLERANCE * step.abs().max(1e-9) {
            return fail(
                path,
                format!(
                    "two slices at one position ({} and {})",
                    a.file.display(),
                    b.file.display()
                ),
            );
        }
        if (gap - step).abs() > TOLERANCE.max(0.01) * step {
            let missing = (gap / step).round() as i64 - 1;
            let why = if missing >= 1 {
                format!("{missing} slice(s) missing")
            } else {
                "unequal slice spacing".to_string()
            };
            return fail(
                path,
                format!(
                    "{why}: {gap:.4} mm between {} and {}, {step:.4} mm elsewhere",
                    a.file.display(),
                    b.file.display()
                ),
            );
        }
    }
    let dims = [size[0], size[1], slices.len()];
    count(path, dims)?;
    let spacing = [pixel[1], pixel[0], step];
    let mut values = Vec::with_capacity(dims.iter().product());
    for s in &slices {
        values.extend_from_slice(&s.values);
    }
    let mut loaded = finish(dims, spacing, Data::F32(values.into()));
    let scale = |v: [f64; 3], k: f64| v.map(|x| x * k);
    loaded.orientation = Some(Orientation::from_lps(
        [scale(row, pixel[1]), scale(col, pixel[0]), scale(n, step)],
        slices[0].position,
        "ImageOrientationPatient",
    ));
    loaded.files = files;
    Ok(loaded)
}
