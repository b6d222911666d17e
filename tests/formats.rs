//! Format holes closed, each on a fixture the test writes itself: NRRD
//! type spellings and `byte skip`, compressed MetaImage, an Analyze/NIfTI
//! pair named by its `.img`, NIfTI written gzip-compressed with its
//! orientation and units set, `.npy` of every type, byte order and axis
//! order, NIfTI-2, and the frames of 4D files.

mod common;

use common::{dir, hisplat, npy_file, s};
use hisplat_host::files::{load, Data};
use std::io::Write as _;

/// Eight i16 samples and their little-endian bytes.
fn samples() -> (Vec<i16>, Vec<u8>) {
    let v: Vec<i16> = vec![-300, -1, 0, 1, 2, 1000, 32767, -32768];
    let b = v.iter().flat_map(|x| x.to_le_bytes()).collect();
    (v, b)
}

fn as_f32(v: &[i16]) -> Data {
    Data::F32(v.iter().map(|&x| x as f32).collect())
}

#[test]
fn nrrd_type_spellings_and_byte_skip() {
    let d = dir("nrrd");
    let (v, b) = samples();
    let head = |ty: &str, extra: &str| {
        format!("NRRD0004\ntype: {ty}\ndimension: 3\nsizes: 2 2 2\nendian: little\nencoding: raw\n{extra}")
    };
    for ty in ["short int", "signed short int", "int16_t"] {
        let p = d.join("t.nrrd");
        let mut f = head(ty, "\n").into_bytes();
        f.extend(&b);
        std::fs::write(&p, f).unwrap();
        assert_eq!(load(&p, None).unwrap().data, as_f32(&v), "type: {ty}");
    }
    // Attached, three bytes to skip before the data.
    let p = d.join("skip.nrrd");
    let mut f = head("short", "byte skip: 3\n\n").into_bytes();
    f.extend([9, 9, 9]);
    f.extend(&b);
    std::fs::write(&p, f).unwrap();
    assert_eq!(load(&p, None).unwrap().data, as_f32(&v));
    // Detached, -1: the data are the file's last bytes.
    let raw = d.join("tail.raw");
    let mut junk = vec![7u8; 37];
    junk.extend(&b);
    std::fs::write(&raw, junk).unwrap();
    let p = d.join("tail.nhdr");
    std::fs::write(&p, head("short", "byte skip: -1\ndata file: tail.raw\n")).unwrap();
    let l = load(&p, None).unwrap();
    assert_eq!(l.data, as_f32(&v));
    assert!(l.files.contains(&raw), "the data file is named as read");
    // gzip: the skip applies to the decompressed bytes.
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    gz.write_all(&[1, 2]).unwrap();
    gz.write_all(&b).unwrap();
    let p = d.join("gz.nrrd");
    let mut f = head("short", "byte skip: 2\n\n")
        .replace("encoding: raw", "encoding: gzip")
        .into_bytes();
    f.extend(gz.finish().unwrap());
    std::fs::write(&p, f).unwrap();
    assert_eq!(load(&p, None).unwrap().data, as_f32(&v));
    // Nonsense skips are refused.
    std::fs::write(&p, head("short", "byte skip: -5\n\n")).unwrap();
    assert!(load(&p, None).is_err());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn compressed_metaimage_reads() {
    let d = dir("mha");
    let (v, b) = samples();
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::fast());
    z.write_all(&b).unwrap();
    let packed = z.finish().unwrap();
    let head = |file: &str| {
        format!("ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_SHORT\nCompressedData = True\nCompressedDataSize = {}\nElementDataFile = {file}\n", packed.len())
    };
    let p = d.join("local.mha");
    let mut f = head("LOCAL").into_bytes();
    f.extend(&packed);
    std::fs::write(&p, f).unwrap();
    assert_eq!(load(&p, None).unwrap().data, as_f32(&v));
    std::fs::write(d.join("v.zraw"), &packed).unwrap();
    let p = d.join("file.mhd");
    std::fs::write(&p, head("v.zraw")).unwrap();
    assert_eq!(load(&p, None).unwrap().data, as_f32(&v));
    // A damaged stream is an error, not garbage.
    std::fs::write(d.join("v.zraw"), &packed[..packed.len() / 2]).unwrap();
    assert!(load(&p, None).is_err());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_pair_named_by_its_img_reads_through_its_header() {
    let d = dir("img");
    let (v, b) = samples();
    let mut h = vec![0u8; 348];
    h[0..4].copy_from_slice(&348i32.to_le_bytes());
    for (i, x) in [3i16, 2, 2, 2, 1, 1, 1, 1].iter().enumerate() {
        h[40 + 2 * i..42 + 2 * i].copy_from_slice(&x.to_le_bytes());
    }
    h[70..72].copy_from_slice(&4i16.to_le_bytes()); // int16
    h[72..74].copy_from_slice(&16i16.to_le_bytes());
    for i in 0..8 {
        h[76 + 4 * i..80 + 4 * i].copy_from_slice(&1f32.to_le_bytes());
    }
    h[344..348].copy_from_slice(b"ni1\0");
    std::fs::write(d.join("pair.hdr"), &h).unwrap();
    std::fs::write(d.join("pair.img"), &b).unwrap();
    let by_img = load(&d.join("pair.img"), None).unwrap();
    assert_eq!(by_img.data, as_f32(&v));
    // Both files are named as read, each once, the given one first.
    assert_eq!(by_img.files, [d.join("pair.img"), d.join("pair.hdr")]);
    let by_hdr = load(&d.join("pair.hdr"), None).unwrap();
    assert_eq!(
        (by_img.dims, by_img.spacing, &by_img.data),
        (by_hdr.dims, by_hdr.spacing, &by_hdr.data)
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn nifti_written_gzipped_with_orientation_and_units() {
    let d = dir("niigz");
    let p = d.join("ph.nii.gz");
    assert!(hisplat(&["phantom", "shells:12", "-o", s(&p)]));
    let ph = hisplat_host::phantom::by_name("shells:12").unwrap();
    let l = load(&p, None).unwrap();
    assert_eq!(
        (l.dims, l.data.clone()),
        (ph.dims, Data::F32(ph.data.clone().into()))
    );
    // The header: millimetres, qform and sform code 1, the volume centred.
    let mut raw = Vec::new();
    std::io::Read::read_to_end(
        &mut flate2::read::GzDecoder::new(&std::fs::read(&p).unwrap()[..]),
        &mut raw,
    )
    .unwrap();
    let f32_at = |o: usize| f32::from_le_bytes(raw[o..o + 4].try_into().unwrap());
    let i16_at = |o: usize| i16::from_le_bytes(raw[o..o + 2].try_into().unwrap());
    assert_eq!((raw[123], i16_at(252), i16_at(254)), (2, 1, 1));
    assert_eq!((f32_at(280), f32_at(292)), (1.0, -5.5)); // srow_x: spacing, origin
    std::fs::remove_dir_all(&d).ok();
}

/// `--spacing` replaces a file's own spacing: the render equals the one of
/// the same samples stored with that spacing.
#[test]
fn spacing_overrides_the_files() {
    let d = dir("spacing");
    let ph = hisplat_host::phantom::by_name("ripples:12").unwrap();
    let (a, b) = (d.join("a.nii"), d.join("b.nrrd"));
    hisplat_host::files::save(&a, ph.dims, [1.0; 3], &ph.data).unwrap();
    hisplat_host::files::save(&b, ph.dims, [1.0, 1.0, 2.0], &ph.data).unwrap();
    let render = |input: &std::path::Path, extra: &[&str], out: &str| {
        let o = d.join(out);
        let args = [
            &[
                "render",
                "--size",
                "32x32",
                "--azimuth",
                "60",
                "--input",
                s(input),
            ][..],
            extra,
            &["-o", s(&o)],
        ]
        .concat();
        assert!(hisplat(&args));
        std::fs::read(o).unwrap()
    };
    let overridden = render(&a, &["--spacing", "1,1,2"], "o.png");
    assert_eq!(overridden, render(&b, &[], "b.png"));
    assert_ne!(overridden, render(&a, &[], "a.png"));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn npy_every_type_byte_order_and_axis_order() {
    use hisplat_host::files::{load_with, Options};
    use hisplat_host::npy::Axes;
    let d = dir("npy");
    // A 4 x 3 x 2 volume (x fastest) with distinct values -60..55.
    let dims = [4usize, 3, 2];
    let vol: Vec<i32> = (0..24).map(|i| 5 * i - 60).collect();
    let at = |x: usize, y: usize, z: usize| vol[x + 4 * (y + 3 * z)];
    // Each element as stored, for an array whose index k is volume axis
    // axes[k], in C or Fortran storage order.
    let stored = |axes: [usize; 3], fortran: bool| -> Vec<i32> {
        let shape = axes.map(|a| dims[a]);
        let mut out = vec![0; 24];
        for i0 in 0..shape[0] {
            for i1 in 0..shape[1] {
                for i2 in 0..shape[2] {
                    let mut p = [0; 3];
                    p[axes[0]] = i0;
                    p[axes[1]] = i1;
                    p[axes[2]] = i2;
                    let off = if fortran {
                        i0 + shape[0] * (i1 + shape[1] * i2)
                    } else {
                        i2 + shape[2] * (i1 + shape[1] * i0)
                    };
                    out[off] = at(p[0], p[1], p[2]);
                }
            }
        }
        out
    };
    type Enc = fn(i32, bool) -> Vec<u8>;
    let types: [(&str, Enc); 8] = [
        ("i1", |v, _| vec![v as i8 as u8]),
        ("i2", |v, be| {
            if be {
                (v as i16).to_be_bytes().to_vec()
            } else {
                (v as i16).to_le_bytes().to_vec()
            }
        }),
        ("u4", |v, be| {
            if be {
                ((v + 60) as u32).to_be_bytes().to_vec()
            } else {
                ((v + 60) as u32).to_le_bytes().to_vec()
            }
        }),
        ("i4", |v, be| {
            if be {
                v.to_be_bytes().to_vec()
            } else {
                v.to_le_bytes().to_vec()
            }
        }),
        ("f4", |v, be| {
            if be {
                (v as f32).to_be_bytes().to_vec()
            } else {
                (v as f32).to_le_bytes().to_vec()
            }
        }),
        ("f8", |v, be| {
            if be {
                (v as f64).to_be_bytes().to_vec()
            } else {
                (v as f64).to_le_bytes().to_vec()
            }
        }),
        ("u1", |v, _| vec![(v + 60) as u8]),
        ("u2", |v, be| {
            if be {
                ((v + 60) as u16).to_be_bytes().to_vec()
            } else {
                ((v + 60) as u16).to_le_bytes().to_vec()
            }
        }),
    ];
    let p = d.join("a.npy");
    for (ty, enc) in types {
        let unsigned = ty.starts_with('u');
        let expect: Vec<f64> = vol
            .iter()
            .map(|&v| (v + if unsigned { 60 } else { 0 }) as f64)
            .collect();
        for (axes, name) in [([2, 1, 0], "zyx"), ([0, 1, 2], "xyz"), ([1, 2, 0], "yzx")] {
            for fortran in [false, true] {
                for be in [false, true] {
                    let body: Vec<u8> = stored(axes, fortran)
                        .iter()
                        .flat_map(|&v| enc(v, be))
                        .collect();
                    let descr = format!(
                        "{}{ty}",
                        if ty.ends_with('1') {
                            '|'
                        } else if be {
                            '>'
                        } else {
                            '<'
                        }
                    );
                    std::fs::write(&p, npy_file(&descr, fortran, axes.map(|a| dims[a]), &body))
                        .unwrap();
                    let opts = Options {
                        axes: Axes::parse(name).unwrap(),
                        ..Options::default()
                    };
                    let l = load_with(&p, &opts).unwrap_or_else(|e| panic!("{descr} {name}: {e}"));
                    assert_eq!(l.dims, dims, "{descr} {name} fortran {fortran}");
                    let got: Vec<f64> = match &l.data {
                        Data::U8(v) => v.iter().map(|&x| x as f64).collect(),
                        Data::U16(v) => v.iter().map(|&x| x as f64).collect(),
                        Data::F32(v) => v.iter().map(|&x| x as f64).collect(),
                    };
                    assert_eq!(got, expect, "{descr} {name} fortran {fortran}");
                    // u1 and u2 keep their type; the rest are converted.
                    assert_eq!(
                        matches!(l.data, Data::F32(_)),
                        !matches!(ty, "u1" | "u2"),
                        "{descr}"
                    );
                }
            }
        }
    }
    // What is refused says why.
    std::fs::write(&p, npy_file("<c8", false, [1, 1, 1], &[0; 8])).unwrap();
    assert!(load(&p, None)
        .unwrap_err()
        .to_string()
        .contains("not supported"));
    std::fs::write(&p, npy_file("<i2", false, [2, 2, 2], &[0; 15])).unwrap();
    assert!(load(&p, None)
        .unwrap_err()
        .to_string()
        .contains("data bytes"));
    assert!(Axes::parse("xxz").is_err() && Axes::parse("xy").is_err());
    std::fs::remove_dir_all(&d).ok();
}

/// A single-file NIfTI-2 header (540 bytes + 4) for i16 samples of `dims`
/// and `frames` time points, with an sform.
fn nifti2(dims: [i64; 3], frames: i64) -> Vec<u8> {
    let mut h = vec![0u8; 544];
    h[0..4].copy_from_slice(&540i32.to_le_bytes());
    h[4..12].copy_from_slice(b"n+2\0\r\n\x1a\n");
    h[12..14].copy_from_slice(&4i16.to_le_bytes());
    h[14..16].copy_from_slice(&16i16.to_le_bytes());
    let ndim = if frames > 1 { 4 } else { 3 };
    for (i, v) in [ndim, dims[0], dims[1], dims[2], frames, 1, 1, 1]
        .iter()
        .enumerate()
    {
        h[16 + 8 * i..24 + 8 * i].copy_from_slice(&v.to_le_bytes());
    }
    for (i, v) in [1.0f64, 0.5, 0.75, 2.0].iter().enumerate() {
        h[104 + 8 * i..112 + 8 * i].copy_from_slice(&v.to_le_bytes());
    }
    h[168..176].copy_from_slice(&544i64.to_le_bytes());
    h[176..184].copy_from_slice(&1.0f64.to_le_bytes());
    h[348..352].copy_from_slice(&1i32.to_le_bytes());
    // srow: x runs left (a flipped axis), y and z as stored.
    for (r, row) in [
        [-0.5f64, 0.0, 0.0, 0.0],
        [0.0, 0.75, 0.0, 0.0],
        [0.0, 0.0, 2.0, 0.0],
    ]
    .iter()
    .enumerate()
    {
        for (c, v) in row.iter().enumerate() {
            h[400 + 32 * r + 8 * c..408 + 32 * r + 8 * c].copy_from_slice(&v.to_le_bytes());
        }
    }
    h
}

#[test]
fn nifti2_and_the_frames_of_4d_files() {
    use hisplat_host::files::{load_with, Options};
    let d = dir("nifti2");
    let (v, b) = samples();
    let p = d.join("v2.nii");
    let mut f = nifti2([2, 2, 2], 1);
    f.extend(&b);
    std::fs::write(&p, &f).unwrap();
    let mut l = load(&p, None).unwrap();
    assert_eq!(
        (l.dims, l.spacing, l.data.clone()),
        ([2, 2, 2], [0.5, 0.75, 2.0], as_f32(&v))
    );
    let o = l.orientation.unwrap();
    assert_eq!((o.from, o.code().as_deref()), ("sform", Some("LAS")));
    assert!(l.to_ras().unwrap().is_some(), "reordered to RAS");
    // Three frames: each reads its own samples; a frame past the end is refused.
    let frames: Vec<Vec<i16>> = (0..3)
        .map(|k| v.iter().map(|x| x.wrapping_add(k * 100)).collect())
        .collect();
    let mut f = nifti2([2, 2, 2], 3);
    for fr in &frames {
        f.extend(fr.iter().flat_map(|x| x.to_le_bytes()));
    }
    let p4 = d.join("v4.nii");
    std::fs::write(&p4, &f).unwrap();
    for (k, fr) in frames.iter().enumerate() {
        let opts = Options {
            frame: k,
            ..Options::default()
        };
        assert_eq!(load_with(&p4, &opts).unwrap().data, as_f32(fr), "frame {k}");
    }
    let e = load_with(
        &p4,
        &Options {
            frame: 3,
            ..Options::default()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("3 frame(s)"), "{e}");
    // A 4D NIfTI-1, gzipped: frame 2 through the CLI.
    let mut h1 = vec![0u8; 352];
    h1[0..4].copy_from_slice(&348i32.to_le_bytes());
    for (i, x) in [4i16, 2, 2, 2, 3, 1, 1, 1].iter().enumerate() {
        h1[40 + 2 * i..42 + 2 * i].copy_from_slice(&x.to_le_bytes());
    }
    h1[70..72].copy_from_slice(&4i16.to_le_bytes());
    h1[108..112].copy_from_slice(&352f32.to_le_bytes());
    h1[344..348].copy_from_slice(b"n+1\0");
    for fr in &frames {
        h1.extend(fr.iter().flat_map(|x| x.to_le_bytes()));
    }
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    gz.write_all(&h1).unwrap();
    let pg = d.join("v4.nii.gz");
    std::fs::write(&pg, gz.finish().unwrap()).unwrap();
    let opts = Options {
        frame: 2,
        ..Options::default()
    };
    assert_eq!(load_with(&pg, &opts).unwrap().data, as_f32(&frames[2]));
    let out = d.join("f.png");
    assert!(hisplat(&[
        "render",
        "--input",
        s(&pg),
        "--frame",
        "1",
        "--size",
        "8x8",
        "-o",
        s(&out)
    ]));
    assert!(!hisplat(&[
        "render",
        "--input",
        s(&pg),
        "--frame",
        "5",
        "--size",
        "8x8",
        "-o",
        s(&out)
    ]));
    std::fs::remove_dir_all(&d).ok();
}
