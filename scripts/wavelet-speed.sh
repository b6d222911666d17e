#!/usr/bin/env bash
# Wavelet splatting against `complete` on one volume, per retained
# fraction (the README's "speed on the whole MNI head" table): compresses
# once per fraction, then alternates a wavelet render with a `complete`
# render of the original (its defaults: empty-space skipping, early
# termination; the same kernel) for ROUNDS rounds, each the median of
# REPEAT frames; prints the medians over rounds, the median of the
# per-round ratios (this machine is noisy: a round's two renders see the
# same load), the first
# wavelet frame (it builds the caches the others reuse) and the wavelet
# image's error against the `complete` one.
# Usage: scripts/wavelet-speed.sh [VOLUME] — default data/mni.nii.gz.
# Environment: BIN (target/release/hisplat), KEEP ("0.01 0.05 0.2 1"),
# ROUNDS (3), REPEAT (3), WAVELET (bspline3), LEVELS (4), KERNEL
# (quadratic), VIEW ("--azimuth 90 --elevation 0"), TF (mri-head),
# SPARSE ("1 0": the --sparse-levels settings, a row each).
set -euo pipefail
cd "$(dirname "$0")/.."
vol=${1:-data/mni.nii.gz}
bin=${BIN:-target/release/hisplat}
[ -n "${BIN:-}" ] || cargo build --release -q -p hisplat-host
rounds=${ROUNDS:-3}; repeat=${REPEAT:-3}
read -r -a view <<< "${VIEW:---azimuth 90 --elevation 0}"
common=(--tf "${TF:-mri-head}" "${view[@]}" --size 256x256 --shading off --threads 2
        --kernel "${KERNEL:-quadratic}" --repeat "$repeat")
out=$(mktemp -d); trap 'rm -rf "$out"' EXIT
get() { sed -n "s/.*\"$1\": \([-0-9.e]*\).*/\1/p" "$2" | head -1; }
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
echo "| kept | compress | --sparse-levels | wavelet | first wavelet frame | complete | ratio (median of rounds) | error (grey levels) |"
echo "|---|---|---|---|---|---|---|---|"
for keep in ${KEEP:-0.01 0.05 0.2 1}; do
  t0=$(date +%s.%N)
  "$bin" compress --input "$vol" --wavelet "${WAVELET:-bspline3}" --levels "${LEVELS:-4}" \
    --keep "$keep" -o "$out/v.hwv" 2>/dev/null
  tz=$(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')
  for sparse in ${SPARSE:-1 0}; do
  : > "$out/w"; : > "$out/c"; : > "$out/f"; : > "$out/r"
  for _ in $(seq "$rounds"); do
    "$bin" render --input "$vol" --method complete "${common[@]}" -o "$out/c.png" \
      --stats "$out/c.json" 2>/dev/null
    get time_ms "$out/c.json" >> "$out/c"
    "$bin" render --input "$out/v.hwv" --method wavelet "${common[@]}" --sparse-levels "$sparse" \
      -o "$out/w.png" --stats "$out/w.json" --reference "$out/c.png" 2>/dev/null
    get time_ms "$out/w.json" >> "$out/w"
    awk -v a="$(get time_ms "$out/w.json")" -v b="$(get time_ms "$out/c.json")" \
      'BEGIN { print a / b }' >> "$out/r"
    # The slowest repeat: the one that built the caches.
    tr -d ' \n' < "$out/w.json" | sed 's/.*"times_ms":\[\([^]]*\)\].*/\1/' | tr ',' '\n' \
      | sort -g | tail -1 >> "$out/f"
  done
  tw=$(median < "$out/w"); tc=$(median < "$out/c"); tf=$(median < "$out/f")
  tr=$(median < "$out/r")
  printf '| %s %% | %s s | %s | %.0f ms | %.0f ms | %.1f ms | %.2f× | %.3f |\n' \
    "$(awk -v k="$keep" 'BEGIN { print 100 * k }')" "$tz" "$sparse" "$tw" "$tf" "$tc" \
    "$tr" "$(get mean_abs "$out/w.json")"
  done
done
