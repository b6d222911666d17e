//! Format holes closed, each on a fixture the test writes itself: NRRD
//! type spellings and `byte skip`, compressed MetaImage, an Analyze/NIfTI
//! pair named by its `.img`, and NIfTI written gzip-compressed with its
//! orientation and units set.

mod common;

use common::{dir, hisplat, s};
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
        (ph.dims, Data::F32(ph.data.clone()))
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
