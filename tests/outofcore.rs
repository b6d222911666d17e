//! Out-of-core volumes: samples that can be used as stored (u8, u16 in the
//! host's byte order, not rescaled) in raw files and uncompressed NIfTI
//! are mapped from the file, not read — and render the same bytes as the
//! same samples read into memory.

mod common;

use std::io::Write;

use common::{dir, grid, hisplat, nifti1_header, put_f32, s, set_sform};
use hisplat_host::files::{self, Data, Kind, RawSpec};

const DIMS: [usize; 3] = [37, 29, 23];

/// A smooth blob with some structure, as stored values up to `top`.
fn values(top: f64) -> Vec<f64> {
    grid(DIMS, |p| {
        let r2: f64 = p.iter().map(|c| (c - 0.5) * (c - 0.5)).sum();
        let ripple = 0.5 + 0.5 * (9.0 * p[0] + 5.0 * p[1] * p[2]).sin();
        (top * (1.0 - 3.0 * r2).max(0.0) * ripple).round()
    })
}

/// The u8 samples and a NIfTI-1 file holding them (no orientation).
fn u8_nifti() -> (Vec<u8>, Vec<u8>) {
    let bytes: Vec<u8> = values(255.0).iter().map(|&v| v as u8).collect();
    let mut nii = nifti1_header(DIMS, 2, 8);
    nii.extend_from_slice(&bytes);
    (bytes, nii)
}

fn render(input: &std::path::Path, extra: &[&str], out: &std::path::Path) -> Vec<u8> {
    let mut args = vec![
        "render",
        "--input",
        s(input),
        "--size",
        "48x40",
        "--azimuth",
        "70",
    ];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--tf", "ct-skin", "--window", "0,60000", "-o", s(out)]);
    assert!(hisplat(&args), "render {input:?} {extra:?}");
    std::fs::read(out).unwrap()
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    e.write_all(bytes).unwrap();
    e.finish().unwrap()
}

#[test]
fn mapped_volumes_render_what_read_ones_do() {
    let _guard = common::serial();
    let d = dir("outofcore");
    let raw = |name: &str, kind: Kind, big_endian: bool| {
        let spec = RawSpec {
            dims: DIMS,
            kind,
            big_endian,
            spacing: [1.0, 1.0, 1.5],
        };
        files::load(&d.join(name), Some(spec)).unwrap()
    };

    // u8: a raw file and a NIfTI are mapped; the same NIfTI gzipped is read.
    let (bytes, nii) = u8_nifti();
    std::fs::write(d.join("v8.raw"), &bytes).unwrap();
    std::fs::write(d.join("v8.nii"), &nii).unwrap();
    std::fs::write(d.join("v8.nii.gz"), gzip(&nii)).unwrap();
    let mapped = files::load(&d.join("v8.nii"), None).unwrap();
    let read = files::load(&d.join("v8.nii.gz"), None).unwrap();
    assert!(mapped.data.is_mapped() && !read.data.is_mapped());
    assert!(raw("v8.raw", Kind::U8, false).data.is_mapped());
    assert_eq!(mapped.data, read.data);
    assert!(matches!(&mapped.data, Data::U8(v) if v[..] == bytes[..]));
    let a = render(&d.join("v8.nii"), &[], &d.join("a.png"));
    let b = render(&d.join("v8.nii.gz"), &[], &d.join("b.png"));
    assert_eq!(a, b, "u8 NIfTI: mapped and read differ");
    for method in ["raycast", "fast", "complete"] {
        let m = ["--method", method];
        let a = render(&d.join("v8.nii"), &m, &d.join("a.png"));
        assert_eq!(
            a,
            render(&d.join("v8.nii.gz"), &m, &d.join("b.png")),
            "{method}"
        );
    }

    // Detached NRRD (after a byte skip) and MetaImage data files are
    // mapped too: the same samples.
    let mut skipped = b"12345".to_vec();
    skipped.extend_from_slice(&bytes);
    std::fs::write(d.join("skip.raw"), &skipped).unwrap();
    let nhdr = "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 37 29 23\nbyte skip: 5\nencoding: raw\ndata file: skip.raw\n\n";
    std::fs::write(d.join("v8.nhdr"), nhdr).unwrap();
    let mhd = "ObjectType = Image\nNDims = 3\nDimSize = 37 29 23\nElementType = MET_UCHAR\nElementDataFile = v8.raw\n";
    std::fs::write(d.join("v8.mhd"), mhd).unwrap();
    for name in ["v8.nhdr", "v8.mhd"] {
        let l = files::load(&d.join(name), None).unwrap();
        assert!(l.data.is_mapped(), "{name}");
        assert_eq!(l.data, read.data, "{name}");
    }

    // u16: little-endian samples are mapped (on this little-endian host),
    // big-endian ones converted into memory — the same volume, the same
    // image.
    let words: Vec<u16> = values(60000.0).iter().map(|&v| v as u16).collect();
    let le: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    let be: Vec<u8> = words.iter().flat_map(|w| w.to_be_bytes()).collect();
    std::fs::write(d.join("le.raw"), &le).unwrap();
    std::fs::write(d.join("be.raw"), &be).unwrap();
    let (l, b) = (
        raw("le.raw", Kind::U16, false),
        raw("be.raw", Kind::U16, true),
    );
    assert_eq!(l.data.is_mapped(), cfg!(target_endian = "little"));
    assert_eq!(b.data.is_mapped(), cfg!(target_endian = "big"));
    assert_eq!(l.data, b.data);
    let raw_args = |big: bool| {
        let mut a = vec![
            "--dims",
            "37,29,23",
            "--type",
            "u16",
            "--spacing",
            "1,1,1.5",
        ];
        if big {
            a.push("--big-endian");
        }
        a
    };
    let a = render(&d.join("le.raw"), &raw_args(false), &d.join("a.png"));
    let b = render(&d.join("be.raw"), &raw_args(true), &d.join("b.png"));
    assert_eq!(a, b, "u16 raw: mapped and converted differ");

    // Rescaled samples are converted, never mapped; a short file is still
    // refused with its sizes.
    let mut scaled = nifti1_header(DIMS, 2, 8);
    put_f32(&mut scaled, 112, 2.0);
    scaled.extend_from_slice(&bytes);
    std::fs::write(d.join("scaled.nii"), &scaled).unwrap();
    let sc = files::load(&d.join("scaled.nii"), None).unwrap();
    assert!(!sc.data.is_mapped() && matches!(sc.data, Data::F32(_)));
    std::fs::write(d.join("short.nii"), &nii[..nii.len() - 1]).unwrap();
    let err = files::load(&d.join("short.nii"), None)
        .unwrap_err()
        .to_string();
    assert!(err.contains("data bytes"), "{err}");
    std::fs::write(d.join("short.raw"), &bytes[1..]).unwrap();
    let spec = RawSpec {
        dims: DIMS,
        kind: Kind::U8,
        big_endian: false,
        spacing: [1.0; 3],
    };
    let err = files::load(&d.join("short.raw"), Some(spec))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("bytes, but the dimensions and type need"),
        "{err}"
    );
}

/// A gzipped NIfTI larger than the memory budget is decompressed to a
/// temporary file and mapped (the file is gone once mapped); within the
/// budget it is read as before.
#[test]
fn compressed_volumes_over_the_budget_are_spooled_and_mapped() {
    let _guard = common::serial();
    let d = dir("spool");
    let (bytes, nii) = u8_nifti();
    let packed = gzip(&nii);
    std::fs::write(d.join("v.nii.gz"), &packed).unwrap();
    // Room for the compressed file, not for its samples.
    let budget = packed.len() as u64 + 1;
    assert!(budget < bytes.len() as u64);
    let spools = || {
        let prefix = format!("hisplat-{}-", std::process::id());
        std::fs::read_dir(std::env::temp_dir())
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .file_name()
                    .to_string_lossy()
                    .starts_with(&prefix)
            })
            .count()
    };
    let read = files::load(&d.join("v.nii.gz"), None).unwrap();
    assert!(!read.data.is_mapped());
    let before = hisplat_host::budget::get();
    hisplat_host::budget::set(budget);
    let spooled = files::load(&d.join("v.nii.gz"), None);
    hisplat_host::budget::set(before);
    let spooled = spooled.unwrap();
    assert!(spooled.data.is_mapped());
    // The same samples uncompressed are mapped whatever the budget.
    std::fs::write(d.join("v.nii"), &nii).unwrap();
    hisplat_host::budget::set(budget);
    let plain = files::load(&d.join("v.nii"), None);
    hisplat_host::budget::set(before);
    assert!(plain.as_ref().unwrap().data.is_mapped());
    assert_eq!(plain.unwrap().data, read.data);
    assert_eq!(spooled.data, read.data);
    assert_eq!(spools(), 0, "a spool file was left behind");
    // A stream shorter than its header says is still refused.
    let mut short = nii.clone();
    short.truncate(nii.len() - 10);
    std::fs::write(d.join("short.nii.gz"), gzip(&short)).unwrap();
    hisplat_host::budget::set(budget);
    let err = files::load(&d.join("short.nii.gz"), None);
    hisplat_host::budget::set(before);
    assert!(err.unwrap_err().to_string().contains("bytes"));
    assert_eq!(spools(), 0);
}

/// Reordering a mapped volume into RAS makes a copy in memory: it is held
/// to the memory budget like every other (and names the way out).
#[test]
fn reordering_a_mapped_volume_is_held_to_the_budget() {
    let _guard = common::serial();
    let d = dir("reorder");
    let bytes: Vec<u8> = values(255.0).iter().map(|&v| v as u8).collect();
    let mut nii = nifti1_header(DIMS, 2, 8);
    // x runs right to left: RAS needs x reversed (before the samples).
    set_sform(
        &mut nii,
        [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [36.0, 0.0, 0.0],
    );
    nii.extend_from_slice(&bytes);
    std::fs::write(d.join("flip.nii"), &nii).unwrap();
    let mut l = files::load(&d.join("flip.nii"), None).unwrap();
    assert!(l.data.is_mapped());
    let before = hisplat_host::budget::get();
    hisplat_host::budget::set(bytes.len() as u64 - 1);
    let refused = l.to_ras();
    hisplat_host::budget::set(before);
    let err = refused.unwrap_err().to_string();
    assert!(err.contains("--orientation stored"), "{err}");
    l.to_ras().unwrap();
    assert!(!l.data.is_mapped());
    let Data::U8(v) = &l.data else { panic!("u8") };
    // The first stored row, reversed, is the first RAS row.
    let row: Vec<u8> = bytes[..DIMS[0]].iter().rev().copied().collect();
    assert_eq!(&v[..DIMS[0]], &row[..]);
}
