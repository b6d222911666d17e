"""What the peer scripts share: the scenes, hisplat's camera, running the
hisplat binary and its error metric (see README.md, "Against VTK")."""
import json, math, os, subprocess, sys

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
OUT = os.path.join(ROOT, "benches", "peer", "results")
BIN = os.path.join(ROOT, "target", "release", "hisplat")

# d, r, g, b, alpha (per world unit)
SCENES = {
    "ripples": dict(
        volume="ripples.nii", window=(0.0, 1.0), azimuth=30.0, elevation=30.0, zoom=1.3,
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
# Grey matter only: a narrow band of the T1 densities, everything else clear.
SCENES["mni-grey"] = dict(
    SCENES["mni"], azimuth=60.0, elevation=20.0,
    tf=[(0, 0, 0, 0, 0), (0.38, 0, 0, 0, 0), (0.45, 0.9, 0.6, 0.5, 0.3),
        (0.52, 0.9, 0.6, 0.5, 0.3), (0.6, 0, 0, 0, 0), (1, 0, 0, 0, 0)],
)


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
