//! Nothing lost, nothing trusted: the command line refuses outputs that name
//! an input, writes outputs whole or not at all, reports every write error,
//! and sizes nothing from an untrusted header before checking it against
//! the memory budget. Each case is a reproducer of a defect: before the
//! fix it overwrote an input, exited 0 on a failed write, aborted on an
//! allocation, panicked, or decoded silently wrong.

mod common;

use common::{dir, hisplat, npy_file, s, serial};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A small float NIfTI-1 volume file.
fn small_nii(d: &Path) -> PathBuf {
    let p = d.join("v.nii");
    assert!(hisplat(&["phantom", "ripples:8", "-o", s(&p)]));
    p
}

#[test]
fn outputs_that_name_an_input_are_refused_before_anything_is_written() {
    let _one_at_a_time = serial();
    let d = dir("collide");
    let v = small_nii(&d);
    let before = std::fs::read(&v).unwrap();
    let alias = d.join(".").join("v.nii");
    for args in [
        vec!["render", "--input", s(&v), "-o", s(&v)],
        vec!["render", "--input", s(&v), "-o", s(&alias)],
        vec!["render", "--input", s(&v), "-o", "x.png", "--stats", s(&v)],
        vec![
            "render",
            "--input",
            s(&v),
            "-o",
            "x.png",
            "--write-json",
            s(&v),
        ],
        vec!["compress", "--input", s(&v), "--keep", "0.5", "-o", s(&v)],
        vec!["wavelet", "--input", s(&v), "-o", s(&v)],
    ] {
        assert!(!hisplat(&args), "{args:?} succeeded");
        assert_eq!(
            std::fs::read(&v).unwrap(),
            before,
            "{args:?} changed the input"
        );
    }
    // The reference is an input too: it is neither overwritten nor "0.000".
    let r = d.join("r.png");
    assert!(hisplat(&["render", "--size", "8x8", "-o", s(&r)]));
    let reference = std::fs::read(&r).unwrap();
    assert!(!hisplat(&[
        "render",
        "--size",
        "8x8",
        "--reference",
        s(&r),
        "-o",
        s(&r)
    ]));
    assert_eq!(std::fs::read(&r).unwrap(), reference);
    // An output named twice is refused as well.
    let o = d.join("o.png");
    assert!(!hisplat(&[
        "render",
        "--size",
        "8x8",
        "-o",
        s(&o),
        "--stats",
        s(&o)
    ]));
    assert!(!o.exists());
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn failed_runs_and_failed_writes_leave_existing_files_alone() {
    let _one_at_a_time = serial();
    let d = dir("atomic");
    let out = d.join("out.png");
    std::fs::write(&out, b"the user's image").unwrap();
    let missing = d.join("missing.png");
    let bad_stats = d.join("no-such-dir").join("s.json");
    for args in [
        vec![
            "render",
            "--size",
            "8x8",
            "-o",
            s(&out),
            "--reference",
            s(&missing),
        ],
        vec![
            "render",
            "--size",
            "8x8",
            "-o",
            s(&out),
            "--stats",
            s(&bad_stats),
        ],
    ] {
        assert!(!hisplat(&args), "{args:?} succeeded");
        assert_eq!(
            std::fs::read(&out).unwrap(),
            b"the user's image",
            "{args:?}"
        );
    }
    let litter: Vec<_> = std::fs::read_dir(&d).unwrap().collect();
    assert_eq!(litter.len(), 1, "no temporary files are left behind");
    // A device that takes no byte is a failure, not "success".
    if Path::new("/dev/full").exists() {
        assert!(!hisplat(&["render", "--size", "8x8", "-o", "/dev/full"]));
    }
    // Two renders of one path at once: the file is one image or the other,
    // never a splice of both.
    let p = d.join("both.png");
    std::thread::scope(|sc| {
        for az in ["0", "90"] {
            let p = &p;
            sc.spawn(move || {
                assert!(hisplat(&[
                    "render",
                    "--size",
                    "64x64",
                    "--azimuth",
                    az,
                    "-o",
                    s(p)
                ]))
            });
        }
    });
    assert!(hisplat_host::Image::read_png(&p).is_ok());
    std::fs::remove_dir_all(&d).ok();
}

/// `bytes` gzip-compressed.
fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    e.write_all(bytes).unwrap();
    e.finish().unwrap()
}

/// A NIfTI-1 header (`n+1`, little-endian) for `dims` of `datatype` with
/// `vox_offset`, and the 4 bytes of extension flag.
fn nifti_header(dims: [i16; 3], datatype: i16, bitpix: i16, vox_offset: f32) -> Vec<u8> {
    let mut h = vec![0u8; 352];
    h[0..4].copy_from_slice(&348i32.to_le_bytes());
    for (i, d) in [3, dims[0], dims[1], dims[2], 1, 1, 1, 1]
        .iter()
        .enumerate()
    {
        h[40 + 2 * i..42 + 2 * i].copy_from_slice(&d.to_le_bytes());
    }
    h[70..72].copy_from_slice(&datatype.to_le_bytes());
    h[72..74].copy_from_slice(&bitpix.to_le_bytes());
    for i in 0..8 {
        h[76 + 4 * i..80 + 4 * i].copy_from_slice(&1f32.to_le_bytes());
    }
    h[108..112].copy_from_slice(&vox_offset.to_le_bytes());
    h[344..348].copy_from_slice(b"n+1\0");
    h
}

/// Runs `hisplat ARGS`, which must fail quickly (the budget refuses what a
/// tiny file claims; nothing is allocated first).
fn refused_quickly(args: &[&str]) {
    let t = Instant::now();
    assert!(!hisplat(args), "{args:?} succeeded");
    assert!(
        t.elapsed().as_secs() < 20,
        "{args:?} took {:?}",
        t.elapsed()
    );
}

#[test]
fn sizes_from_untrusted_headers_are_checked_before_allocating() {
    let _one_at_a_time = serial();
    let d = dir("budget");
    // A 96-byte .nii.gz whose vox_offset is 1e15.
    let p = d.join("offset.nii.gz");
    std::fs::write(&p, gzip(&nifti_header([2, 2, 2], 16, 32, 1e15))).unwrap();
    refused_quickly(&["info", s(&p)]);
    // A gzip NIfTI claiming 1024³ float64: the stream ends early, long
    // before 8 GiB are allocated.
    let p = d.join("claims.nii.gz");
    std::fs::write(&p, gzip(&nifti_header([1024, 1024, 1024], 64, 64, 352.0))).unwrap();
    refused_quickly(&["info", s(&p)]);
    refused_quickly(&["render", "--input", s(&p), "-o", s(&d.join("x.png"))]);
    // The same claim in a gzip NRRD.
    let p = d.join("claims.nrrd");
    let mut nrrd =
        b"NRRD0004\ntype: double\ndimension: 3\nsizes: 1024 1024 1024\nencoding: gzip\n\n".to_vec();
    nrrd.extend(gzip(&[0u8; 64]));
    std::fs::write(&p, nrrd).unwrap();
    refused_quickly(&["info", s(&p)]);
    // A 24-byte .hwv header claiming 65536³.
    let p = d.join("huge.hwv");
    let mut hwv = b"HWV2".to_vec();
    for _ in 0..3 {
        hwv.extend(65536u32.to_le_bytes());
    }
    hwv.extend([2, 3, 0, 0, 0, 0, 0, 0]);
    std::fs::write(&p, &hwv).unwrap();
    refused_quickly(&[
        "render",
        "--method",
        "wavelet",
        "--input",
        s(&p),
        "-o",
        s(&d.join("w.png")),
    ]);
    // A 69-byte PNG claiming 200000² pixels, wherever PNGs are read.
    let p = d.join("huge.png");
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend(200_000u32.to_be_bytes());
    ihdr.extend(200_000u32.to_be_bytes());
    ihdr.extend([8, 2, 0, 0, 0]);
    png.extend(13u32.to_be_bytes());
    png.extend(&ihdr);
    png.extend(crc32(&ihdr).to_be_bytes());
    std::fs::write(&p, &png).unwrap();
    let small = d.join("small.png");
    assert!(hisplat(&["render", "--size", "4x4", "-o", s(&small)]));
    refused_quickly(&["compare", s(&p), s(&small)]);
    refused_quickly(&["montage", s(&p), "-o", s(&d.join("m.png"))]);
    refused_quickly(&[
        "render",
        "--size",
        "4x4",
        "--reference",
        s(&p),
        "-o",
        s(&d.join("r.png")),
    ]);
    // A detached NRRD whose data file is /dev/zero (it never ends) or a FIFO.
    let p = d.join("zero.nhdr");
    std::fs::write(
        &p,
        "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\ndata file: /dev/zero\n",
    )
    .unwrap();
    refused_quickly(&["info", s(&p)]);
    std::fs::write(
        &p,
        "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: gzip\ndata file: /dev/zero\n",
    )
    .unwrap();
    refused_quickly(&["info", s(&p)]);
    // A FIFO named as a volume is refused without being opened (opening it
    // waits for a writer; on a regression the test writes once to end the
    // wait, then fails).
    let fifo = d.join("fifo.nii");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|st| st.success()) {
        let (tx, rx) = std::sync::mpsc::channel();
        let path = s(&fifo).to_string();
        std::thread::spawn(move || {
            let _ = tx.send(hisplat(&["info", &path]));
        });
        let answer = rx.recv_timeout(std::time::Duration::from_secs(20));
        if answer.is_err() {
            let _ = std::fs::OpenOptions::new().write(true).open(&fifo);
        }
        assert_eq!(
            answer,
            Ok(false),
            "a FIFO named as a .nii was opened or read"
        );
    }
    // --max-memory is honoured: a volume that fits the default does not
    // fit one kilobyte.
    let v = small_nii(&d);
    let before = hisplat_host::budget::get();
    assert!(hisplat(&["info", s(&v)]));
    refused_quickly(&["info", s(&v), "--max-memory", "1K"]);
    // A magnified output (`--render-size`) is sized against the budget
    // before any work: 3000² (54 MB with its PNG) renders within 256 MiB
    // and is refused within 16 MiB, as a 20000² one within 64 MiB.
    let x = d.join("magnified.png");
    let out = s(&x);
    let magnify = |size: &'static str, budget: &'static str| {
        let args = ["render", "--size", size, "--render-size", "8x8"];
        [&args[..], &["--max-memory", budget, "-o", out]].concat()
    };
    assert!(hisplat(&magnify("3000x3000", "256M")) && x.exists());
    std::fs::remove_file(&x).unwrap();
    refused_quickly(&magnify("3000x3000", "16M"));
    refused_quickly(&magnify("20000x20000", "64M"));
    assert!(!x.exists());
    hisplat_host::budget::set(before);
    std::fs::remove_dir_all(&d).ok();
}

/// CRC-32 (PNG's) of `bytes`.
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xffff_ffffu32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 == 1 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

#[test]
fn overflowing_sizes_and_parameters_are_errors_not_panics() {
    let _one_at_a_time = serial();
    let d = dir("overflow");
    // A .npy whose shape (2^61 floats) wraps the byte count.
    let p = d.join("wrap.npy");
    let npy = npy_file("<f8", false, [2305843009213693952, 1, 1], &[0u8; 8]);
    std::fs::write(&p, &npy).unwrap();
    refused_quickly(&["render", "--input", s(&p), "-o", s(&d.join("x.png"))]);
    refused_quickly(&["wavelet", "--input", s(&p), "-o", s(&d.join("w.npy"))]);
    // A shape whose element count itself overflows u64 (the npyz reader
    // multiplies it out unchecked: a panic under overflow checks, found by
    // the budget fuzzer; the seed is fuzz/seeds/budget/repro-npy-shape).
    let npy = npy_file("<f8", false, [23058430019236935, 912, 1], &[0u8; 8]);
    std::fs::write(&p, &npy).unwrap();
    refused_quickly(&["render", "--input", s(&p), "-o", s(&d.join("x.png"))]);
    // --threads beyond u32 was 0 after a cast, then a division by zero.
    refused_quickly(&[
        "render",
        "--size",
        "8x8",
        "--threads",
        "4294967296",
        "-o",
        s(&d.join("t.png")),
    ]);
    // Windows that are reversed, empty or NaN are refused, not replaced.
    for w in ["1,0", "0.5,0.5", "0,nan", "inf,1"] {
        refused_quickly(&[
            "render",
            "--size",
            "8x8",
            "--window",
            w,
            "-o",
            s(&d.join("w.png")),
        ]);
    }
    // Zooms that used to wrap sizes render or are refused, without panic.
    for z in ["1e-30", "1e30"] {
        let _ = hisplat(&[
            "render",
            "--size",
            "8x8",
            "--zoom",
            z,
            "-o",
            s(&d.join("z.png")),
        ]);
        let _ = hisplat(&[
            "render",
            "--size",
            "8x8",
            "--method",
            "standard",
            "--zoom",
            z,
            "-o",
            s(&d.join("z.png")),
        ]);
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn byte_orders_and_spacings_decode_as_their_headers_say() {
    let _one_at_a_time = serial();
    use hisplat_host::files::{load, Data};
    let d = dir("orders");
    let values: [u16; 8] = [1, 2, 3, 256, 513, 1000, 65535, 7];
    let be: Vec<u8> = values.iter().flat_map(|v| v.to_be_bytes()).collect();
    let le: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    let read = |name: &str, header: &str, data: &[u8]| {
        let p = d.join(name);
        let mut bytes = header.as_bytes().to_vec();
        bytes.extend(data);
        std::fs::write(&p, bytes).unwrap();
        load(&p, None)
    };
    let nrrd = |endian: &str| {
        format!("NRRD0004\ntype: ushort\ndimension: 3\nsizes: 2 2 2\nendian: {endian}\nencoding: raw\n\n")
    };
    for endian in ["big", "BIG", "Big"] {
        let l = read("be.nrrd", &nrrd(endian), &be).unwrap();
        assert_eq!(
            l.data,
            Data::U16(values.to_vec().into()),
            "endian: {endian}"
        );
    }
    assert_eq!(
        read("le.nrrd", &nrrd("little"), &le).unwrap().data,
        Data::U16(values.to_vec().into())
    );
    assert!(read("odd.nrrd", &nrrd("middle"), &le).is_err());
    let mhd = |msb: &str| {
        format!("ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_USHORT\nBinaryDataByteOrderMSB = {msb}\nElementDataFile = LOCAL\n")
    };
    for msb in ["True", "true", "1"] {
        let l = read("be.mha", &mhd(msb), &be).unwrap();
        assert_eq!(l.data, Data::U16(values.to_vec().into()), "MSB = {msb}");
    }
    for msb in ["False", "false", "0"] {
        let l = read("le.mha", &mhd(msb), &le).unwrap();
        assert_eq!(l.data, Data::U16(values.to_vec().into()), "MSB = {msb}");
    }
    assert!(read("odd.mha", &mhd("maybe"), &le).is_err());
    // Space directions of 1e-200 are a spacing of 1e-200, not 0.
    let header = "NRRD0004\ntype: ushort\ndimension: 3\nsizes: 2 2 2\nendian: little\nspace directions: (1e-200,0,0) (0,3e-200,4e-200) (0,0,1)\nencoding: raw\n\n";
    let l = read("tiny.nrrd", header, &le).unwrap();
    let want = [1e-200, 5e-200, 1.0];
    for (got, want) in l.spacing.iter().zip(want) {
        assert!((got / want - 1.0).abs() < 1e-12, "{:?}", l.spacing);
    }
    std::fs::remove_dir_all(&d).ok();
}
