"""What the peer scripts share: the scenes, hisplat's camera, running the
hisplat binary and its error metric (see README.md, "Against VTK and VolPack")."""
import json, math, os, subprocess, sys

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
OUT = os.path.join(ROOT, "benches", "peer", "results")
BIN = os.path.join(ROOT, "target", "release", "hisplat")

# d, r, g, b, alpha (per world unit)
SCENES = {
    "ripples": dict(
        volume="ripples41.nii", window=(0.0, 1.0), azimuth=30.0, elevation=30.0, zoom=1.3,
        tf=[(0, 0, 0, 0, 0), (0.3, 0.2, 0.3, 0.8, 0), (0.5, 1, 0.7, 0.3, 0.25),
            (0.7, 0.9, 0.9, 0.9, 0), (1, 0, 0, 0, 0)],
    ),
    "mni": dict(
        volume=os.path.join(ROOT, "data", "mni.nii.gz"), window=(0.0, 255.0),
        azimuth=90.0, elevation=0.0, zoom=1.0,
        tf=[(0, 0, 0, 0, 0), (0.35, 0, 0, 0, 0), (0.45, 0.8, 0.55, 0.45, 0.05),
            (0.6, 0.95, 0.85, 0.75, 0.4), (1, 1, 1, 1, 0.8)],
    ),
}
# The same head seen from above: hisplat slices along z, the volume's
# contiguous axis, where the lateral view slices across x (strided reads).
SCENES["mni-top"] = dict(SCENES["mni"], azimuth=0.0, elevation=0.0)
# The MNI head upsampled twice along every axis (394 x 466 x 378, 69 M
# voxels, trilinear), written by `upsampled()` on first use.
SCENES["mni2x"] = dict(SCENES["mni"], volume=os.path.join(OUT, "mni2x.nii"))
# Grey matter only: a narrow band of the T1 densities, everything else clear.
SCENES["mni-grey"] = dict(
    SCENES["mni"], azimuth=60.0, elevation=20.0,
    tf=[(0, 0, 0, 0, 0), (0.38, 0, 0, 0, 0), (0.45, 0.9, 0.6, 0.5, 0.3),
        (0.52, 0.9, 0.6, 0.5, 0.3), (0.6, 0, 0, 0, 0), (1, 0, 0, 0, 0)],
)


def start(ap):
    """Parses the script's arguments, makes the results folder and builds
    the hisplat binary."""
    a = ap.parse_args()
    os.makedirs(OUT, exist_ok=True)
    run(["cargo", "build", "--release", "-q", "-p", "hisplat-host"])
    return a


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)}\n{r.stderr}")
    return r


def tf_arg(tf):
    return ";".join(",".join(str(v) for v in p) for p in tf)


def tf_eval(tf, d):
    """The transfer function's (r, g, b, alpha) at density d (piecewise linear)."""
    pts = np.array(tf, dtype=float)
    return [float(np.interp(d, pts[:, 0], pts[:, c])) for c in range(1, 5)]


def basis(az, el):
    """hisplat's camera (core/src/scene/camera.rs): eye, right, up."""
    a, e = math.radians(az), math.radians(el)
    eye = np.array([math.cos(e) * math.sin(a), math.sin(e), math.cos(e) * math.cos(a)])
    r = np.cross([0.0, 1.0, 0.0], eye)
    r = r / np.linalg.norm(r) if np.linalg.norm(r) > 1e-12 else np.array([1.0, 0, 0])
    return eye, r, np.cross(eye, r)


def hisplat(sc, size, extra, repeat, threads, png, reference=None):
    """Renders with the hisplat binary; its --stats (time_ms, error)."""
    cmd = [BIN, "render", "--input", sc["volume"], "--window", "%g,%g" % sc["window"],
           "--tf-points", tf_arg(sc["tf"]), "--shading", "off",
           "--azimuth", str(sc["azimuth"]), "--elevation", str(sc["elevation"]),
           "--zoom", str(sc["zoom"]), "--size", f"{size}x{size}", "--threads", str(threads),
           "--repeat", str(repeat), "-o", png] + extra
    stats = png + ".json"
    cmd += ["--stats", stats] + (["--reference", reference] if reference else [])
    run(cmd)
    return json.load(open(stats))


def reference(sc, size, threads, png):
    """The f64 reference: hisplat ray casting at step 0.05."""
    hisplat(sc, size, ["--method", "raycast", "--numeric", "f64", "--step", "0.05",
                       "--lut-len", "65536"], 1, threads, png)


def error(a, b):
    """hisplat's mean absolute error (0-255) between two images."""
    out = run([BIN, "compare", a, b]).stdout.split()
    return float(out[1])


def table(path, rows, peer):
    """Writes the markdown table of (label, ms, error) rows and, for each
    of the peer's rows, the fastest hisplat row at equal or lower error."""
    with open(path, "w") as f:
        f.write("| renderer | time (ms) | mean error |\n|---|---|---|\n")
        for l, t, e in rows:
            f.write(f"| {l} | {t:.1f} | {e:.3f} |\n")
        f.write(f"\n| {peer} setting | {peer} ms / error | fastest hisplat at equal or lower error | speed-up |\n|---|---|---|---|\n")
        for l, t, e in rows:
            if not l.startswith(peer.lower()):
                continue
            ok = [r for r in rows if r[0].startswith("hisplat") and r[2] <= e]
            best = min(ok, key=lambda r: r[1]) if ok else None
            if best:
                f.write(f"| {l} | {t:.1f} / {e:.3f} | {best[0]}: {best[1]:.1f} / {best[2]:.3f} | {t / best[1]:.2f}x |\n")
            else:
                f.write(f"| {l} | {t:.1f} / {e:.3f} | none | - |\n")
    return open(path).read()


def read_nifti_u8(path):
    """dims, spacing and the u8 samples of a NIfTI-1 file (gzip or not)."""
    import gzip, struct
    raw = (gzip.open if path.endswith(".gz") else open)(path, "rb").read()
    dims = struct.unpack("<8h", raw[40:56])
    kind = struct.unpack("<h", raw[70:72])[0]
    pixdim = struct.unpack("<8f", raw[76:108])
    offset = int(struct.unpack("<f", raw[108:112])[0])
    if kind != 2:
        sys.exit(f"{path}: u8 samples needed (datatype {kind})")
    n = dims[1] * dims[2] * dims[3]
    return dims[1:4], pixdim[1:4], raw[offset:offset + n]


def write_nifti_u8(path, dims, spacing, data):
    """A minimal NIfTI-1 file of u8 samples (x fastest)."""
    import struct
    hdr = bytearray(348)
    struct.pack_into("<i", hdr, 0, 348)
    struct.pack_into("<8h", hdr, 40, 3, *dims, 1, 1, 1, 1)
    struct.pack_into("<hh", hdr, 70, 2, 8)
    struct.pack_into("<8f", hdr, 76, 1.0, *spacing, 1, 1, 1, 1)
    struct.pack_into("<f", hdr, 108, 352.0)
    struct.pack_into("<f", hdr, 112, 1.0)
    hdr[123] = 10  # xyzt_units: mm, s
    hdr[344:348] = b"n+1\0"
    with open(path, "wb") as f:
        f.write(bytes(hdr) + b"\0\0\0\0" + data)


def upsampled(src, dst):
    """`src` upsampled twice along every axis by linear interpolation
    (samples 2i copy, 2i+1 average their neighbours; the last repeats)."""
    if os.path.exists(dst):
        return
    dims, spacing, data = read_nifti_u8(src)
    v = np.frombuffer(data, dtype=np.uint8).reshape(dims[2], dims[1], dims[0]).astype(np.float32)
    for axis in range(3):
        n = v.shape[axis]
        out = np.repeat(v, 2, axis=axis)
        nxt = np.take(v, np.minimum(np.arange(n) + 1, n - 1), axis=axis)
        odd = [slice(None)] * 3
        odd[axis] = slice(1, None, 2)
        out[tuple(odd)] = (v + nxt) / 2
        v = out
    dims2 = (v.shape[2], v.shape[1], v.shape[0])
    write_nifti_u8(dst, dims2, [s / 2 for s in spacing], np.rint(v).astype(np.uint8).tobytes())


def rounds_report(path, caption, peer, row, times, errors):
    """The markdown of alternating rounds, written to `path`: `row` is
    (scene, size, hisplat's options), `times` the peer's and hisplat's
    per-round medians, `errors` their errors; the speed-up is the median of
    the rounds' ratios (the peer's time over hisplat's) with their range.
    Returns the table's row."""
    (name, size, who), (tv, th), (ev, eh) = row, times, errors
    ratios = sorted(v / h for v, h in zip(tv, th))
    med = lambda xs: sorted(xs)[len(xs) // 2]
    line = (f"| {name}, {size}² | {med(tv):.1f} / {ev:.3f} | {who}: {med(th):.1f} / {eh:.3f} | "
            f"**{med(ratios):.2f}×** ({ratios[0]:.2f}–{ratios[-1]:.2f}) |")
    with open(path, "w") as f:
        f.write(f"{caption}\n\n| scene | {peer} (ms / error) | hisplat (ms / error) | "
                f"hisplat's speed-up, median of rounds (range) |\n|---|---|---|---|\n{line}\n")
    return line
