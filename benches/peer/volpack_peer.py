#!/usr/bin/env python3
"""hisplat side by side with VolPack (Lacroute & Levoy's shear-warp).

VolPack classifies the volume once per transfer function into run-length
encoded copies, then per frame skips transparent voxel runs and opaque
intermediate pixels, composites at volume resolution and warps once. This
script builds `volpack_peer.c` against Debian's libvolpack1-dev, renders
the same scenes as hisplat (same camera, transfer function, image size; one
thread, unshaded) and measures both against the same f64 reference (hisplat
ray casting, step 0.05) with hisplat's error metric.

    apt-get install -y libvolpack1-dev && pip install numpy
    python3 benches/peer/volpack_peer.py [--size 256] [--repeat 5] [--scenes mni,mni-top,mni-grey]
                                         [--rounds 9 --rounds-args "--stride 6" --table-off]

`--rounds R` times VolPack against one hisplat render (`--rounds-args`,
its defaults without) in R alternating rounds, each a median of
`--repeat` frames, and reports the median of the rounds' speed ratios and
their range (as `vtk_peer.py --rounds`).

Conventions bridged:
- camera: the view matrix's rows are hisplat's right, up and eye vectors
  (VolPack looks down eye -z); the window is hisplat's image in world
  units (pixel = diag / (size * zoom)); object -> world scales VolPack's
  unit cube (longest side 1) to the volume's extent in world units.
- opacity: VolPack's per-voxel opacity is hisplat's alpha per world unit
  over one voxel's spacing, 1 - (1 - a)^s; VolPack corrects it for the
  view angle itself. Colours are the transfer function's, times opacity.
- image: VolPack's row 0 is the bottom; the peer writes rows top first.
  Voxel and pixel centres are half a unit apart in the two conventions
  (checked: on the MNI head the error is 1.28 without the two shifts,
  0.50 with them, 0.85-2.3 with the other combinations).
- u8 volumes only (VolPack's 8-bit classifier index).
"""
import argparse, math, os, struct, subprocess, sys, tempfile, zlib

import numpy as np

from common import (OUT, SCENES, basis, error, hisplat, read_nifti_u8, reference, rounds_report,
                    run, start, table, tf_eval)

SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "volpack_peer.c")


def png(path, rgb):
    """Writes an 8-bit RGB image (h x w x 3) as PNG."""
    h, w, _ = rgb.shape
    rows = b"".join(b"\0" + rgb[y].tobytes() for y in range(h))
    chunk = lambda t, d: struct.pack(">I", len(d)) + t + d + struct.pack(">I", zlib.crc32(t + d))
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))


def read_ppm(path):
    data = open(path, "rb").read()
    parts = data.split(b"\n", 3)
    w, h = map(int, parts[1].split())
    return np.frombuffer(parts[3], dtype=np.uint8).reshape(h, w, 3)


def volpack(exe, sc, raw, dims, spacing, size, repeat, out_png):
    ext = [(dims[i] - 1) * spacing[i] for i in range(3)]
    diag = math.sqrt(sum(e * e for e in ext))
    pixel = diag / size / sc["zoom"]
    eye, right, up = basis(sc["azimuth"], sc["elevation"])
    # Object space: the unit cube scaled by the longest side, in voxels;
    # VolPack centres voxel i at i - n/2 + 1/2 of that, hisplat at
    # i - (n - 1)/2: half a voxel apart.
    side = max(dims)
    model = np.diag([side * spacing[0], side * spacing[1], side * spacing[2], 1.0])
    model[:3, 3] = [0.5 * spacing[i] for i in range(3)]
    view = np.identity(4)
    view[0, :3], view[1, :3], view[2, :3] = right, up, eye
    # VolPack's pixel centres sit on integer image coordinates, hisplat's
    # half a pixel inside: half a pixel apart too.
    view[0, 3] = view[1, 3] = -0.5 * pixel
    s = spacing[0]
    # Opacity of one voxel's length at each of the 256 densities.
    lines = []
    for v in range(256):
        r, g, b, a = tf_eval(sc["tf"], v / 255.0)
        # VolPack's colours are on the image's scale, 0-255.
        lines.append(f"{255 * r} {255 * g} {255 * b} {1.0 - (1.0 - min(a, 1.0)) ** s}")
    ppm = out_png + ".ppm"
    cmd = [exe, raw, *map(str, dims), str(size), str(repeat), ppm,
           ",".join(f"{x:.12g}" for x in model.flatten()),
           ",".join(f"{x:.12g}" for x in view.flatten()),
           f"{pixel * size / 2:.12g},{pixel * size / 2:.12g},{2 * diag:.12g}"]
    r = subprocess.run(cmd, input="\n".join(lines) + "\n", capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"volpack: {r.stderr}")
    times = dict(kv.split("=") for kv in r.stdout.split())
    png(out_png, read_ppm(ppm))
    return float(times["classify_ms"]), float(times["render_ms"])


def rounds(exe, sc, name, vol, a, ref):
    """VolPack and one hisplat render (one thread), alternating: the
    median of the rounds' speed ratios (VolPack's time over hisplat's) and
    their range, and both errors; written to
    <scene>-<size>-volpack-rounds[-<args>].md."""
    extra = a.rounds_args.split()
    slug = "-".join(x.lstrip("-") for x in extra)
    tail = f"-{slug}" if slug else ""
    png_vp = os.path.join(OUT, f"{name}-{a.size}-volpack.png")
    png_h = os.path.join(OUT, f"{name}-{a.size}-volpack-rounds{tail}.png")
    tv, th = [], []
    for _ in range(a.rounds):
        tv.append(volpack(exe, sc, *vol, a.size, a.repeat, png_vp)[1])
        th.append(hisplat(sc, a.size, extra, a.repeat, 1, png_h, ref)["time_ms"])
    path = os.path.join(OUT, f"{name}-{a.size}-volpack-rounds{tail}.md")
    caption = f"{a.rounds} alternating rounds, medians of {a.repeat} frames each, one thread"
    line = rounds_report(path, caption, "VolPack", (name, a.size, " ".join(extra) or "defaults"),
                         (tv, th), (error(png_vp, ref), error(png_h, ref)))
    print(line, flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--scenes", default="mni,mni-top,mni-grey")
    ap.add_argument("--rounds", type=int, default=0,
                    help="alternating rounds of VolPack against one hisplat render")
    ap.add_argument("--rounds-args", default="", help="that render's hisplat options")
    ap.add_argument("--table-off", action="store_true", help="skip the table's rows")
    a = start(ap)
    tmp = tempfile.mkdtemp()
    exe = os.path.join(tmp, "volpack_peer")
    run(["gcc", "-O2", "-o", exe, SRC, "-lvolpack", "-lm"])
    for name in a.scenes.split(","):
        sc = dict(SCENES[name])
        dims, spacing, data = read_nifti_u8(sc["volume"])
        raw = os.path.join(tmp, "volume.raw")
        open(raw, "wb").write(data)
        ref = os.path.join(OUT, f"{name}-{a.size}-reference.png")
        if not (a.table_off and os.path.exists(ref)):
            reference(sc, a.size, 2, ref)
        if a.rounds > 0:
            rounds(exe, sc, name, (raw, dims, spacing), a, ref)
        if a.table_off:
            continue
        rows = []
        png_vp = os.path.join(OUT, f"{name}-{a.size}-volpack.png")
        classify, t = volpack(exe, sc, raw, dims, spacing, a.size, a.repeat, png_vp)
        rows.append(("volpack", t, error(png_vp, ref)))
        print(f"{name}: volpack {t:.1f} ms (classification {classify:.0f} ms) error {rows[-1][2]:.3f}", flush=True)
        for label, extra in [
            ("hisplat defaults", []),
            ("hisplat fast, one sample per slab", ["--preintegration", "0"]),
            ("hisplat complete", ["--method", "complete"]),
            ("hisplat fast, early termination", ["--method", "fast", "--early-termination", "3.1e-5"]),
            ("hisplat fast, stride 3, pre-integrated 64", ["--stride", "3", "--preintegration", "64"]),
            ("hisplat fast, stride 4", ["--stride", "4"]),
            ("hisplat fast, stride 6", ["--stride", "6"]),
        ]:
            slug = "-".join(label.split()[1:]).replace(",", "")
            out = os.path.join(OUT, f"{name}-{a.size}-{slug}.png")
            st = hisplat(sc, a.size, extra, a.repeat, 1, out, ref)
            rows.append((label, st["time_ms"], st["error"]["mean_abs"]))
            print(f"{name}: {label:<36} {st['time_ms']:7.1f} ms  error {rows[-1][2]:.3f}", flush=True)
        md = table(os.path.join(OUT, f"{name}-{a.size}-volpack.md"), rows, "VolPack")
        print(f"(VolPack classifies in {classify:.0f} ms per transfer function; hisplat's "
              f"brick summary is built once per volume, classified per frame)\n" + md, flush=True)


if __name__ == "__main__":
    main()
