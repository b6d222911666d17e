//! Orientation and named views: the same anatomy stored in any
//! axis-aligned voxel order (NIfTI sform or qform, NRRD space directions,
//! MetaImage TransformMatrix) reads back as the same RAS volume, and each
//! named view shows the patient from its side (checked on a marker whose
//! image position follows from the view's definition, not from the code).

mod common;

use common::{dir, hisplat, nifti1_header, put_f32, s, set_sform};
use hisplat_host::files::{load, Data};

/// A stored layout: stored axis `j` runs along patient axis `perm[j]`
/// (0 = R, 1 = A, 2 = S) in direction `sign[j]`.
#[derive(Clone, Copy, Debug)]
struct Layout {
    perm: [usize; 3],
    sign: [f64; 3],
}

impl Layout {
    /// The stored dims and samples of an RAS volume (x fastest).
    fn store(&self, dims: [usize; 3], v: &[u8]) -> ([usize; 3], Vec<u8>) {
        let sd: [usize; 3] = std::array::from_fn(|j| dims[self.perm[j]]);
        let mut out = vec![0u8; v.len()];
        for k in 0..sd[2] {
            for j in 0..sd[1] {
                for i in 0..sd[0] {
                    let mut p = [0usize; 3];
                    for (axis, idx) in [i, j, k].into_iter().enumerate() {
                        let a = self.perm[axis];
                        p[a] = if self.sign[axis] > 0.0 {
                            idx
                        } else {
                            dims[a] - 1 - idx
                        };
                    }
                    out[i + sd[0] * (j + sd[1] * k)] = v[p[0] + dims[0] * (p[1] + dims[1] * p[2])];
                }
            }
        }
        (sd, out)
    }

    /// Stored axis j's step in RAS (spacing 1): a column of the sform.
    fn axis(&self, j: usize) -> [f64; 3] {
        let mut c = [0.0; 3];
        c[self.perm[j]] = self.sign[j];
        c
    }
}

/// A single-file NIfTI-1 of u8 samples with an sform or a qform.
fn nifti(dims: [usize; 3], data: &[u8], form: Form) -> Vec<u8> {
    let mut h = nifti1_header(dims, 2, 8);
    match form {
        Form::S(l) => {
            let cols = [0, 1, 2].map(|j| l.axis(j).map(|x| x as f32));
            set_sform(&mut h, cols, [-50.0; 3]);
        }
        Form::Q { bcd, qfac } => {
            h[252..254].copy_from_slice(&1i16.to_le_bytes());
            put_f32(&mut h, 76, qfac);
            for (i, v) in bcd.iter().enumerate() {
                put_f32(&mut h, 256 + 4 * i, *v);
            }
        }
    }
    h.extend_from_slice(data);
    h
}

#[derive(Clone, Copy)]
enum Form {
    S(Layout),
    Q { bcd: [f32; 3], qfac: f32 },
}

fn samples(l: &hisplat_host::files::Loaded) -> &[u8] {
    match &l.data {
        Data::U8(v) => v,
        _ => panic!("u8 expected"),
    }
}

/// An asymmetric u8 volume (RAS, dims 9 x 7 x 5): every voxel distinct
/// enough that any wrong permutation or flip shows.
fn volume() -> ([usize; 3], Vec<u8>) {
    let dims = [9, 7, 5];
    let v = (0..9 * 7 * 5).map(|i| (i * 7 % 251) as u8).collect();
    (dims, v)
}

#[test]
fn every_axis_aligned_storage_reads_back_as_the_same_ras_volume() {
    let d = dir("orient");
    let (dims, v) = volume();
    let mut layouts = Vec::new();
    for perm in [
        [0, 1, 2],
        [1, 0, 2],
        [2, 1, 0],
        [0, 2, 1],
        [1, 2, 0],
        [2, 0, 1],
    ] {
        for signs in 0..8 {
            let sign = std::array::from_fn(|j| if signs >> j & 1 == 1 { -1.0 } else { 1.0 });
            layouts.push(Layout { perm, sign });
        }
    }
    let p = d.join("v.nii");
    for l in layouts {
        let (sd, stored) = l.store(dims, &v);
        std::fs::write(&p, nifti(sd, &stored, Form::S(l))).unwrap();
        let mut got = load(&p, None).unwrap();
        let identity = l.perm == [0, 1, 2] && l.sign == [1.0; 3];
        assert_eq!(got.to_ras().unwrap().is_some(), !identity, "{l:?}");
        assert_eq!((got.dims, samples(&got)), (dims, &v[..]), "{l:?}");
        // The map now describes the RAS grid: identity axes.
        let o = got.orientation.unwrap();
        assert_eq!(o.axes, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        // The same samples in NRRD (LPS space) and MetaImage (LPS).
        let lps = |c: [f64; 3]| [-c[0], -c[1], c[2]];
        let vec3 = |c: [f64; 3]| format!("({},{},{})", c[0], c[1], c[2]);
        let nrrd = d.join("v.nrrd");
        let mut f = format!(
            "NRRD0004\ntype: uchar\ndimension: 3\nsizes: {} {} {}\nspace: left-posterior-superior\nspace directions: {} {} {}\nencoding: raw\n\n",
            sd[0], sd[1], sd[2],
            vec3(lps(l.axis(0))), vec3(lps(l.axis(1))), vec3(lps(l.axis(2)))
        )
        .into_bytes();
        f.extend(&stored);
        std::fs::write(&nrrd, f).unwrap();
        let mha = d.join("v.mha");
        let m: Vec<String> = (0..3)
            .flat_map(|j| lps(l.axis(j)))
            .map(|x| x.to_string())
            .collect();
        let mut f = format!(
            "ObjectType = Image\nNDims = 3\nDimSize = {} {} {}\nElementType = MET_UCHAR\nTransformMatrix = {}\nOffset = 0 0 0\nElementDataFile = LOCAL\n",
            sd[0], sd[1], sd[2], m.join(" ")
        )
        .into_bytes();
        f.extend(&stored);
        std::fs::write(&mha, f).unwrap();
        for other in [&nrrd, &mha] {
            let mut got = load(other, None).unwrap();
            got.to_ras().unwrap();
            assert_eq!((got.dims, samples(&got)), (dims, &v[..]), "{l:?} {other:?}");
        }
    }
    // qform: a half turn about z (stored LPS), and qfac -1 (stored RAI).
    for (bcd, qfac, l) in [
        (
            [0.0, 0.0, 1.0],
            1.0,
            Layout {
                perm: [0, 1, 2],
                sign: [-1.0, -1.0, 1.0],
            },
        ),
        (
            [0.0, 0.0, 0.0],
            -1.0,
            Layout {
                perm: [0, 1, 2],
                sign: [1.0, 1.0, -1.0],
            },
        ),
    ] {
        let (sd, stored) = l.store(dims, &v);
        std::fs::write(&p, nifti(sd, &stored, Form::Q { bcd, qfac })).unwrap();
        let mut got = load(&p, None).unwrap();
        assert_eq!(got.orientation.unwrap().from, "qform");
        got.to_ras().unwrap();
        assert_eq!(
            (got.dims, samples(&got)),
            (dims, &v[..]),
            "qform {bcd:?} {qfac}"
        );
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn oblique_volumes_are_refused_unless_rendered_as_stored() {
    let d = dir("oblique");
    let (dims, v) = volume();
    // A 10° turn about z: voxel axis 0 is (cos, sin, 0).
    let (c, sn) = (10f64.to_radians().cos(), 10f64.to_radians().sin());
    let mut bytes = nifti(
        dims,
        &v,
        Form::S(Layout {
            perm: [0, 1, 2],
            sign: [1.0; 3],
        }),
    );
    for (r, val) in [(0usize, c), (1, sn)] {
        bytes[280 + 16 * r..284 + 16 * r].copy_from_slice(&(val as f32).to_le_bytes());
    }
    bytes[284..288].copy_from_slice(&(-sn as f32).to_le_bytes());
    bytes[300..304].copy_from_slice(&(c as f32).to_le_bytes());
    let p = d.join("o.nii");
    std::fs::write(&p, &bytes).unwrap();
    let err = load(&p, None).unwrap().to_ras().unwrap_err().to_string();
    assert!(
        err.contains("oblique") && err.contains("10.00°") && err.contains("--orientation stored"),
        "{err}"
    );
    let out = d.join("o.png");
    assert!(!hisplat(&[
        "render",
        "--input",
        s(&p),
        "--size",
        "16x16",
        "-o",
        s(&out)
    ]));
    assert!(hisplat(&[
        "render",
        "--input",
        s(&p),
        "--size",
        "16x16",
        "--orientation",
        "stored",
        "-o",
        s(&out)
    ]));
    std::fs::remove_dir_all(&d).ok();
}

/// The centroid (x right, y up, relative to the image centre) of the
/// bright pixels of an 8-bit RGB PNG.
fn centroid(path: &std::path::Path) -> [f64; 2] {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    let (w, h, ch) = (
        info.width as usize,
        info.height as usize,
        info.color_type.samples(),
    );
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    for y in 0..h {
        for x in 0..w {
            let v = buf[(y * w + x) * ch] as f64;
            if v > 40.0 {
                sx += (x as f64 + 0.5 - w as f64 / 2.0) * v;
                sy += (h as f64 / 2.0 - y as f64 - 0.5) * v;
                n += v;
            }
        }
    }
    assert!(n > 0.0, "{path:?}: nothing visible");
    [sx / n, sy / n]
}

#[test]
fn named_views_show_the_patient_from_their_side() {
    let d = dir("views");
    // An RAS volume with one bright cube at the patient's right, anterior
    // and superior octant, stored in LPS order (DICOM's) with an sform.
    let dims = [24, 24, 24];
    let mut v = vec![0u8; 24 * 24 * 24];
    for z in 16..22 {
        for y in 15..21 {
            for x in 17..23 {
                v[x + 24 * (y + 24 * z)] = 255;
            }
        }
    }
    let marker = [8.0, 6.0, 7.0]; // its centre minus the volume's, RAS
    let l = Layout {
        perm: [0, 1, 2],
        sign: [-1.0, -1.0, 1.0],
    };
    let (sd, stored) = l.store(dims, &v);
    let p = d.join("m.nii");
    std::fs::write(&p, nifti(sd, &stored, Form::S(l))).unwrap();
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    // Where the viewer stands (towards the viewer) and what is up.
    for (view, eye, up) in [
        ("left", [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ("right", [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ("anterior", [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
        ("posterior", [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]),
        ("superior", [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
        ("inferior", [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]),
    ] {
        // A viewer's right hand: up × towards-the-viewer.
        let right = cross(up, eye);
        let expect = [dot(marker, right), dot(marker, up)];
        let out = d.join(format!("{view}.png"));
        assert!(hisplat(&[
            "render",
            "--input",
            s(&p),
            "--view",
            view,
            "--size",
            "64x64",
            "--zoom",
            "1",
            "--tf-points",
            "0,1,1,1,0;0.5,1,1,1,0;0.6,1,1,1,1;1,1,1,1,1",
            "--shading",
            "off",
            "-o",
            s(&out),
        ]));
        let c = centroid(&out);
        // 64 pixels span the volume's diagonal (24 √3 voxels) at zoom 1.
        let scale = 64.0 / (24.0 * 3f64.sqrt());
        for a in 0..2 {
            assert!(
                (c[a] - expect[a] * scale).abs() < 1.0,
                "{view}: marker at {c:?} pixels, expected {:?}",
                expect.map(|e| e * scale)
            );
        }
    }
    // --up and --roll: from the left with anterior up is a quarter turn of
    // the left view.
    let a = d.join("up.png");
    let b = d.join("roll.png");
    let base = [
        "render",
        "--input",
        s(&p),
        "--size",
        "64x64",
        "--shading",
        "off",
    ];
    assert!(hisplat(
        &[&base[..], &["--view", "left", "--up", "0,1,0", "-o", s(&a)]].concat()
    ));
    assert!(hisplat(
        &[&base[..], &["--view", "left", "--roll", "-90", "-o", s(&b)]].concat()
    ));
    let (ca, cb) = (centroid(&a), centroid(&b));
    assert!(
        (ca[0] - cb[0]).abs() < 0.01 && (ca[1] - cb[1]).abs() < 0.01,
        "{ca:?} {cb:?}"
    );
    std::fs::remove_dir_all(&d).ok();
}
