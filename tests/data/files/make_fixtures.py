"""Writes the volume-file fixtures of tests/files.rs with other tools
(nibabel, pynrrd, numpy; MetaImage by hand), so the readers are checked
against files they did not write. Not run by the tests; run it with
`python3 make_fixtures.py` in this folder (pip install nibabel pynrrd numpy).

Every volume is 5 x 4 x 3 (x, y, z) with value v = x + 10 y + 100 z, stored
with x fastest, and spacing (0.5, 0.75, 2.0)."""
import gzip

import nibabel as nib
import nrrd
import numpy as np

nx, ny, nz = 5, 4, 3
x, y, z = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
v = (x + 10 * y + 100 * z)  # array axes (x, y, z)
sp = (0.5, 0.75, 2.0)

for dtype, tag in ((np.uint16, "u16"), (np.int16, "i16"), (np.float32, "f32")):
    img = nib.Nifti1Image(v.astype(dtype), np.diag(sp + (1.0,)))
    nib.save(img, f"vol_{tag}.nii")
nib.save(nib.Nifti1Image(v.astype(np.uint8), np.diag(sp + (1.0,))), "vol_u8.nii.gz")
# scl_slope/inter: stored 0..., read as 2 v + 1
img = nib.Nifti1Image(v.astype(np.int16), np.diag(sp + (1.0,)))
img.header.set_slope_inter(2.0, 1.0)
nib.save(img, "vol_scaled.nii")

nrrd.write("vol_gzip.nrrd", v.astype(np.uint16), {"spacings": list(sp), "encoding": "gzip"}, index_order="F")
nrrd.write("vol_raw.nrrd", v.astype(np.float32), {"spacings": list(sp), "encoding": "raw", "endian": "big"}, index_order="F")
nrrd.write("vol_detached.nhdr", v.astype(np.int16), {"spacings": list(sp), "encoding": "raw"}, detached_header=True, index_order="F")

# NumPy: shape (nz, ny, nx); C order is x fastest; also a Fortran-order copy.
np.save("vol.npy", np.ascontiguousarray(v.transpose(2, 1, 0).astype(np.float64)))
np.save("vol_fortran.npy", np.asfortranarray(v.transpose(2, 1, 0).astype(np.float32)))

# MetaImage, written by hand.
data = v.transpose(2, 1, 0).astype("<u2").tobytes()
with open("vol.raw", "wb") as f:
    f.write(data)
with open("vol.mhd", "w") as f:
    f.write("ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n")
    f.write(f"DimSize = {nx} {ny} {nz}\nElementSpacing = {sp[0]} {sp[1]} {sp[2]}\n")
    f.write("ElementType = MET_USHORT\nElementDataFile = vol.raw\n")
