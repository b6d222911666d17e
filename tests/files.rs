//! Volume files written by other tools (nibabel, pynrrd, numpy; see
//! `tests/data/files/make_fixtures.py`) read back exactly, and malformed
//! files are refused with a clear reason, never a panic.

use std::path::{Path, PathBuf};

use hisplat_host::files::{load, Data, Kind, RawSpec};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/files")
        .join(name)
}

/// `v = x + 10 y + 100 z` on 5 × 4 × 3, x fastest.
fn expected() -> Vec<f64> {
    let mut v = Vec::new();
    for z in 0..3 {
        for y in 0..4 {
            for x in 0..5 {
                v.push((x + 10 * y + 100 * z) as f64);
            }
        }
    }
    v
}

fn values(d: &Data) -> Vec<f64> {
    match d {
        Data::U8(v) => v.iter().map(|&x| x as f64).collect(),
        Data::U16(v) => v.iter().map(|&x| x as f64).collect(),
        Data::F32(v) => v.iter().map(|&x| x as f64).collect(),
    }
}

#[test]
fn files_from_other_tools_read_exactly() {
    for (name, spacing, scale) in [
        ("vol_u8.nii.gz", [0.5, 0.75, 2.0], (1.0, 0.0)),
        ("vol_u16.nii", [0.5, 0.75, 2.0], (1.0, 0.0)),
        ("vol_i16.nii", [0.5, 0.75, 2.0], (1.0, 0.0)),
        ("vol_f32.nii", [0.5, 0.75, 2.0], (1.0, 0.0)),
        ("vol_scaled.nii", [0.5, 0.75, 2.0], (2.0, 1.0)),
        ("vol_gzip.nrrd", [0.5, 0.75, 2.0], (1.0, 0.0)),
        ("vol_raw.nrrd", [0.5, 0.75, 2.0], (1.0, 0.0)),
        ("vol_detached.nhdr", [0.5, 0.75, 2.0], (1.0, 0.0)),
        ("vol.mhd", [0.5, 0.75, 2.0], (1.0, 0.0)),
        ("vol.npy", [1.0; 3], (1.0, 0.0)),
        ("vol_fortran.npy", [1.0; 3], (1.0, 0.0)),
    ] {
        let v = load(&fixture(name), None).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(v.dims, [5, 4, 3], "{name}");
        assert_eq!(v.spacing, spacing, "{name}");
        let want: Vec<f64> = expected().iter().map(|x| x * scale.0 + scale.1).collect();
        assert_eq!(values(&v.data), want, "{name}");
        assert_eq!(v.non_finite, 0);
    }
    // u16 data keeps its type; signed types become f32 with the data range.
    assert!(matches!(
        load(&fixture("vol_u16.nii"), None).unwrap().data,
        Data::U16(_)
    ));
    let i = load(&fixture("vol_i16.nii"), None).unwrap();
    assert_eq!(i.range(), (0.0, 234.0));
    // Integer data report the range they use, not their type's.
    let u = load(&fixture("vol_u16.nii"), None).unwrap();
    assert_eq!(u.range(), (0.0, 234.0));
}

#[test]
fn raw_files_need_and_honour_their_description() {
    let spec = RawSpec {
        dims: [5, 4, 3],
        kind: Kind::U16,
        big_endian: false,
        spacing: [1.0, 1.0, 3.0],
    };
    let v = load(&fixture("vol.raw"), Some(spec)).unwrap();
    assert_eq!(values(&v.data), expected());
    let wrong = RawSpec {
        dims: [5, 4, 4],
        ..spec
    };
    assert!(load(&fixture("vol.raw"), Some(wrong))
        .unwrap_err()
        .to_string()
        .contains("bytes"));
    assert!(load(&fixture("vol.raw"), None)
        .unwrap_err()
        .to_string()
        .contains("unknown format"));
}

/// Writes `bytes` to a temporary file named `name` and loads it.
fn load_bytes(name: &str, bytes: &[u8]) -> String {
    let dir = std::env::temp_dir().join(format!("hisplat-files-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    let r = load(&p, None);
    std::fs::remove_dir_all(&dir).ok();
    match r {
        Ok(v) => panic!("{name} was accepted: {:?}", v.dims),
        Err(e) => {
            let e = e.to_string();
            assert!(e.contains(name), "the error names the file: {e}");
            e
        }
    }
}

#[test]
fn malformed_files_get_clear_errors() {
    let nii = std::fs::read(fixture("vol_u16.nii")).unwrap();
    assert!(load_bytes("short.nii", &nii[..100]).contains("header"));
    assert!(load_bytes("trunc.nii", &nii[..nii.len() - 2]).contains("data bytes"));
    let mut bad = nii.clone();
    bad[0..4].copy_from_slice(&[1, 2, 3, 4]);
    assert!(load_bytes("magic.nii", &bad).contains("348"));
    let mut bad = nii.clone();
    bad[70..72].copy_from_slice(&1536i16.to_le_bytes()); // float128
    assert!(load_bytes("type.nii", &bad).contains("datatype"));
    let mut bad = nii.clone();
    for a in 0..3 {
        bad[42 + 2 * a..44 + 2 * a].copy_from_slice(&32767i16.to_le_bytes());
    }
    assert!(load_bytes("huge.nii", &bad).contains("limit"));
    let gz = std::fs::read(fixture("vol_u8.nii.gz")).unwrap();
    let e = load_bytes("trunc.nii.gz", &gz[..gz.len() / 2]);
    assert!(e.contains("compressed") || e.contains("gzip"), "{e}");

    let nrrd = std::fs::read(fixture("vol_gzip.nrrd")).unwrap();
    assert!(load_bytes("magic.nrrd", &nrrd[3..]).contains("magic"));
    assert!(load_bytes("trunc.nrrd", &nrrd[..nrrd.len() - 10]).contains("compressed"));
    let text =
        String::from_utf8_lossy(&std::fs::read(fixture("vol_raw.nrrd")).unwrap()).into_owned();
    let head = &text[..text.find("\n\n").unwrap() + 2];
    let body = &std::fs::read(fixture("vol_raw.nrrd")).unwrap()[head.len()..];
    let mut f = head.replace("sizes: 5 4 3", "sizes: 5 4 9").into_bytes();
    f.extend_from_slice(body);
    assert!(load_bytes("size.nrrd", &f).contains("data bytes"));
    let mut f = head.replace("type: float", "type: block").into_bytes();
    f.extend_from_slice(body);
    assert!(load_bytes("type.nrrd", &f).contains("not supported"));
    let mut f = head
        .replace("sizes: 5 4 3", "sizes: 99999999999 99999999999 99999999999")
        .into_bytes();
    f.extend_from_slice(body);
    assert!(load_bytes("overflow.nrrd", &f).contains("limit"));

    let mhd = std::fs::read_to_string(fixture("vol.mhd")).unwrap();
    assert!(
        load_bytes("dims.mhd", mhd.replace("NDims = 3", "NDims = 4").as_bytes()).contains("3D")
    );
    assert!(load_bytes(
        "nofile.mhd",
        mhd.replace("vol.raw", "missing.raw").as_bytes()
    )
    .contains("missing.raw"));
    assert!(load_bytes("garbage.mhd", b"hello").contains("ElementDataFile"));
    assert!(load_bytes("bad.npy", b"\x93NUMPY\x01\x00\x05\x00{'d'}").contains("header"));
}

#[test]
fn non_finite_samples_are_counted_and_excluded_from_the_range() {
    let dir = std::env::temp_dir().join(format!("hisplat-nan-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("nan.npy");
    let mut v = vec![1.0f64; 8];
    v[0] = f64::NAN;
    v[1] = f64::INFINITY;
    v[2] = -3.0;
    hisplat_host::npy::write_f64(&p, [2, 2, 2], &v).unwrap();
    let l = load(&p, None).unwrap();
    assert_eq!((l.non_finite, l.range()), (2, (-3.0, 1.0)));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn every_writer_round_trips_through_its_reader() {
    let dir = std::env::temp_dir().join(format!("hisplat-rt-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = hisplat_host::phantom::shepp_logan(12);
    let spacing = [0.5, 1.0, 2.5];
    for ext in ["npy", "nrrd", "mhd", "nii"] {
        let f = dir.join(format!("v.{ext}"));
        hisplat_host::files::save(&f, p.dims, spacing, &p.data).unwrap();
        let v = load(&f, None).unwrap();
        assert_eq!(v.dims, p.dims, "{ext}");
        if ext != "npy" {
            assert_eq!(v.spacing, spacing, "{ext}");
        }
        assert_eq!(v.data, Data::F32(p.data.clone().into()), "{ext}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
