//! Buffer lengths.

/// The length of each buffer a render needs, in elements of the numeric
/// type, and how the work buffer is split.
#[derive(Clone, Copy, PartialEq, Eq, Debug, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Memory {
    /// Transfer-function table.
    pub lut: usize,
    /// Footprint tables (1D at sheet resolution, or the 2D footprint of
    /// [`crate::Method::Standard`]).
    pub footprint: usize,
    /// Pre-integrated segment table.
    pub segments: usize,
    /// Per-pixel accumulators of a tile (colour and transmittance).
    pub accum: usize,
    /// Density sheets (a ring of three when shading needs z-gradients).
    pub sheets: usize,
    /// Classified (premultiplied colour and opacity) sheet, for
    /// [`crate::Classify::Sheet`].
    pub classified: usize,
    /// Gradient sheet (three components), for shading with
    /// [`crate::Classify::Pixel`].
    pub gradients: usize,
    /// Separable-pass scratch (z-combined slice and the first pass; for
    /// wavelets the per-level planes of the 2D synthesis). None where the
    /// slices combine straight into the sheet (one sample per voxel, an
    /// interpolating kernel).
    pub scratch: usize,
    /// [`crate::Method::Standard`]'s view-aligned sheet of optical depth and colour.
    pub view_sheet: usize,
    /// [`crate::Method::Wavelet`]'s per-level footprint tables.
    pub pyramid: usize,
}

impl Memory {
    /// Length of the shared tables buffer.
    pub fn tables(&self) -> usize {
        sum(&[self.lut, self.footprint, self.segments, self.pyramid])
    }
    /// Length of one tile's work buffer.
    pub fn work(&self) -> usize {
        sum(&[
            self.accum,
            self.sheets,
            self.classified,
            self.gradients,
            self.scratch,
            self.view_sheet,
        ])
    }
    /// Whether both buffers, and the two together, have lengths that fit
    /// `usize` (a plan hands out no other).
    pub(crate) fn fits(&self) -> bool {
        self.tables()
            .checked_add(self.work())
            .is_some_and(|n| n < usize::MAX)
    }
}

/// The sum, or `usize::MAX` when it overflows (refused by [`Memory::fits`]).
fn sum(parts: &[usize]) -> usize {
    parts
        .iter()
        .try_fold(0usize, |a, &b| a.checked_add(b))
        .unwrap_or(usize::MAX)
}
