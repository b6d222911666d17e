#!/usr/bin/env python3
"""hisplat side by side with VTK's CPU ray caster (vtkFixedPointVolumeRayCastMapper).

Renders the same scenes — same volume file, transfer function, orthographic
camera, image size — with VTK (offscreen, AutoAdjustSampleDistances off,
explicit sample distance, two threads) and with hisplat's methods, and
measures each image against the same f64 reference (hisplat ray casting,
step 0.05, `hisplat compare`: docs/DESIGN.md's mean absolute error on 0–255).
Writes benches/peer/results/<scene>.csv, a plot <scene>.svg and the images.

Not part of `cargo test`. Needs: pip install vtk numpy (VTK 9.x); the
hisplat binary is built with cargo. Usage:

    python3 benches/peer/vtk_peer.py [--size 512] [--repeat 5] [--scenes ripples,mni]
                                     [--rounds 9] [--rounds-step 0.25]
                                     [--rounds-args "--stride 3"] [--table-off]

`--rounds R` then times a headline pair — VTK at L = 0.5 (`--rounds-step`)
against hisplat's defaults (`--rounds-args`) — in R alternating rounds (each a median of `--repeat`
frames) and reports the median of the rounds' speed ratios and their
range: on a noisy machine a ratio from one round each can move 1.5x
between runs, while alternation exposes both to the same load.

Conventions bridged (see README.md, "Against VTK and VolPack"):
- camera: hisplat's pixel is diag/(max(w,h)·zoom) world units, so VTK's
  ParallelScale = pixel·h/2; the view direction and up vector are computed
  from hisplat's azimuth/elevation formula; focal point = volume centre.
- opacity: both use alpha per world unit (VTK ScalarOpacityUnitDistance=1)
  corrected per sample as 1-(1-a)^step.
- classification: both interpolate the scalar (trilinear) and then classify
  (VTK: InterpolationTypeToLinear); colour contributes c·a.
- densities: hisplat maps u8 by /255 and float data through --window; the
  VTK transfer function's control points are scaled by the same window.
- unshaded emission–absorption: VTK's shading model (ambient/diffuse/
  specular on its own light kit) differs from hisplat's headlight, so the
  comparison is made without shading.
"""
import argparse, csv, math, os, sys, tempfile, time

import numpy as np
import vtk

from common import (BIN, OUT, SCENES, basis, error, hisplat, reference, rounds_report, run, start,
                    table, upsampled)


def vtk_render(sc, size, step, repeat, threads, png):
    reader = vtk.vtkNIFTIImageReader()
    reader.SetFileName(sc["volume"])
    reader.Update()
    img = reader.GetOutput()
    lo, hi = sc["window"]
    opacity, colour = vtk.vtkPiecewiseFunction(), vtk.vtkColorTransferFunction()
    for d, r, g, b, a in sc["tf"]:
        opacity.AddPoint(lo + d * (hi - lo), a)
        colour.AddRGBPoint(lo + d * (hi - lo), r, g, b)
    prop = vtk.vtkVolumeProperty()
    prop.SetScalarOpacity(opacity)
    prop.SetColor(colour)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()
    prop.SetScalarOpacityUnitDistance(1.0)
    mapper = vtk.vtkFixedPointVolumeRayCastMapper()
    mapper.SetInputData(img)
    mapper.SetAutoAdjustSampleDistances(0)
    mapper.SetSampleDistance(step)
    mapper.SetImageSampleDistance(1.0)
    mapper.SetNumberOfThreads(threads)
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    ren = vtk.vtkRenderer()
    ren.SetBackground(0, 0, 0)
    ren.AddVolume(volume)
    win = vtk.vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetSize(size, size)
    win.AddRenderer(ren)
    dims = img.GetDimensions()
    sp = img.GetSpacing()
    ext = [(dims[i] - 1) * sp[i] for i in range(3)]
    diag = math.sqrt(sum(e * e for e in ext))
    pixel = diag / size / sc["zoom"]
    eye, _, up = basis(sc["azimuth"], sc["elevation"])
    centre = np.array(img.GetCenter())
    cam = ren.GetActiveCamera()
    cam.ParallelProjectionOn()
    cam.SetFocalPoint(*centre)
    cam.SetPosition(*(centre + eye * 4 * diag))
    cam.SetViewUp(*up)
    cam.SetParallelScale(pixel * size / 2)
    ren.ResetCameraClippingRange()
    win.Render()  # warm-up: builds VTK's tables
    times = []
    for _ in range(repeat):
        volume.Modified()
        t = time.perf_counter()
        win.Render()
        times.append((time.perf_counter() - t) * 1e3)
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(win)
    grab.SetInputBufferTypeToRGB()
    grab.ReadFrontBufferOff()
    grab.Update()
    w = vtk.vtkPNGWriter()
    w.SetFileName(png)
    w.SetInputConnection(grab.GetOutputPort())
    w.Write()
    return sorted(times)[len(times) // 2]


def svg(rows, title, path):
    w, h, m = 720, 440, 70
    lt = [math.log10(r[1]) for r in rows]
    le = [math.log10(max(r[2], 1e-3)) for r in rows]
    t0, t1 = min(lt) - 0.1, max(lt) + 0.1
    e0, e1 = min(le) - 0.1, max(le) + 0.1
    x = lambda v: m + (v - t0) / (t1 - t0) * (w - 2 * m)
    y = lambda v: h - m - (v - e0) / (e1 - e0) * (h - 2 * m)
    s = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="11">',
         '<rect width="100%" height="100%" fill="white"/>',
         f'<text x="{w/2}" y="22" text-anchor="middle" font-size="14">{title}</text>',
         f'<line x1="{m}" y1="{h-m}" x2="{w-m}" y2="{h-m}" stroke="black"/>',
         f'<line x1="{m}" y1="{m}" x2="{m}" y2="{h-m}" stroke="black"/>',
         f'<text x="{w/2}" y="{h-20}" text-anchor="middle">time per frame (ms, log)</text>',
         f'<text x="16" y="{h/2}" transform="rotate(-90 16 {h/2})" text-anchor="middle">mean abs error vs f64 reference (log)</text>']
    for d in range(math.ceil(t0), math.floor(t1) + 1):
        s.append(f'<text x="{x(d):.1f}" y="{h-m+16}" text-anchor="middle">{10**d:g}</text>')
    for d in range(math.ceil(e0), math.floor(e1) + 1):
        s.append(f'<text x="{m-6}" y="{y(d):.1f}" text-anchor="end">{10**d:g}</text>')
    for (label, t, e), a, b in zip(rows, lt, le):
        c = "#d33" if label.startswith("vtk") else "#357"
        s.append(f'<circle cx="{x(a):.1f}" cy="{y(b):.1f}" r="4" fill="{c}"/>'
                 f'<text x="{x(a)+6:.1f}" y="{y(b)-4:.1f}" fill="{c}">{label}</text>')
    open(path, "w").write("\n".join(s + ["</svg>"]) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--size", type=int, default=512)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--scenes", default="ripples,mni,mni-top,mni-grey,mni2x")
    ap.add_argument("--rounds", type=int, default=0,
                    help="alternating rounds of VTK L=0.5 against hisplat's defaults")
    ap.add_argument("--rounds-step", type=float, default=0.5,
                    help="VTK's sample distance in the rounds")
    ap.add_argument("--rounds-args", default="",
                    help="hisplat's options in the rounds (default: none, its defaults)")
    ap.add_argument("--table-off", action="store_true",
                    help="skip the table's rows (with --rounds: only the rounds)")
    a = start(ap)
    tmp = tempfile.mkdtemp()
    run([BIN, "phantom", "ripples:41", "-o", os.path.join(tmp, "ripples41.nii")])
    vtk.vtkMultiThreader.SetGlobalMaximumNumberOfThreads(a.threads)
    for name in a.scenes.split(","):
        sc = dict(SCENES[name])
        if name == "mni2x":
            upsampled(SCENES["mni"]["volume"], sc["volume"])
        if not os.path.isabs(sc["volume"]):
            sc["volume"] = os.path.join(tmp, sc["volume"])
        ref = os.path.join(OUT, f"{name}-{a.size}-reference.png")
        if not (a.table_off and os.path.exists(ref)):
            reference(sc, a.size, a.threads, ref)
        if not a.table_off:
            rows_of(sc, name, a, ref)
        if a.rounds > 0:
            rounds(sc, name, a, ref)


def rounds(sc, name, a, ref):
    """VTK at L = `--rounds-step` and hisplat (its defaults, or `--rounds-args`),
    alternating: each round's speed ratio (VTK's time over hisplat's),
    their median and range, and both errors; written to
    <scene>-<size>-rounds-<step>[-<args>].md."""
    extra = a.rounds_args.split()
    slug = "-".join(x.lstrip("-") for x in extra)
    step = a.rounds_step
    png_v = os.path.join(OUT, f"{name}-{a.size}-vtk-{step}.png")
    png_h = os.path.join(OUT, f"{name}-{a.size}-rounds{'-' + slug if slug else ''}.png")
    tv, th = [], []
    for _ in range(a.rounds):
        tv.append(vtk_render(sc, a.size, step, a.repeat, a.threads, png_v))
        th.append(hisplat(sc, a.size, extra, a.repeat, a.threads, png_h, ref)["time_ms"])
    path = os.path.join(OUT, f"{name}-{a.size}-rounds-{step}{'-' + slug if slug else ''}.md")
    caption = f"{a.rounds} alternating rounds, medians of {a.repeat} frames each, {a.threads} threads"
    line = rounds_report(path, caption, f"VTK L = {step:g}", (name, a.size, " ".join(extra) or "defaults"),
                         (tv, th), (error(png_v, ref), error(png_h, ref)))
    print(line, flush=True)


def rows_of(sc, name, a, ref):
    """The table's rows for one scene: VTK at three sample distances and
    hisplat's methods and knobs."""
    rows = []
    for step in [1.0, 0.5, 0.25]:
        png = os.path.join(OUT, f"{name}-{a.size}-vtk-{step}.png")
        t = vtk_render(sc, a.size, step, a.repeat, a.threads, png)
        rows.append((f"vtk L={step}", t, error(png, ref)))
        print(f"{name}: {rows[-1][0]:<44} {t:9.1f} ms  error {rows[-1][2]:.3f}", flush=True)
    for label, extra in [
        ("hisplat defaults", []),
        ("hisplat fast, one sample per slab", ["--preintegration", "0"]),
        ("hisplat fast, pre-integrated 64", ["--preintegration", "64"]),
        ("hisplat complete", ["--method", "complete"]),
        ("hisplat complete, no early termination", ["--method", "complete", "--early-termination", "0"]),
        ("hisplat intermediate M=2", ["--method", "intermediate", "--slices", "2"]),
        ("hisplat intermediate M=2, one sample per slab",
         ["--method", "intermediate", "--slices", "2", "--preintegration", "0"]),
        ("hisplat fast, warp once", ["--method", "fast", "--warp", "once"]),
        ("hisplat fast, stride 2", ["--stride", "2"]),
        ("hisplat fast, stride 3", ["--stride", "3"]),
        ("hisplat raycast L=0.5", ["--method", "raycast", "--step", "0.5"]),
    ]:
        slug = "-".join(label.split()[1:]).replace(",", "").replace("=", "")
        png = os.path.join(OUT, f"{name}-{a.size}-{slug}.png")
        st = hisplat(sc, a.size, extra, a.repeat, a.threads, png, ref)
        rows.append((label, st["time_ms"], st["error"]["mean_abs"]))
        print(f"{name}: {label:<44} {st['time_ms']:9.1f} ms  error {rows[-1][2]:.3f}", flush=True)
    with open(os.path.join(OUT, f"{name}-{a.size}.csv"), "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["renderer", "time_ms", "mean_abs_error"])
        wr.writerows([(l, f"{t:.2f}", f"{e:.4f}") for l, t, e in rows])
    svg(rows, f"{name} {a.size}x{a.size}, {a.threads} threads, unshaded", os.path.join(OUT, f"{name}-{a.size}.svg"))
    print(table(os.path.join(OUT, f"{name}-{a.size}.md"), rows, "VTK"), flush=True)


if __name__ == "__main__":
    main()
