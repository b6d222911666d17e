#!/usr/bin/env python3
"""What each speed lever buys alone and combined, on real scenes.

Runs the hisplat binary with every lever off, each one on alone, and all
on (the defaults), alternating the runs (the machines are noisy) and
reporting medians of the per-run medians, the speed-up over "all off" and
the error against the f64 reference. Levers: empty-space skipping
(--skip-empty), 32-row tiles (--tile-rows 32 against one band per
thread), early termination at 2^-10, the square tiles the defaults pick
with early termination (whose finished rows and columns a tile stops
reconstructing; against whole-width bands, --tile-cols SIZE) and warping
once (--warp once).

    python3 benches/peer/levers.py [--size 256] [--threads 1] [--rounds 5] [--scenes mni,mni-top,mni-grey]
"""
import argparse, os, statistics

from common import OUT, SCENES, hisplat, reference, start

OFF = ["--skip-empty", "off", "--early-termination", "0"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--method", default="fast")
    ap.add_argument("--scenes", default="mni,mni-top,mni-grey")
    a = start(ap)
    band = str(-(-a.size // a.threads))
    configs = [
        ("all off", OFF + ["--tile-rows", band]),
        ("32-row tiles", OFF + ["--tile-rows", "32"]),
        ("empty-space skipping", ["--skip-empty", "on", "--early-termination", "0", "--tile-rows", band]),
        ("early termination 2^-10", ["--skip-empty", "off", "--tile-rows", band]),
        ("all but square tiles (bands)", ["--tile-cols", str(a.size)]),
        ("all (the defaults)", []),
        ("all, warp once", ["--warp", "once"]),
    ]
    for name in a.scenes.split(","):
        sc = SCENES[name]
        ref = os.path.join(OUT, f"{name}-{a.size}-reference.png")
        if not os.path.exists(ref):
            reference(sc, a.size, 2, ref)
        times = {label: [] for label, _ in configs}
        errors = {}
        for _ in range(a.rounds):
            for label, extra in configs:
                png = os.path.join(OUT, f"{name}-{a.size}-lever.png")
                st = hisplat(sc, a.size, ["--method", a.method] + extra, 3, a.threads, png, ref)
                times[label].append(st["time_ms"])
                errors[label] = st["error"]["mean_abs"]
        base = statistics.median(times["all off"])
        lines = [f"{name}, {a.size}², {a.method}, {a.threads} thread(s), medians of {a.rounds} alternating rounds",
                 "", "| levers | time (ms) | speed-up | mean error |", "|---|---|---|---|"]
        for label, _ in configs:
            t = statistics.median(times[label])
            lines.append(f"| {label} | {t:.1f} | {base / t:.2f}x | {errors[label]:.3f} |")
        text = "\n".join(lines) + "\n"
        open(os.path.join(OUT, f"{name}-{a.size}-levers.md"), "w").write(text)
        print(text, flush=True)


if __name__ == "__main__":
    main()
