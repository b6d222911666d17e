#!/usr/bin/env python3
"""Out-of-core rendering: a volume larger than the memory it is rendered in.

Writes a 2048 x 2048 x 1024 u8 raw volume (4 GiB; not committed, kept in
--dir and reused) — a thick hollow sphere with ripples on its surface and a
solid core, everything else empty — then renders it at 512^2 with the
hisplat binary while polling /proc/PID/status every 20 ms for the process's
anonymous memory (RssAnon: what the renderer allocates, as opposed to the
file's pages the kernel maps in and can drop) and its resident set (VmRSS).
Prints one table row per render. Needs numpy. Usage:

    python3 scripts/outofcore.py [--dir /tmp/hisplat-ooc] [--size 512] [--dims 2048,2048,1024]
"""
import argparse, os, subprocess, sys, time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "target", "release", "hisplat")


def write_volume(path, dims):
    nx, ny, nz = dims
    want = nx * ny * nz
    if os.path.exists(path) and os.path.getsize(path) == want:
        return
    y, x = np.mgrid[0:ny, 0:nx].astype(np.float32)
    cx, cy, cz = nx / 2, ny / 2, nz / 2
    r_out = 0.45 * min(nx, ny, 2 * nz)
    with open(path + ".part", "wb") as f:
        for z in range(nz):
            # Distances in units of the sphere's radius (z stretched: the
            # volume is half as deep).
            dz = (z - cz) * (nx / nz) / 2
            r = np.sqrt((x - cx) ** 2 + (y - cy) ** 2 + dz * dz) / r_out
            theta = np.arctan2(y - cy, x - cx)
            shell = (r > 0.8 + 0.03 * np.sin(12 * theta)) & (r < 1.0)
            core = r < 0.25
            v = np.where(shell, 120 + 100 * (r - 0.8) / 0.2, 0) + np.where(core, 230, 0)
            f.write(v.astype(np.uint8).tobytes())
    os.replace(path + ".part", path)


def render(args, label):
    """Runs hisplat, polling its memory; (seconds, peak RssAnon MiB, peak VmRSS MiB)."""
    t0 = time.time()
    p = subprocess.Popen([BIN] + args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    anon = rss = 0
    while p.poll() is None:
        try:
            with open(f"/proc/{p.pid}/status") as s:
                for line in s:
                    if line.startswith("RssAnon:"):
                        anon = max(anon, int(line.split()[1]))
                    elif line.startswith("VmRSS:"):
                        rss = max(rss, int(line.split()[1]))
        except FileNotFoundError:
            break
        time.sleep(0.02)
    err = p.stderr.read()
    if p.returncode != 0:
        sys.exit(f"{label}: hisplat failed:\n{err}")
    return time.time() - t0, anon / 1024, rss / 1024, err


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--dir", default="/tmp/hisplat-ooc")
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--dims", default="2048,2048,1024")
    a = ap.parse_args()
    dims = [int(v) for v in a.dims.split(",")]
    os.makedirs(a.dir, exist_ok=True)
    vol = os.path.join(a.dir, "sphere-%dx%dx%d.raw" % tuple(dims))
    t = time.time()
    write_volume(vol, dims)
    print(f"volume: {vol} ({os.path.getsize(vol) / 2**30:.2f} GiB, written in {time.time() - t:.0f} s)")
    common = ["render", "--input", vol, "--dims", a.dims, "--type", "u8",
              "--size", f"{a.size}x{a.size}", "--threads", "2",
              "--tf-points", "0,0,0,0,0;0.4,0,0,0,0;0.5,0.9,0.6,0.4,0.02;0.9,1,1,1,0.5;1,1,1,1,0.5",
              "--azimuth", "30", "--elevation", "20"]
    print("| render | wall time (s) | peak RssAnon (MiB) | peak VmRSS (MiB) |")
    print("|---|---|---|---|")
    for method in ["fast", "complete"]:
        png = os.path.join(a.dir, f"{method}.png")
        secs, anon, rss, err = render(common + ["--method", method, "-o", png], method)
        print(f"| {method} {a.size}² | {secs:.1f} | {anon:.0f} | {rss:.0f} |", flush=True)


if __name__ == "__main__":
    main()
