//! f32 with approximate transcendentals.

use super::Num;

/// f32 with `micromath`'s approximate `exp` and `sqrt` (called by path,
/// not through an extension trait): an explicit, opt-in speed-for-accuracy
/// choice. Every other operation is plain f32, so it is as deterministic as
/// [`f32`] and bit-identical across targets.
#[derive(Clone, Copy, PartialEq, PartialOrd, Default, Debug)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Fast32(pub f32);

impl Num for Fast32 {
    const ZERO: Self = Fast32(0.0);
    const ONE: Self = Fast32(1.0);
    const NAME: &'static str = "f32-micromath";
    const UNORM_IS_F32: bool = true;
    const FLOAT: bool = true;

    #[inline(always)]
    fn from_f64(x: f64, sat: &mut u32) -> Self {
        Fast32(f32::from_f64(x, sat))
    }
    #[inline(always)]
    fn from_f32(x: f32, sat: &mut u32) -> Self {
        Fast32(<f32 as Num>::from_f32(x, sat))
    }
    #[inline(always)]
    fn from_unit(x: f32) -> Self {
        Fast32(x)
    }
    #[inline(always)]
    fn to_f32(self) -> f32 {
        self.0
    }
    #[inline(always)]
    fn add(self, o: Self, sat: &mut u32) -> Self {
        Fast32(self.0.add(o.0, sat))
    }
    #[inline(always)]
    fn sub(self, o: Self, sat: &mut u32) -> Self {
        Fast32(self.0.sub(o.0, sat))
    }
    #[inline(always)]
    fn mul(self, o: Self, sat: &mut u32) -> Self {
        Fast32(self.0.mul(o.0, sat))
    }
    #[inline(always)]
    fn div(self, o: Self, sat: &mut u32) -> Self {
        Fast32(self.0.div(o.0, sat))
    }
    #[inline(always)]
    fn exp_neg(self) -> Self {
        if self.0 > 0.0 {
            Fast32(micromath::F32(-self.0).exp().0)
        } else {
            Fast32(1.0)
        }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        if self.0 > 0.0 {
            Fast32(micromath::F32(self.0).sqrt().0)
        } else {
            Fast32(0.0)
        }
    }
    #[inline(always)]
    fn table_pos(self, last: usize) -> (usize, Self) {
        let (i, f) = self.0.table_pos(last);
        (i, Fast32(f))
    }
    #[inline(always)]
    fn from_unorm8(v: u8) -> Self {
        Fast32(f32::from_unorm8(v))
    }
    #[inline(always)]
    fn from_unorm16(v: u16) -> Self {
        Fast32(f32::from_unorm16(v))
    }
}
