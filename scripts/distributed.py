#!/usr/bin/env python3
"""Strong scaling of `hisplat render --distributed` on this machine: the
MNI head upsampled twice (394 x 466 x 378, 69 M voxels, a raw .nii the
ranks map; written by benches/peer/common.py on first use) at 512^2,
lateral view, one thread per rank: one process, then mpirun with 1 and 2
ranks, alternating rounds; per-frame medians (render and compositing,
rank 0's clock between barriers), their ratio, bytes exchanged and the
difference from the one-process image.

Needs the binary built with MPI: cargo build --release -p hisplat-host
--features mpi (and numpy for writing the volume)."""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "benches", "peer"))
from common import BIN, OUT, SCENES, run, tf_arg, upsampled  # noqa: E402

ROUNDS = int(os.environ.get("ROUNDS", "5"))
REPEAT = 5


def render(ranks, png, size, threads=1):
    sc = SCENES["mni2x"]
    cmd = [BIN, "render", "--input", sc["volume"], "--window", "%g,%g" % sc["window"],
           "--tf-points", tf_arg(sc["tf"]), "--shading", "off",
           "--azimuth", str(sc["azimuth"]), "--elevation", str(sc["elevation"]),
           "--zoom", str(sc["zoom"]), "--size", f"{size}x{size}", "--threads", str(threads),
           "--repeat", str(REPEAT), "-o", png, "--stats", png + ".json"]
    if ranks:
        cmd = ["mpirun", "--oversubscribe", "--allow-run-as-root", "-np", str(ranks)] + cmd
        cmd.append("--distributed")
    run(cmd)
    return json.load(open(png + ".json"))


def projection(one, overhead, image_bytes):
    """Per-frame time on paper for N ranks: the render divides by N (the
    slabs share the work; the measured 2-rank frame is within a few percent
    of half), direct send costs every rank (N-1)/N of an image out and in,
    and rank 0 gathers (N-1)/N of it, at a link's bandwidth, plus 2N
    messages' latency and what the measured 2-rank frame spent beyond its
    slowest rank's render (exchange, compositing, waits: an upper bound on
    the fixed cost, since it includes the 2-rank exchange itself)."""
    rows = ["| ranks | render (ms) | compositing, 10 Gb/s (ms) | frame, 10 Gb/s (ms) | "
            "compositing, 100 Gb/s (ms) | frame, 100 Gb/s (ms) |", "|---|---|---|---|---|---|"]
    for n in (2, 8, 16, 32, 64):
        render = one / n
        cells = []
        for gbit in (10, 100):
            bw = gbit / 8 * 1e9
            comp = 2 * (n - 1) / n * image_bytes / bw * 1e3 + 2 * n * 2e-3 + overhead
            cells += [f"{comp:.1f}", f"{render + comp:.1f}"]
        rows.append(f"| {n} | {render:.1f} | " + " | ".join(cells) + " |")
    return "\n".join(rows) + "\n"


def main():
    os.makedirs(OUT, exist_ok=True)
    upsampled(SCENES["mni"]["volume"], SCENES["mni2x"]["volume"])
    size = 512
    runs = [("one process", 0, 1), ("one process, 2 threads", 0, 2), ("1 rank", 1, 1),
            ("2 ranks", 2, 1)]
    times = {label: [] for label, _, _ in runs}
    last = {}
    for r in range(ROUNDS):
        for label, ranks, threads in runs:
            png = os.path.join(OUT, f"distributed-{ranks}-{threads}.png")
            st = render(ranks, png, size, threads)
            times[label].append(st["time_ms"])
            last[label] = (png, st)
        print(f"round {r + 1}: " + ", ".join(f"{k} {v[-1]:.1f} ms" for k, v in times.items()),
              flush=True)
    med = {k: sorted(v)[len(v) // 2] for k, v in times.items()}
    ratios = sorted(a / b for a, b in zip(times["1 rank"], times["2 ranks"]))
    threads = sorted(a / b for a, b in zip(times["one process"], times["one process, 2 threads"]))
    diff = subprocess.run([BIN, "compare", last["one process"][0], last["2 ranks"][0]],
                          capture_output=True, text=True).stdout.split()
    st = last["2 ranks"][1]
    rows = [
        "| run | per-frame median (ms) |",
        "|---|---|",
    ] + [f"| {k} | {v:.1f} |" for k, v in med.items()]
    text = "\n".join(rows) + (
        f"\n\nstrong scaling 1 -> 2 ranks: {med['1 rank'] / med['2 ranks']:.2f}x "
        f"(median of per-round ratios {ratios[len(ratios) // 2]:.2f}x; one process, 1 -> 2 "
        f"threads: {threads[len(threads) // 2]:.2f}x); ranks rendered their slabs in "
        f"{', '.join('%.1f' % t for t in st['rank_render_ms'])} ms (the last frame), the frame "
        f"{st['composite_ms']:.1f} ms more (median: exchange, compositing, waits); "
        f"bytes exchanged per frame {st['bytes_exchanged']} "
        f"({st['bytes_exchanged'] / st['image_bytes']:.2f} images of {st['image_bytes']} bytes); "
        f"2 ranks against one process: mean {diff[1]}, max {diff[3]} grey levels\n")
    text += "\n" + projection(med["1 rank"], st["composite_ms"], st["image_bytes"])
    print(text)
    with open(os.path.join(OUT, "distributed.md"), "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
