#!/usr/bin/env bash
# Wavelet splatting against complete splatting at each threshold (thesis
# Fig 5.4/5.8 and its timing table): retained fraction, volume and image
# error, and render times of both wavelet paths and of `complete` on the
# same (uncompressed, periodic) volume with the same kernel.
# Usage: scripts/wavelet-table.sh [SOURCE-FLAGS] — e.g.
#   scripts/wavelet-table.sh --phantom ripples:64
#   scripts/wavelet-table.sh --input data/mni-crop.npy --tf mri-head   (scripts/fetch-mni.sh)
# Environment: WAVELET (bspline2), KERNEL (tent), SIZE (256x256), REPEAT (5).
set -euo pipefail
cd "$(dirname "$0")/.."
src=("${@:---phantom ripples:64}")
[ $# -eq 0 ] && src=(--phantom ripples:64)
w=${WAVELET:-bspline2}; kernel=${KERNEL:-tent}; size=${SIZE:-256x256}; repeat=${REPEAT:-5}
cargo build --release -q -p hisplat-host
bin=target/release/hisplat
out=$(mktemp -d)
get() { sed -n "s/.*\"$1\": \([-0-9.e]*\).*/\1/p" "$2" | head -1; }
common=(--size "$size" --kernel "$kernel" --boundary periodic)
# Source flags for compress: --phantom or --input only.
csrc=(); i=0; a=("${src[@]}")
while [ $i -lt ${#a[@]} ]; do
  case "${a[$i]}" in --phantom|--input) csrc+=("${a[$i]}" "${a[$((i+1))]}"); i=$((i+2));; *) i=$((i+1));; esac
done
$bin render "${src[@]}" "${common[@]}" --method complete --repeat "$repeat" -o "$out/c.png" --stats "$out/c.json" 2>/dev/null
tc=$(get time_ms "$out/c.json")
echo "complete: $tc ms ($w, kernel $kernel, $size, median of $repeat)" >&2
echo "| threshold | retained | volume mean / max error | image error vs uncompressed | separable ms | direct (thesis) ms | complete ms | separable / complete |"
echo "|---|---|---|---|---|---|---|---|"
for t in 0 0.001 0.003 0.01 0.03 0.1; do
  $bin compress "${csrc[@]}" --wavelet "$w" --levels 3 --threshold $t -o "$out/v.hwv" --stats "$out/s.json" 2>/dev/null
  rest=("${src[@]}"); filtered=()
  i=0; while [ $i -lt ${#rest[@]} ]; do
    case "${rest[$i]}" in --phantom|--input) i=$((i+2));; *) filtered+=("${rest[$i]}"); i=$((i+1));; esac
  done
  $bin render --input "$out/v.hwv" "${filtered[@]}" "${common[@]}" --method wavelet --repeat "$repeat" -o "$out/w.png" --stats "$out/w.json" --reference "$out/c.png" 2>/dev/null
  $bin render --input "$out/v.hwv" "${filtered[@]}" "${common[@]}" --method wavelet --splat per-voxel --repeat 1 -o "$out/d.png" --stats "$out/d.json" 2>/dev/null
  ts=$(get time_ms "$out/w.json"); td=$(get time_ms "$out/d.json")
  printf '| %s | %.2f %% | %.2e / %.2e | %.3f | %.1f | %.1f | %.1f | %.2f |\n' $t \
    "$(awk -v r="$(get retained "$out/s.json")" 'BEGIN { print 100 * r }')" \
    "$(get mean_abs_error "$out/s.json")" "$(get max_abs_error "$out/s.json")" \
    "$(get mean_abs "$out/w.json")" "$ts" "$td" "$tc" "$(awk -v a="$ts" -v b="$tc" 'BEGIN { print a / b }')"
done
rm -rf "$out"
