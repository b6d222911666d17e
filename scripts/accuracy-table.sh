#!/usr/bin/env bash
# Mean absolute error (0-255) of every method against the f64 ray-cast
# reference (step 0.05), ripples 41³, smooth surface-like transfer function,
# tent kernel, shaded, at several views. Prints a Markdown table.
# Usage: scripts/accuracy-table.sh [SIZE]   (default 256)
set -euo pipefail
size=${1:-256}
cd "$(dirname "$0")/.."
cargo build --release -q -p hisplat-host
bin=target/release/hisplat
out=$(mktemp -d)
tf="0,0,0,0,0;0.3,0.2,0.3,0.8,0;0.5,1,0.7,0.3,0.25;0.7,0.9,0.9,0.9,0;1,0,0,0,0"
common=(--size "${size}x${size}" --tf-points "$tf" --zoom 1.3 --threads 0)
err() { sed -n 's/.*mean error \([0-9.]*\).*/\1/p'; }
echo "| view (az, el) | standard | fast | complete | intermediate M=4 | raycast L=0.5 | complete / standard |"
echo "|---|---|---|---|---|---|---|"
for view in "10 5" "30 30" "45 0" "45 35.264389682754654"; do
  set -- $view
  cam=(--azimuth "$1" --elevation "$2")
  $bin render "${common[@]}" "${cam[@]}" --method raycast --numeric f64 --step 0.05 --lut-len 65536 -o "$out/ref.png" 2>/dev/null
  row="| $1, $(printf %.2f "$2")"
  declare -A e
  for m in standard fast complete intermediate; do
    e[$m]=$($bin render "${common[@]}" "${cam[@]}" --method $m -o "$out/$m.png" --reference "$out/ref.png" 2>&1 | err)
    row="$row | ${e[$m]}"
  done
  rc=$($bin render "${common[@]}" "${cam[@]}" --method raycast --step 0.5 -o "$out/rc.png" --reference "$out/ref.png" 2>&1 | err)
  ratio=$(awk -v c="${e[complete]}" -v s="${e[standard]}" 'BEGIN { printf "%.2f", c / s }')
  echo "$row | $rc | $ratio |"
done
rm -rf "$out"
