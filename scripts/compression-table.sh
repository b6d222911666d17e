#!/usr/bin/env bash
# Retained fraction and reconstruction error against threshold (thesis Fig
# 5.4) for the ripples phantom, per wavelet family. Prints a Markdown table.
# Usage: scripts/compression-table.sh [PHANTOM]   (default ripples:64)
set -euo pipefail
phantom=${1:-ripples:64}
cd "$(dirname "$0")/.."
cargo build --release -q -p hisplat-host
bin=target/release/hisplat
out=$(mktemp -d)
echo "| wavelet | threshold | retained | mean abs error | max abs error | L∞ bound | bytes |"
echo "|---|---|---|---|---|---|---|"
for w in haar daub4 bspline2 bspline4; do
  for t in 0 0.001 0.003 0.01 0.03; do
    $bin compress --phantom "$phantom" --wavelet $w --levels 3 --threshold $t -o "$out/v.hwv" --stats "$out/s.json" 2>/dev/null
    get() { sed -n "s/.*\"$1\": \([-0-9.e]*\).*/\1/p" "$out/s.json"; }
    printf '| %s | %s | %.2f %% | %.2e | %.2e | %.3g | %s |\n' $w $t \
      "$(awk -v r="$(get retained)" 'BEGIN { print 100 * r }')" "$(get mean_abs_error)" "$(get max_abs_error)" "$(get linf_bound)" "$(get bytes)"
  done
done
rm -rf "$out"
