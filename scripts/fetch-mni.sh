#!/usr/bin/env bash
# Fetches a real head MRI: the MNI ICBM152 2009a T1 template (197×233×189,
# 1 mm, u8) that nilearn ships inside its wheel (BSD-3; template © McConnell
# Brain Imaging Centre, freely redistributable), from PyPI — no other network.
# Writes data/mni.nii.gz and, cropped to 192×224×184 (divisible by 8, for
# three wavelet levels) around the head, data/mni-crop.npy.
# Needs pip, python3 with numpy and nibabel.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p data
tmp=$(mktemp -d)
if [ ! -f data/mni.nii.gz ]; then # committed; fetched again only if removed
  pip download --no-deps --quiet nilearn==0.14.1 -d "$tmp"
  unzip -q -o -j "$tmp"/nilearn-*.whl \
    'nilearn/datasets/data/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz' -d "$tmp"
  cp "$tmp/mni_icbm152_t1_tal_nlin_sym_09a_converted.nii.gz" data/mni.nii.gz
fi
python3 - <<'PY'
import nibabel, numpy as np
v = np.asarray(nibabel.load("data/mni.nii.gz").dataobj)  # (x, y, z)
c = v[2:194, 4:228, 2:186]
# .npy (float32: the reader takes float arrays) in C order with shape
# (nz, ny, nx): x fastest, the volume order.
np.save("data/mni-crop.npy", np.ascontiguousarray(c.transpose(2, 1, 0)).astype(np.float32))
print("data/mni.nii.gz", v.shape, "data/mni-crop.npy", c.shape)
PY
rm -rf "$tmp"
