#!/usr/bin/env bash
# Speed-versus-accuracy knobs of one scene (ripples 41³, smooth surface-like
# TF, tent kernel, shaded, 256², az 30 el 30), each against the f64 reference:
# mean absolute error (0-255) and median time over 5 renders on one thread.
# Usage: scripts/knobs.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p hisplat-host
bin=target/release/hisplat
out=$(mktemp -d)
tf="0,0,0,0,0;0.3,0.2,0.3,0.8,0;0.5,1,0.7,0.3,0.25;0.7,0.9,0.9,0.9,0;1,0,0,0,0"
common=(--size 256x256 --tf-points "$tf" --zoom 1.3 --azimuth 30 --elevation 30)
$bin render "${common[@]}" --method raycast --numeric f64 --step 0.05 --lut-len 65536 --threads 0 -o "$out/ref.png" 2>/dev/null
row() { # label, then render options
  local label=$1; shift
  $bin render "${common[@]}" --threads 1 --repeat 5 "$@" -o "$out/x.png" --reference "$out/ref.png" --stats "$out/s.json" 2>/dev/null
  local t e
  t=$(sed -n 's/.*"time_ms": \([0-9.]*\).*/\1/p' "$out/s.json")
  e=$(sed -n 's/.*"mean_abs": \([0-9.]*\).*/\1/p' "$out/s.json")
  printf '| %s | %.3f | %.1f |\n' "$label" "$e" "$t"
}
echo "| knob | mean error | time (ms) |"
echo "|---|---|---|"
for k in 1 2 4 8; do row "complete, sheet-res $k" --method complete --sheet-res $k; done
for l in 64 256 1024 4096; do row "complete, lut-len $l" --method complete --lut-len $l; done
row "complete, per-voxel" --method complete --splat per-voxel
row "complete, classify per sheet (thesis)" --method complete --classify sheet
row "complete, pre-integrated 128" --method complete --preintegration 128
row "complete, fixed point" --method complete --numeric fixed
for m in 1 2 4 8; do row "intermediate, M = $m" --method intermediate --slices $m; done
for r in 2 4 8 16; do row "standard, footprint-res $r" --method standard --footprint-res $r; done
for l in 1 0.5 0.25; do row "raycast, step $l" --method raycast --step $l; done
row "raycast, step 0.5, early termination 0.01" --method raycast --step 0.5 --early-termination 0.01
rm -rf "$out"
