//! The same volume however it is stored: DICOM series (written here with
//! `dicom-object`, slices shuffled) read back exactly, their defects
//! refused with what was found; and the MNI head as u8 and u16 NIfTI, u8
//! and i16 `.npy`, a reoriented NIfTI and a shuffled DICOM series renders
//! the same image as the u8 NIfTI, with defaults (the transfer function
//! fitted to each file too) and with the equivalent `--window`.

mod common;

use common::{dir, hisplat, mean_abs_u8, nifti1_header, npy_file, png_pixels, s, set_sform};
use dicom_core::{DataElement, PrimitiveValue, VR};
use dicom_dictionary_std::{tags, uids};
use dicom_object::{FileMetaTableBuilder, InMemDicomObject};
use hisplat_host::files::{load, Data};
use std::path::{Path, PathBuf};

/// How a series is written.
#[derive(Clone)]
struct Series {
    /// Row and column directions (LPS).
    row: [f64; 3],
    col: [f64; 3],
    /// Between rows, between columns.
    pixel: [f64; 2],
    /// Each slice's distance along the normal from the first.
    at: Vec<f64>,
    slope: f64,
    intercept: f64,
    uid: String,
}

impl Series {
    fn axial(n: usize, step: f64) -> Series {
        Series {
            row: [1.0, 0.0, 0.0],
            col: [0.0, 1.0, 0.0],
            pixel: [0.8, 0.6],
            at: (0..n).map(|k| k as f64 * step).collect(),
            slope: 2.0,
            intercept: -1024.0,
            uid: "1.2.826.0.1.3680043.2.1125.1".into(),
        }
    }

    fn normal(&self) -> [f64; 3] {
        let (r, c) = (self.row, self.col);
        [
            r[1] * c[2] - r[2] * c[1],
            r[2] * c[0] - r[0] * c[2],
            r[0] * c[1] - r[1] * c[0],
        ]
    }
}

fn ds(v: &[f64]) -> PrimitiveValue {
    PrimitiveValue::Strs(v.iter().map(|x| format!("{x}")).collect())
}

/// One slice object: `stored` samples (i16, before rescale), `cols` wide.
fn slice(
    s: &Series,
    rows: usize,
    cols: usize,
    stored: &[i16],
    k: usize,
    frames: usize,
) -> InMemDicomObject {
    let n = s.normal();
    let pos: Vec<f64> = (0..3).map(|a| 10.0 + n[a] * s.at[k]).collect();
    let mut o = InMemDicomObject::new_empty();
    let mut put = |tag, vr, v| {
        o.put(DataElement::new(tag, vr, v));
    };
    put(
        tags::SOP_CLASS_UID,
        VR::UI,
        PrimitiveValue::from(uids::CT_IMAGE_STORAGE),
    );
    put(
        tags::SOP_INSTANCE_UID,
        VR::UI,
        PrimitiveValue::from(format!("{}.{k}", s.uid)),
    );
    put(
        tags::SERIES_INSTANCE_UID,
        VR::UI,
        PrimitiveValue::from(s.uid.as_str()),
    );
    put(tags::MODALITY, VR::CS, PrimitiveValue::from("CT"));
    // Instance numbers that disagree with the positions on purpose.
    put(
        tags::INSTANCE_NUMBER,
        VR::IS,
        PrimitiveValue::from(format!("{}", 1000 - 7 * k as i64)),
    );
    put(tags::IMAGE_POSITION_PATIENT, VR::DS, ds(&pos));
    put(
        tags::IMAGE_ORIENTATION_PATIENT,
        VR::DS,
        ds(&[s.row, s.col].concat()),
    );
    put(tags::PIXEL_SPACING, VR::DS, ds(&s.pixel));
    put(tags::SAMPLES_PER_PIXEL, VR::US, PrimitiveValue::from(1u16));
    put(
        tags::PHOTOMETRIC_INTERPRETATION,
        VR::CS,
        PrimitiveValue::from("MONOCHROME2"),
    );
    put(tags::ROWS, VR::US, PrimitiveValue::from(rows as u16));
    put(tags::COLUMNS, VR::US, PrimitiveValue::from(cols as u16));
    put(tags::BITS_ALLOCATED, VR::US, PrimitiveValue::from(16u16));
    put(tags::BITS_STORED, VR::US, PrimitiveValue::from(16u16));
    put(tags::HIGH_BIT, VR::US, PrimitiveValue::from(15u16));
    put(
        tags::PIXEL_REPRESENTATION,
        VR::US,
        PrimitiveValue::from(1u16),
    );
    put(tags::RESCALE_SLOPE, VR::DS, ds(&[s.slope]));
    put(tags::RESCALE_INTERCEPT, VR::DS, ds(&[s.intercept]));
    if frames > 1 {
        put(
            tags::NUMBER_OF_FRAMES,
            VR::IS,
            PrimitiveValue::from(format!("{frames}")),
        );
        put(
            tags::SPACING_BETWEEN_SLICES,
            VR::DS,
            ds(&[s.at[1] - s.at[0]]),
        );
    }
    let words: Vec<u16> = stored.iter().map(|&v| v as u16).collect();
    put(tags::PIXEL_DATA, VR::OW, PrimitiveValue::U16(words.into()));
    o
}

fn save(o: InMemDicomObject, path: &Path, k: usize, uid: &str) {
    let meta = FileMetaTableBuilder::new()
        .transfer_syntax(uids::EXPLICIT_VR_LITTLE_ENDIAN)
        .media_storage_sop_class_uid(uids::CT_IMAGE_STORAGE)
        .media_storage_sop_instance_uid(format!("{uid}.{k}"));
    o.with_meta(meta).unwrap().write_to_file(path).unwrap();
}

/// Writes `stored` (x fastest, `dims`) as one file per slice into `folder`,
/// named in an order unrelated to their positions.
fn write_series(folder: &Path, s: &Series, dims: [usize; 3], stored: &[i16]) -> Vec<PathBuf> {
    std::fs::create_dir_all(folder).unwrap();
    let plane = dims[0] * dims[1];
    (0..dims[2])
        .map(|k| {
            let name = folder.join(format!("IM{:04}", (k * 37 + 11) % 1009));
            let o = slice(
                s,
                dims[1],
                dims[0],
                &stored[k * plane..(k + 1) * plane],
                k,
                1,
            );
            save(o, &name, k, &s.uid);
            name
        })
        .collect()
}

fn f32s(d: &Data) -> Vec<f32> {
    match d {
        Data::U8(v) => v.iter().map(|&x| x as f32).collect(),
        Data::U16(v) => v.iter().map(|&x| x as f32).collect(),
        Data::F32(v) => v.to_vec(),
    }
}

#[test]
fn dicom_series_read_back_sorted_rescaled_and_oriented() {
    let d = dir("dicom");
    let dims = [6usize, 5, 4];
    let stored: Vec<i16> = (0..120).map(|i| (i * 13 % 97) as i16 - 40).collect();
    let hu: Vec<f32> = stored.iter().map(|&v| 2.0 * v as f32 - 1024.0).collect();
    let ser = Series::axial(4, 1.25);
    let folder = d.join("ct");
    write_series(&folder, &ser, dims, &stored);
    std::fs::write(folder.join("README.txt"), "not DICOM").unwrap();
    let l = load(&folder, None).unwrap();
    assert_eq!(l.dims, dims);
    assert_eq!(f32s(&l.data), hu, "slices by position, rescaled to HU");
    assert_eq!(l.spacing, [0.6, 0.8, 1.25]);
    // LPS storage with axial rows and columns: x runs left, y posterior.
    let o = l.orientation.unwrap();
    assert_eq!(o.code().as_deref(), Some("LPS"));
    assert_eq!(o.origin, [-10.0, -10.0, 10.0]);
    // The default window is the data range in HU, and the image renders.
    let out = d.join("ct.png");
    assert!(hisplat(&[
        "render",
        "--input",
        s(&folder),
        "--size",
        "16x16",
        "-o",
        s(&out)
    ]));
    // A single multi-frame file holds the same volume.
    let mf = d.join("multi.dcm");
    save(
        slice(&ser, dims[1], dims[0], &stored, 0, dims[2]),
        &mf,
        0,
        &ser.uid,
    );
    let m = load(&mf, None).unwrap();
    assert_eq!(
        (m.dims, f32s(&m.data), m.spacing),
        (dims, hu.clone(), l.spacing)
    );
    // The slice normal decides the order, not file names: reversed
    // positions along a sagittal normal read back reversed.
    let sag = Series {
        row: [0.0, 1.0, 0.0],
        col: [0.0, 0.0, -1.0],
        at: vec![3.0, 2.0, 1.0, 0.0],
        ..ser.clone()
    };
    let f2 = d.join("sag");
    write_series(&f2, &sag, dims, &stored);
    let r = load(&f2, None).unwrap();
    let plane = dims[0] * dims[1];
    let flipped: Vec<f32> = (0..4)
        .rev()
        .flat_map(|k| hu[k * plane..(k + 1) * plane].to_vec())
        .collect();
    assert_eq!(f32s(&r.data), flipped);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn dicom_defects_are_refused_with_what_was_found() {
    let d = dir("dicom-bad");
    let dims = [4usize, 3, 5];
    let stored = vec![7i16; 60];
    let case = |name: &str, s: &Series, tweak: &dyn Fn(&Path, &[PathBuf])| -> String {
        let folder = d.join(name);
        let files = write_series(&folder, s, dims, &stored);
        tweak(&folder, &files);
        load(&folder, None).unwrap_err().to_string()
    };
    let ok = Series::axial(5, 2.0);
    let mut gap = ok.clone();
    gap.at = vec![0.0, 2.0, 4.0, 8.0, 10.0];
    assert!(case("gap", &gap, &|_, _| ()).contains("1 slice(s) missing"));
    let mut uneven = ok.clone();
    uneven.at = vec![0.0, 2.0, 4.0, 5.0, 7.0];
    assert!(case("uneven", &uneven, &|_, _| ()).contains("unequal slice spacing"));
    let mut dup = ok.clone();
    dup.at = vec![0.0, 2.0, 2.0, 4.0, 6.0];
    assert!(case("dup", &dup, &|_, _| ()).contains("two slices at one position"));
    let other = Series {
        uid: "1.2.3.99".into(),
        ..ok.clone()
    };
    let mixed = case("mixed", &ok, &|folder, _| {
        write_series(
            &folder.join("..").join("mixed"),
            &Series {
                at: vec![20.0; 5],
                ..other.clone()
            },
            [4, 3, 1],
            &stored[..12],
        );
    });
    assert!(
        mixed.contains("2 series mixed") && mixed.contains("--series"),
        "{mixed}"
    );
    // --series picks one (the other series took one of its file names).
    let opts = hisplat_host::files::Options {
        series: Some(ok.uid.clone()),
        ..Default::default()
    };
    let one = hisplat_host::files::load_with(&d.join("mixed"), &opts).unwrap();
    assert_eq!(one.dims, [4, 3, 4]);
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    assert!(load(&empty, None)
        .unwrap_err()
        .to_string()
        .contains("without DICOM files"));
    std::fs::remove_dir_all(&d).ok();
}

/// The image `hisplat render ARGS` writes, as bytes of its PNG's pixels.
fn render(args: &[&str], out: &Path) -> Vec<u8> {
    let mut all = vec!["render", "--size", "96x96", "--threads", "1"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["-o", s(out)]);
    assert!(hisplat(&all), "{all:?}");
    png_pixels(out)
}

/// A single-file NIfTI-1 (`datatype`, little-endian samples) whose sform
/// has the given columns (RAS per voxel step) and no qform.
fn nifti(
    dims: [usize; 3],
    datatype: i16,
    bitpix: i16,
    body: &[u8],
    cols: [[f32; 3]; 3],
) -> Vec<u8> {
    let mut h = nifti1_header(dims, datatype, bitpix);
    set_sform(&mut h, cols, [0.0; 3]);
    h.extend_from_slice(body);
    h
}

#[test]
fn the_mni_head_renders_the_same_however_it_is_stored() {
    let head = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/mni.nii.gz");
    let l = load(&head, None).unwrap();
    let Data::U8(v) = &l.data else {
        panic!("the head is u8")
    };
    assert_eq!(
        l.range(),
        (0.0, 255.0),
        "u8 data using its whole range (the equivalences below rely on it)"
    );
    let dims = l.dims;
    let d = dir("head");
    let ident = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let n = v.len();
    let mut files: Vec<(String, PathBuf, Vec<&str>)> = Vec::new();
    // u16 NIfTI, 0…1020: the data-range window; or --window 0,1020.
    let u16s: Vec<u8> = v
        .iter()
        .flat_map(|&x| (x as u16 * 4).to_le_bytes())
        .collect();
    let p = d.join("u16.nii");
    std::fs::write(&p, nifti(dims, 512, 16, &u16s, ident)).unwrap();
    files.push(("u16 NIfTI".into(), p.clone(), vec![]));
    files.push((
        "u16 NIfTI --window 0,1020".into(),
        p,
        vec!["--window", "0,1020"],
    ));
    // u8 and i16 .npy (a[z, y, x], the volume's memory order).
    let shape = [dims[2], dims[1], dims[0]];
    let p = d.join("u8.npy");
    std::fs::write(&p, npy_file("|u1", false, shape, v)).unwrap();
    files.push(("u8 npy".into(), p, vec![]));
    let i16s: Vec<u8> = v
        .iter()
        .flat_map(|&x| (x as i16 - 300).to_le_bytes())
        .collect();
    let p = d.join("i16.npy");
    std::fs::write(&p, npy_file("<i2", false, shape, &i16s)).unwrap();
    files.push(("i16 npy".into(), p.clone(), vec![]));
    files.push((
        "i16 npy --window -300,-45".into(),
        p,
        vec!["--window", "-300,-45"],
    ));
    // Reoriented: stored PSL (x posterior, y superior, z left).
    let mut psl = vec![0u8; n];
    let (nx, ny, nz) = (dims[0], dims[1], dims[2]);
    for x in 0..nx {
        for y in 0..ny {
            for z in 0..nz {
                let (i, j, k) = (ny - 1 - y, z, nx - 1 - x);
                psl[i + ny * (j + nz * k)] = v[x + nx * (y + ny * z)];
            }
        }
    }
    let p = d.join("psl.nii");
    let cols = [[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]];
    std::fs::write(&p, nifti([ny, nz, nx], 2, 8, &psl, cols)).unwrap();
    files.push(("PSL NIfTI".into(), p, vec![]));
    // A shuffled DICOM series: axial LPS slices, CT-style rescale.
    let mut lps = vec![0i16; n];
    for z in 0..nz {
        for y in 0..ny {
            for x in 0..nx {
                lps[(nx - 1 - x) + nx * ((ny - 1 - y) + ny * z)] =
                    v[x + nx * (y + ny * z)] as i16 * 3 - 7;
            }
        }
    }
    let ser = Series {
        pixel: [1.0, 1.0],
        slope: 0.5,
        intercept: 100.0,
        ..Series::axial(nz, 1.0)
    };
    let folder = d.join("dicom");
    write_series(&folder, &ser, dims, &lps);
    files.push(("DICOM series".into(), folder.clone(), vec![]));
    // Hounsfield-like units: 0.5 (3 v - 7) + 100 = 1.5 v + 96.5.
    files.push((
        "DICOM --window 96.5,479".into(),
        folder,
        vec!["--window", "96.5,479"],
    ));

    // A preset from the left; from above the default, fitted to each file's
    // histogram (the same densities: the same function).
    let tf_preset = ["--tf", "mri-head"];
    for (view, tf) in [
        (["--view", "left"], &tf_preset[..]),
        (["--view", "superior"], &[][..]),
    ] {
        let reference = render(
            &[&["--input", s(&head)], &view[..], tf].concat(),
            &d.join("ref.png"),
        );
        for (name, path, extra) in &files {
            let img = render(
                &[&["--input", s(path)], &view[..], tf, &extra[..]].concat(),
                &d.join("x.png"),
            );
            let m = mean_abs_u8(&img, &reference);
            eprintln!("{name} {view:?}: mean difference {m:.4} grey levels");
            assert!(m <= 0.5, "{name} {view:?}: {m}");
        }
    }
    std::fs::remove_dir_all(&d).ok();
}

/// Every sample of `src` (x fastest) stored with axis `order[0]` fastest.
fn stored<T: Copy>(src: &[T], dims: [usize; 3], order: [usize; 3]) -> Vec<T> {
    let mut out = src.to_vec();
    let (f, m) = (dims[order[0]], dims[order[1]]);
    for z in 0..dims[2] {
        for y in 0..dims[1] {
            for x in 0..dims[0] {
                let p = [x, y, z];
                out[p[order[0]] + f * (p[order[1]] + m * p[order[2]])] =
                    src[x + dims[0] * (y + dims[1] * z)];
            }
        }
    }
    out
}

#[test]
fn a_volume_stored_in_any_order_renders_the_same_bits() {
    use hisplat_core::{Bricks, Method, Samples, Volume, Q16};
    let dims = [13, 11, 9];
    // A blob off centre, with ripples (`grid` gives each side's fraction).
    let density = |p: [f64; 3]| {
        let r = (p[0] - 0.5).hypot(p[1] - 0.4).hypot(p[2] - 0.55) * 2.2;
        (255.0 * (1.0 - r).clamp(0.0, 1.0) + 7.0 * (p[0] * 23.0 + p[1] * 11.0).sin())
            .clamp(0.0, 255.0)
    };
    let u8s: Vec<u8> = common::grid(dims, |p| density(p) as u8);
    let f32s: Vec<f32> = u8s.iter().map(|&v| v as f32 * 3.0 - 100.0).collect();
    let mut table = vec![0f32; 256];
    let plain = Volume::new(Samples::U8(&u8s), dims)
        .unwrap()
        .with_spacing([1.0, 1.2, 0.9])
        .unwrap();
    let windowed = plain.with_window(20.0, 230.0).unwrap();
    windowed.fill_densities(&mut table).unwrap();
    let mut bricks = vec![[0f32; 2]; Bricks::len(dims)];
    let u8_vol = windowed.with_densities(&table).unwrap();
    let u8_vol = u8_vol
        .with_bricks(Bricks::build(&u8_vol, &mut bricks).unwrap())
        .unwrap();
    let f32_vol = Volume::new(Samples::F32(&f32s), dims)
        .unwrap()
        .with_window(-40.0, 600.0)
        .unwrap();
    let bits = |r: hisplat_host::Rendered| -> Vec<u32> {
        r.linear
            .iter()
            .flatten()
            .chain(&r.alpha)
            .map(|v| v.to_bits())
            .collect()
    };
    let orders = [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ];
    let (u8_copies, f32_copies): (Vec<_>, Vec<_>) = orders
        .iter()
        .map(|&o| (stored(&u8s, dims, o), stored(&f32s, dims, o)))
        .unzip();
    let mut methods = common::METHODS.map(|m| common::tuned(m, 0.5, 2)).to_vec();
    methods.push(Method::Fast);
    for (view, method) in [(90.0, 0.0), (20.0, 15.0), (10.0, 80.0)]
        .into_iter()
        .flat_map(|v| methods.iter().map(move |&m| (v, m)))
    {
        let mut scene = common::smooth_scene(method, 24, 20, (view.0, view.1, 1.2));
        if method == Method::Fast {
            // Pre-integrated, a plane every two slices.
            (scene.preintegration, scene.stride) = (Some(16), 2);
        }
        let frames = |vol: Volume| {
            let tiles = hisplat_host::bands(24, 20, 7);
            (
                bits(common::render_tiles::<f32>(&scene, vol, &tiles)),
                bits(common::render_tiles::<Q16>(&scene, vol, &tiles)),
            )
        };
        let (u8_ref, f32_ref) = (frames(u8_vol), frames(f32_vol));
        for (k, &o) in orders.iter().enumerate() {
            let u8_copy = u8_vol.reordered(Samples::U8(&u8_copies[k]), o).unwrap();
            let f32_copy = f32_vol.reordered(Samples::F32(&f32_copies[k]), o).unwrap();
            assert!(frames(u8_copy) == u8_ref, "u8 {o:?} {method:?} {view:?}");
            assert!(frames(f32_copy) == f32_ref, "f32 {o:?} {method:?} {view:?}");
        }
    }
    // What the copy must be, and what cannot read one.
    assert!(u8_vol
        .reordered(Samples::U8(&u8_copies[3]), [1, 1, 0])
        .is_err());
    assert!(u8_vol
        .reordered(Samples::U8(&u8_copies[3]), [1, 2, 3])
        .is_err());
    assert!(u8_vol
        .reordered(Samples::U8(&u8_copies[3][1..]), [1, 2, 0])
        .is_err());
    assert!(u8_vol
        .reordered(Samples::F32(&f32_copies[3]), [1, 2, 0])
        .is_err());
    let copy = plain
        .reordered(Samples::U8(&u8_copies[3]), [1, 2, 0])
        .unwrap();
    assert!(Bricks::build(&copy, &mut vec![[0f32; 2]; Bricks::len(dims)]).is_err());
    // A copy in x-fastest order is the volume itself.
    assert!(plain
        .reordered(Samples::U8(&u8s), [0, 1, 2])
        .unwrap()
        .x_fastest());
    assert!(!copy.x_fastest());
    // Slices across the axis stored slowest are contiguous: z as loaded,
    // x in the copy across x; none past z.
    let slowest = |v: &Volume| (0..4).map(|a| v.slices_contiguous(a)).collect::<Vec<_>>();
    assert_eq!(slowest(&plain), [false, false, true, false]);
    assert_eq!(slowest(&copy), [true, false, false, false]);
}

#[test]
fn frames_after_the_first_read_the_copy_across_x_and_render_the_same() {
    // The CLI renders a job's second frame across x (and every one after)
    // from its copy of the samples stored across x: the last of `--repeat
    // 2` is that frame.
    let head = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/mni.nii.gz");
    let d = dir("copy-across-x");
    let view = ["--azimuth", "90", "--elevation", "10", "--input", s(&head)];
    for extra in [
        &["--method", "fast"][..],
        &[
            "--method",
            "fast",
            "--stride",
            "3",
            "--preintegration",
            "32",
        ],
        &["--method", "complete", "--numeric", "fixed"],
        &["--method", "standard"],
        &["--method", "intermediate", "--skip-empty", "off"],
    ] {
        let once = render(&[&view[..], extra].concat(), &d.join("once.png"));
        let twice = render(
            &[&view[..], extra, &["--repeat", "2"]].concat(),
            &d.join("twice.png"),
        );
        assert!(once == twice, "{extra:?}");
    }
    std::fs::remove_dir_all(&d).ok();
}
