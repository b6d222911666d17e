//! A copy of a volume's samples stored across x — y fastest, then z, x
//! slowest — for the views whose sheets lie across x.
//!
//! A sheet across x is a y–z slice: x fastest, every sample of one of its
//! lines lies `nx` samples from the next, on a cache line of its own, and
//! a reconstruction of such a plane spends most of its time waiting for
//! memory. In the copy those lines run along memory. The core reads the
//! copy through [`hisplat_core::Volume::reordered`]: the same positions
//! hold the same densities, so every image stays the same.

use rayon::prelude::*;

use crate::budget;
use crate::files::{Data, Store};

/// The storage order of the copy, fastest axis first (as
/// [`hisplat_core::Volume::reordered`] takes it).
pub const ACROSS_X: [usize; 3] = [1, 2, 0];

/// `data` (x fastest, `dims` samples) stored across x, or `None` when the
/// copy would not fit in the memory budget beside the volume, or when the
/// samples are mapped from their file: such a volume may be larger than
/// memory, and the renderer's own memory stays small (on the 69 M-voxel
/// head, mapped, the copy did not pay either: 1.0×).
pub fn across_x(data: &Data, dims: [usize; 3]) -> Option<Data> {
    if data.is_mapped() {
        return None;
    }
    let fits = |n: usize, size: usize| {
        let need = budget::bytes(n, size).and_then(|b| b.checked_mul(2));
        budget::check("a copy of the volume", need).is_ok()
    };
    Some(match data {
        Data::U8(s) if fits(s.len(), 1) => Data::U8(Store::Owned(transpose(s, dims))),
        Data::U16(s) if fits(s.len(), 2) => Data::U16(Store::Owned(transpose(s, dims))),
        Data::F32(s) if fits(s.len(), 4) => Data::F32(Store::Owned(transpose(s, dims))),
        _ => return None,
    })
}

/// Sample `(x, y, z)` of `src` (at `x + nx (y + ny z)`) moved to `y + ny (z
/// + nz x)`.
fn transpose<T: Copy + Default + Send + Sync>(src: &[T], [nx, ny, nz]: [usize; 3]) -> Vec<T> {
    let slice = ny * nz;
    let mut out = vec![T::default(); src.len()];
    if slice == 0 {
        return out;
    }
    // A block of x slices at a time (one task each): every row of the
    // source gives the block its stretch of x, read once along memory, and
    // each slice of the block is written along memory too.
    const BLOCK: usize = 64;
    out.par_chunks_mut(BLOCK * slice)
        .enumerate()
        .for_each(|(b, dst)| {
            let x0 = b * BLOCK;
            let n = dst.len() / slice;
            for zy in 0..slice {
                let row = &src[zy * nx + x0..][..n];
                for (k, &v) in row.iter().enumerate() {
                    dst[k * slice + zy] = v;
                }
            }
        });
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_in_memory_are_copied_and_mapped_ones_not() {
        let dims = [5, 3, 2];
        let bytes: Vec<u8> = (0..30).collect();
        let Some(Data::U8(copy)) = across_x(&Data::U8(Store::Owned(bytes.clone())), dims) else {
            panic!("no copy of samples in memory");
        };
        assert_eq!(*copy, transpose(&bytes, dims));
        let path = std::env::temp_dir().join(format!("reorder-{}.raw", std::process::id()));
        std::fs::write(&path, &bytes).unwrap();
        let mapped = Store::<u8>::map(&path, 0, 30).unwrap().unwrap();
        assert!(across_x(&Data::U8(mapped), dims).is_none());
        std::fs::remove_file(&path).ok();
    }

    #[test]
    fn every_sample_moves_to_its_place_across_x() {
        // Dimensions that end a block anywhere, and a single slice.
        for dims in [[3, 4, 5], [70, 3, 2], [130, 1, 1], [1, 6, 7]] {
            let [nx, ny, nz] = dims;
            let src: Vec<u32> = (0..(nx * ny * nz) as u32).collect();
            let out = transpose(&src, dims);
            for (x, y, z) in
                (0..nx).flat_map(|x| (0..ny).flat_map(move |y| (0..nz).map(move |z| (x, y, z))))
            {
                assert_eq!(
                    out[y + ny * (z + nz * x)],
                    src[x + nx * (y + ny * z)],
                    "{dims:?} {x} {y} {z}"
                );
            }
        }
    }
}
