#!/usr/bin/env bash
# The README's gallery of a real volume: the MNI ICBM152 T1 head template
# (data/mni.nii.gz; scripts/fetch-mni.sh fetches it and writes the cropped
# data/mni-crop.npy that wavelet splatting needs), 256², lateral view, by
# complete and intermediate splatting, ray casting, an X-ray, and wavelet
# splatting of the volume compressed to 5 % of its coefficients. Writes
# docs/gallery-mni.png and prints each render's time and its error against
# the f64 reference.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -f data/mni-crop.npy ] || scripts/fetch-mni.sh
cargo build --release -q -p hisplat-host
bin=target/release/hisplat
out=$(mktemp -d)
view=(--size 256x256 --azimuth 90 --elevation 0)
head=(--tf mri-head)
xray=(--tf xray --absorption-only)
ref=(--method raycast --numeric f64 --step 0.05 --lut-len 65536)
$bin render --input data/mni.nii.gz "${view[@]}" "${head[@]}" "${ref[@]}" -o "$out/ref.png"
$bin render --input data/mni.nii.gz "${view[@]}" "${xray[@]}" "${ref[@]}" -o "$out/ref-xray.png"
r() { # name reference args…
  local name=$1 refimg=$2; shift 2
  $bin render "${view[@]}" "$@" --repeat 3 -o "$out/$name.png" --reference "$refimg" --stats "$out/$name.json"
  python3 -c "import json,sys; s=json.load(open('$out/$name.json')); print('| $name | %.0f | %.3f |' % (s['time_ms'], s['error']['mean_abs']))"
}
echo "| render | time (ms) | mean error vs f64 ray casting |"
echo "|---|---|---|"
r complete "$out/ref.png" --input data/mni.nii.gz "${head[@]}" --method complete
r intermediate-m4 "$out/ref.png" --input data/mni.nii.gz "${head[@]}" --method intermediate --slices 4
r raycast-l0.5 "$out/ref.png" --input data/mni.nii.gz "${head[@]}" --method raycast --step 0.5
r xray-complete "$out/ref-xray.png" --input data/mni.nii.gz "${xray[@]}" --method complete
# The crop has its own box, so its reference is its own.
$bin render --input data/mni-crop.npy --window 0,255 "${view[@]}" "${head[@]}" "${ref[@]}" --boundary periodic -o "$out/ref-crop.png"
r wavelet-5pc "$out/ref-crop.png" --input data/mni-crop.npy --window 0,255 "${head[@]}" --method wavelet \
  --wavelet bspline2 --levels 3 --keep 0.05
$bin montage "$out"/{complete,intermediate-m4,raycast-l0.5,xray-complete,wavelet-5pc}.png --cols 5 -o docs/gallery-mni.png
echo "wrote docs/gallery-mni.png"
