//! The numbers the pipeline computes with.
//!
//! Every stage is generic over [`Num`], implemented for `f32`, `f64` (a host
//! reference; it works on a device too, in soft float) and [`Q16`], a 32-bit
//! fixed-point type. The numeric type is chosen by type parameter, never by a
//! cargo feature, so one build can hold all of them side by side.
//!
//! Arithmetic goes through methods that take a saturation counter: fixed point
//! never wraps around, it clamps to its range and counts the event, and the
//! count ends up in the frame statistics. For the float types the counter is
//! untouched and the methods compile to the plain operation (no fused
//! multiply-add: `a*b + c` is two roundings, on every target, so the bytes are
//! the same on x86-64 and Cortex-M4).

use core::fmt::Debug;

mod fast32;
mod q16;
#[cfg(test)]
mod tests;

pub use fast32::Fast32;
pub use q16::Q16;

/// Arithmetic the renderer needs, with saturation accounting.
///
/// `sat` is incremented once per operation whose exact result did not fit.
pub trait Num: Copy + PartialOrd + Default + Debug + Send + Sync + 'static {
    /// Additive identity.
    const ZERO: Self;
    /// Multiplicative identity.
    const ONE: Self;
    /// Name used in statistics and file names (`f32`, `f64`, `fixed`).
    const NAME: &'static str;
    /// Whether [`Num::from_unorm8`] and [`Num::from_unorm16`] are
    /// [`Num::from_f32`] of the f32 quotient `v as f32 / 255.0` (f32 and
    /// its variants): a volume's f32 density table then also serves
    /// samples read without a window.
    const UNORM_IS_F32: bool = false;
    /// Whether values can be infinite or NaN (the float types; fixed point
    /// saturates instead).
    const FLOAT: bool = false;

    /// Converts with rounding to nearest; out-of-range values saturate (and
    /// are counted), NaN becomes zero (and is counted).
    fn from_f64(x: f64, sat: &mut u32) -> Self;
    /// Converts from `f32`, with the rounding and saturation of
    /// [`Num::from_f64`] (the value is exact in `f64`, so the result is the
    /// same).
    fn from_f32(x: f32, sat: &mut u32) -> Self;
    /// [`Num::from_f32`] of a fraction (an interpolation weight), with a
    /// shorter path for `x` in `[0, 1]`; the same value for every `x`.
    #[inline(always)]
    fn from_fraction(x: f32, sat: &mut u32) -> Self {
        Self::from_f32(x, sat)
    }
    /// [`Num::from_f32`] of a value the caller knows lies in `[0, 1]` —
    /// never NaN, so nothing is tested or counted: a density table's entry
    /// (each checked against the window), or the fraction of a point a
    /// bounds test has placed inside the sheet. (Through
    /// [`Num::from_fraction`]'s shorter path: the same value.)
    #[inline(always)]
    fn from_unit(x: f32) -> Self {
        Self::from_fraction(x, &mut 0)
    }
    /// Converts to `f32` (rounding to nearest for `f64`, exact for [`Q16`]).
    fn to_f32(self) -> f32;
    /// `self + o`.
    fn add(self, o: Self, sat: &mut u32) -> Self;
    /// `self - o`.
    fn sub(self, o: Self, sat: &mut u32) -> Self;
    /// `self * o`.
    fn mul(self, o: Self, sat: &mut u32) -> Self;
    /// `self / o`; division by zero saturates towards the sign of `self`
    /// (zero over zero is zero) and is counted.
    fn div(self, o: Self, sat: &mut u32) -> Self;
    /// `self + a * b`, two roundings.
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self, sat: &mut u32) -> Self {
        self.add(a.mul(b, sat), sat)
    }
    /// `self + (to - self) * t`, each step rounded (and saturated) as
    /// [`Num::sub`] and [`Num::mul_add`].
    #[inline(always)]
    fn lerp(self, to: Self, t: Self, sat: &mut u32) -> Self {
        self.mul_add(to.sub(self, sat), t, sat)
    }
    /// `exp(-self)` for `self >= 0`; negative inputs give 1.
    fn exp_neg(self) -> Self;
    /// Square root; negative inputs give 0.
    fn sqrt(self) -> Self;
    /// A density in `[0, 1]` (clamped; NaN as 0) as a position in a table of
    /// `last + 1` entries: the lower entry's index (`< last`) and the
    /// fraction towards the next one. `last` must be at least 1.
    fn table_pos(self, last: usize) -> (usize, Self);
    /// From a fraction `n / 255` (an 8-bit sample), rounded to nearest.
    fn from_unorm8(v: u8) -> Self;
    /// From a fraction `n / 65535` (a 16-bit sample), rounded to nearest.
    fn from_unorm16(v: u16) -> Self;

    /// The larger of two values.
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        if o > self {
            o
        } else {
            self
        }
    }
    /// The smaller of two values.
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        if o < self {
            o
        } else {
            self
        }
    }
    /// Clamps into `[0, 1]`.
    #[inline(always)]
    fn clamp01(self) -> Self {
        self.max(Self::ZERO).min(Self::ONE)
    }
}

/// Bilinear interpolation of corners `[c00, c10, c01, c11]` (the first
/// index along `fx`): the two rows along `fx`, then between them along
/// `fy`, each a [`Num::lerp`]. Every bilinear lookup of the pipeline goes
/// through here, so all of them round alike.
#[inline(always)]
pub(crate) fn bilerp<N: Num>(c: [N; 4], fx: N, fy: N, sat: &mut u32) -> N {
    let top = c[0].lerp(c[1], fx, sat);
    let bot = c[2].lerp(c[3], fx, sat);
    top.lerp(bot, fy, sat)
}

macro_rules! float_num {
    ($t:ty, $name:literal, $unorm_is_f32:literal, $exp:path, $sqrt:path) => {
        impl Num for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const NAME: &'static str = $name;
            const UNORM_IS_F32: bool = $unorm_is_f32;
            const FLOAT: bool = true;

            #[inline(always)]
            fn from_f64(x: f64, sat: &mut u32) -> Self {
                if x.is_nan() {
                    *sat += 1;
                    return 0.0;
                }
                x as $t
            }
            #[inline(always)]
            fn from_f32(x: f32, sat: &mut u32) -> Self {
                if x.is_nan() {
                    *sat += 1;
                    return 0.0;
                }
                x as $t
            }
            #[inline(always)]
            fn from_unit(x: f32) -> Self {
                x as $t
            }
            #[inline(always)]
            fn to_f32(self) -> f32 {
                self as f32
            }
            #[inline(always)]
            fn add(self, o: Self, _: &mut u32) -> Self {
                self + o
            }
            #[inline(always)]
            fn sub(self, o: Self, _: &mut u32) -> Self {
                self - o
            }
            #[inline(always)]
            fn mul(self, o: Self, _: &mut u32) -> Self {
                self * o
            }
            #[inline(always)]
            fn div(self, o: Self, sat: &mut u32) -> Self {
                if o == 0.0 {
                    *sat += 1;
                    return if self == 0.0 {
                        0.0
                    } else if self > 0.0 {
                        <$t>::MAX
                    } else {
                        <$t>::MIN
                    };
                }
                self / o
            }
            #[inline(always)]
            fn exp_neg(self) -> Self {
                if self > 0.0 {
                    $exp(-self)
                } else {
                    1.0
                }
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                if self > 0.0 {
                    $sqrt(self)
                } else {
                    0.0
                }
            }
            #[inline(always)]
            fn table_pos(self, last: usize) -> (usize, Self) {
                // `!(x > 0)` also catches NaN.
                if !(self > 0.0) {
                    return (0, 0.0);
                }
                if self >= 1.0 {
                    return (last - 1, 1.0);
                }
                let p = self * last as $t;
                // Through i32 (tables are far shorter): one instruction each
                // way on x86-64, where usize takes a dozen (the grey-matter
                // frame's segment lookups: 1.5 %).
                let i = p as i32;
                if i as usize >= last {
                    (last - 1, 1.0)
                } else {
                    (i as usize, p - i as $t)
                }
            }
            #[inline(always)]
            fn from_unorm8(v: u8) -> Self {
                v as $t / 255.0
            }
            #[inline(always)]
            fn from_unorm16(v: u16) -> Self {
                v as $t / 65535.0
            }
        }
    };
}

float_num!(f32, "f32", true, libm::expf, libm::sqrtf);
float_num!(f64, "f64", false, libm::exp, libm::sqrt);
