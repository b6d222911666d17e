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
    ($t:ty, $name:literal, $exp:path, $sqrt:path) => {
        impl Num for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const NAME: &'static str = $name;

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
                let i = p as usize;
                if i >= last {
                    (last - 1, 1.0)
                } else {
                    (i, p - i as $t)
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

float_num!(f32, "f32", libm::expf, libm::sqrtf);
float_num!(f64, "f64", libm::exp, libm::sqrt);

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

    #[inline(always)]
    fn from_f64(x: f64, sat: &mut u32) -> Self {
        Fast32(f32::from_f64(x, sat))
    }
    #[inline(always)]
    fn from_f32(x: f32, sat: &mut u32) -> Self {
        Fast32(<f32 as Num>::from_f32(x, sat))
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

/// Signed fixed point, format Q15.16: an `i32` holding `value * 65536`.
///
/// Range `[-32768, 32768 - 2^-16]`, resolution `2^-16 ≈ 1.5e-5` (1/256 of an
/// 8-bit grey level). Densities live in `[0, 1]`, kernel weights in
/// `[-0.1, 1]` (Catmull-Rom's lobes), wavelet coefficients and optical
/// depths stay far below the range: the headroom above 1 is 15 bits.
///
/// Rounding, for every conversion and product: to nearest, ties towards
/// +infinity (`(x + 2^15) >> 16` on the exact 64-bit product). Quotients
/// round to nearest the same way. Results outside the range saturate to the
/// nearest end and are counted.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default, Debug, Hash)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Q16(i32);

impl Q16 {
    /// Number of fractional bits.
    pub const FRAC_BITS: u32 = 16;
    /// Smallest value.
    pub const MIN: Q16 = Q16(i32::MIN);
    /// Largest value.
    pub const MAX: Q16 = Q16(i32::MAX);

    /// From the raw two's-complement representation (`value * 65536`).
    pub const fn from_bits(bits: i32) -> Self {
        Q16(bits)
    }
    /// The raw representation.
    pub const fn to_bits(self) -> i32 {
        self.0
    }

    #[inline(always)]
    fn saturate(x: i64, sat: &mut u32) -> Self {
        // One comparison of the high word with the low word's sign on a
        // 32-bit core, instead of two 64-bit range tests.
        let r = x as i32;
        if r as i64 == x {
            Q16(r)
        } else {
            *sat += 1;
            if x < 0 {
                Q16::MIN
            } else {
                Q16::MAX
            }
        }
    }
}

const Q_ONE: i64 = 1 << 16;
const Q_HALF: i64 = 1 << 15;

impl Num for Q16 {
    const ZERO: Self = Q16(0);
    const ONE: Self = Q16(1 << 16);
    const NAME: &'static str = "fixed";

    fn from_f64(x: f64, sat: &mut u32) -> Self {
        if x.is_nan() {
            *sat += 1;
            return Q16(0);
        }
        let scaled = libm::floor(x * Q_ONE as f64 + 0.5);
        if scaled > i32::MAX as f64 {
            *sat += 1;
            Q16::MAX
        } else if scaled < i32::MIN as f64 {
            *sat += 1;
            Q16::MIN
        } else {
            Q16(scaled as i32)
        }
    }
    #[inline(always)]
    fn from_f32(x: f32, sat: &mut u32) -> Self {
        // Single precision only (a Cortex-M4F has no double-precision FPU),
        // with the rounding of from_f64: v = x * 2^16 is exact; below 2^22,
        // v + 1/2 is exact too, and from 2^22 on v's ulp is at least 1/2, so
        // floor(v + 1/2) needs no wider arithmetic (at 2^23 v is integral).
        if x.is_nan() {
            *sat += 1;
            return Q16(0);
        }
        let v = x * Q_ONE as f32;
        let r = if libm::fabsf(v) >= 8_388_608.0 {
            v
        } else {
            // floor(v + 1/2) by the FPU's conversion (truncation, exact
            // below 2^24) and one correction for negative fractions — what
            // libm's floorf returns, without its bit manipulation.
            let h = v + 0.5;
            let t = h as i32 as f32;
            if t > h {
                t - 1.0
            } else {
                t
            }
        };
        if r >= 2_147_483_648.0 {
            *sat += 1;
            Q16::MAX
        } else if r < -2_147_483_648.0 {
            *sat += 1;
            Q16::MIN
        } else {
            Q16(r as i32)
        }
    }
    #[inline(always)]
    fn from_fraction(x: f32, sat: &mut u32) -> Self {
        if (0.0..=1.0).contains(&x) {
            // The same h = x * 2^16 + 1/2 as from_f32 computes; h is not
            // negative, so the FPU's truncation is from_f32's floor, and
            // below 2^17 nothing can saturate.
            Q16((x * Q_ONE as f32 + 0.5) as i32)
        } else {
            Self::from_f32(x, sat)
        }
    }
    #[inline(always)]
    fn to_f32(self) -> f32 {
        self.0 as f32 / Q_ONE as f32
    }
    #[inline(always)]
    fn add(self, o: Self, sat: &mut u32) -> Self {
        match self.0.checked_add(o.0) {
            Some(v) => Q16(v),
            None => Self::saturate(self.0 as i64 + o.0 as i64, sat),
        }
    }
    #[inline(always)]
    fn sub(self, o: Self, sat: &mut u32) -> Self {
        match self.0.checked_sub(o.0) {
            Some(v) => Q16(v),
            None => Self::saturate(self.0 as i64 - o.0 as i64, sat),
        }
    }
    #[inline(always)]
    fn mul(self, o: Self, sat: &mut u32) -> Self {
        let p = self.0 as i64 * o.0 as i64;
        Self::saturate((p + Q_HALF) >> 16, sat)
    }
    #[inline(always)]
    fn lerp(self, to: Self, t: Self, sat: &mut u32) -> Self {
        // For t in [0, 1] and a difference that fits, the product lies
        // between 0 and the difference and the sum between the ends: no step
        // can saturate, so one product without range tests gives the
        // definition's integer.
        if let Some(d) = to.0.checked_sub(self.0) {
            if t.0 as u32 <= 1 << 16 {
                let p = ((d as i64 * t.0 as i64 + Q_HALF) >> 16) as i32;
                return Q16(self.0.wrapping_add(p));
            }
        }
        self.mul_add(to.sub(self, sat), t, sat)
    }
    fn div(self, o: Self, sat: &mut u32) -> Self {
        if o.0 == 0 {
            if self.0 == 0 {
                return Q16(0);
            }
            *sat += 1;
            return if self.0 > 0 { Q16::MAX } else { Q16::MIN };
        }
        // Round to nearest: add half the divisor's magnitude before dividing
        // magnitudes, then restore the sign.
        let (a, d) = (self.0.unsigned_abs(), o.0.unsigned_abs());
        // Magnitudes below one whose rounded numerator fits 32 bits take
        // the hardware's 32-bit division (a 32-bit core has no 64-bit one);
        // the quotient is the same integer either way.
        let q = match (a < 1 << 16)
            .then(|| (a << 16).checked_add(d / 2))
            .flatten()
        {
            Some(n) => (n / d) as i64,
            None => (((a as u64) << 16) + (d / 2) as u64) as i64 / d as i64,
        };
        let q = if (self.0 < 0) != (o.0 < 0) { -q } else { q };
        Self::saturate(q, sat)
    }
    fn exp_neg(self) -> Self {
        if self.0 <= 0 {
            return Q16::ONE;
        }
        if self.0 >= 12 << 16 {
            // exp(-12) < 2^-17: rounds to zero (and keeps the product below
            // in range).
            return Q16(0);
        }
        // exp(-x) = 2^-(x log2 e) = 2^-n * 2^-f with n integer, f in [0,1).
        // x*log2(e) in Q32 (exact enough: log2 e in Q32 has 32 bits).
        const LOG2E_Q32: i64 = 6_196_328_019; // round(log2(e) * 2^32)
        let y = (self.0 as i64 * LOG2E_Q32) >> 16; // Q32
        let n = y >> 32; // at most 17
        let f = y & 0xFFFF_FFFF; // Q32 in [0, 1)
                                 // 2^-f = e^(-t), t = f ln 2 in [0, 0.694). Taylor to t^9 (error
                                 // below 2e-9), evaluated by Horner in Q30.
        const LN2_Q32: i64 = 2_977_044_472; // round(ln 2 * 2^32)
        let t = ((f >> 2) * LN2_Q32) >> 32; // Q30
        const INV_FACT_Q30: [i64; 10] = [
            1_073_741_824,
            1_073_741_824,
            536_870_912,
            178_956_971,
            44_739_243,
            8_947_849,
            1_491_308,
            213_044,
            26_631,
            2_959,
        ];
        let mut acc = INV_FACT_Q30[9];
        for c in INV_FACT_Q30[..9].iter().rev() {
            // acc = c - t*acc  (alternating signs of e^-t)
            acc = c - ((t * acc) >> 30);
        }
        // acc is e^-t in Q30; to Q16 with the integer shift, rounded.
        let shift = 14 + n as u32;
        let r = (acc + (1i64 << (shift - 1))) >> shift;
        Q16(r as i32)
    }
    fn sqrt(self) -> Self {
        if self.0 <= 0 {
            return Q16(0);
        }
        // sqrt(v / 2^16) * 2^16 = sqrt(v * 2^16): integer square root,
        // rounded to nearest.
        let n = (self.0 as u64) << 16;
        // A single-precision estimate of sqrt(v) * 2^8 (good to a few units,
        // from conversions a single-precision FPU has), then exact integer
        // correction: the result does not depend on the estimate. The root
        // is below 2^24, so its squares are single 32 × 32-bit products.
        let sq = |r: u32| r as u64 * r as u64;
        let mut r = ((libm::sqrtf(self.0 as f32) * 256.0) as u32).min(1 << 24);
        while sq(r) > n {
            r -= 1;
        }
        while sq(r + 1) <= n {
            r += 1;
        }
        // Round: pick r+1 if n - r^2 > r (i.e. n > (r + 1/2)^2 - 1/4).
        if n - sq(r) > r as u64 {
            r += 1;
        }
        Q16(r as i32)
    }
    #[inline(always)]
    fn table_pos(self, last: usize) -> (usize, Self) {
        if self.0 <= 0 {
            return (0, Q16(0));
        }
        if self.0 >= 1 << 16 {
            return (last - 1, Q16::ONE);
        }
        if last < 1 << 16 {
            // A fraction below one times a short table fits 32 bits (and
            // stays below `last`).
            let p = self.0 as u32 * last as u32;
            return ((p >> 16) as usize, Q16((p & 0xFFFF) as i32));
        }
        let p = self.0 as u64 * last as u64;
        let i = (p >> 16) as usize;
        if i >= last {
            (last - 1, Q16::ONE)
        } else {
            (i, Q16((p & 0xFFFF) as i32))
        }
    }
    // 32-bit division (a single instruction on Cortex-M4; no 64-bit libcall).
    #[inline(always)]
    fn from_unorm8(v: u8) -> Self {
        Q16(((v as u32 * (1 << 16) + 127) / 255) as i32)
    }
    #[inline(always)]
    fn from_unorm16(v: u16) -> Self {
        Q16(((v as u32 * (1 << 16) + 32767) / 65535) as i32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(x: f64) -> Q16 {
        Q16::from_f64(x, &mut 0)
    }

    #[test]
    fn q16_rounds_to_nearest_and_saturates() {
        let mut sat = 0;
        assert_eq!(Q16::from_f64(1.0, &mut sat).to_bits(), 65536);
        assert_eq!(Q16::from_f64(0.5 / 65536.0, &mut sat).to_bits(), 1);
        assert_eq!(Q16::from_f64(-0.5 / 65536.0, &mut sat).to_bits(), 0);
        assert_eq!(sat, 0);
        assert_eq!(Q16::from_f64(1e9, &mut sat), Q16::MAX);
        assert_eq!(Q16::from_f64(-1e9, &mut sat), Q16::MIN);
        assert_eq!(Q16::from_f64(f64::NAN, &mut sat), Q16::ZERO);
        assert_eq!(sat, 3);
        assert_eq!(Q16::MAX.add(Q16::ONE, &mut sat), Q16::MAX);
        assert_eq!(Q16::MIN.sub(Q16::ONE, &mut sat), Q16::MIN);
        assert_eq!(q(30000.0).mul(q(2.0), &mut sat), Q16::MAX);
        assert_eq!(Q16::ONE.div(Q16::ZERO, &mut sat), Q16::MAX);
        assert_eq!(sat, 7);
    }

    #[test]
    fn q16_arithmetic_matches_float_to_an_ulp() {
        let mut sat = 0;
        for &(a, b) in &[(0.3, 0.7), (-1.25, 3.5), (0.001, -0.002), (100.0, 0.01)] {
            let (qa, qb) = (q(a), q(b));
            // Exact results of the quantised inputs, rounded once.
            // (in raw units: to_f32 would round large values itself).
            let one = 65536.0;
            let (a, b) = (qa.to_bits() as f64 / one, qb.to_bits() as f64 / one);
            let m = qa.mul(qb, &mut sat).to_bits() as f64;
            assert!((m - a * b * one).abs() <= 0.5, "{a}*{b}");
            let d = qa.div(qb, &mut sat).to_bits() as f64;
            assert!((d - a / b * one).abs() <= 0.5, "{a}/{b}");
        }
        assert_eq!(sat, 0);
    }

    /// Raw values over the whole range: every power of two and its
    /// neighbours, both signs, the ends, and a deterministic spread in
    /// between.
    fn raw_samples() -> [i32; 20_190] {
        let edges = (0..31).flat_map(|b| {
            let p = 1i32 << b;
            [p - 1, p, p + 1, -p, -p - 1, -p + 1]
        });
        let spread = crate::testing::xorshift(0x1234_5678)
            .take(20_000)
            .map(|x| (x as i32) >> (x % 24));
        let mut all = [0i32; 20_190];
        let values = edges
            .chain([0, i32::MAX, i32::MIN, i32::MIN + 1])
            .chain(spread);
        for (o, v) in all.iter_mut().zip(values) {
            *o = v;
        }
        all
    }

    #[test]
    fn q16_lerp_is_its_definition() {
        let all = raw_samples();
        let ts = [
            0,
            1,
            1 << 15,
            65_535,
            65_536,
            65_537,
            -1,
            i32::MAX,
            i32::MIN,
        ];
        for (i, &a) in all.iter().enumerate() {
            for &b in all.iter().skip(i % 89).step_by(89) {
                for t in ts.into_iter().chain([all[(i * 7) % all.len()]]) {
                    let (mut s1, mut s2) = (0, 0);
                    let (a, b, t) = (Q16(a), Q16(b), Q16(t));
                    let got = a.lerp(b, t, &mut s1);
                    let want = a.mul_add(b.sub(a, &mut s2), t, &mut s2);
                    assert_eq!((got, s1), (want, s2), "{a:?} {b:?} {t:?}");
                }
            }
        }
    }

    #[test]
    fn q16_division_and_root_are_exactly_rounded() {
        // The definitions in 64-bit arithmetic: the 32-bit shortcuts must
        // give the same integers everywhere.
        let div = |a: i32, b: i32| {
            let n = (a as i64).abs() << 16;
            let d = (b as i64).abs();
            let q = (n + d / 2) / d;
            let q = if (a < 0) != (b < 0) { -q } else { q };
            q.clamp(i32::MIN as i64, i32::MAX as i64) as i32
        };
        let root = |v: i32| {
            let n = (v as u64) << 16;
            // The largest r with r^2 <= n, by bisection.
            let (mut lo, mut hi) = (0u64, 1u64 << 24);
            while hi - lo > 1 {
                let mid = (lo + hi) / 2;
                if mid * mid <= n {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            (lo + (n - lo * lo > lo) as u64) as i32
        };
        let mut sat = 0;
        let all = raw_samples();
        for (i, &a) in all.iter().enumerate() {
            for &b in all.iter().skip(i % 97).step_by(97).filter(|&&b| b != 0) {
                let got = Q16(a).div(Q16(b), &mut sat).to_bits();
                assert_eq!(got, div(a, b), "{a} / {b}");
            }
            if a > 0 {
                assert_eq!(Q16(a).sqrt().to_bits(), root(a), "sqrt {a}");
            }
        }
    }

    #[test]
    fn q16_exp_and_sqrt_are_accurate() {
        for i in 0..2000 {
            let x = i as f64 * 0.01;
            let e = q(x).exp_neg().to_f32() as f64;
            assert!(
                (e - libm::exp(-x)).abs() <= 1.5 / 65536.0,
                "exp(-{x}) = {e}"
            );
            let s = q(x).sqrt().to_f32() as f64;
            assert!((s - libm::sqrt(q(x).to_f32() as f64)).abs() <= 0.5 / 65536.0);
        }
        assert_eq!(q(-3.0).exp_neg(), Q16::ONE);
        assert_eq!(Q16::MAX.exp_neg(), Q16::ZERO);
        assert_eq!(Q16::MAX.sqrt().to_bits(), 11_863_283); // floor(sqrt(2^31-1) * 256 + 0.5)
    }

    #[test]
    fn table_pos_clamps_and_splits() {
        assert_eq!(0.5f32.table_pos(4), (2, 0.0));
        assert_eq!(f32::NAN.table_pos(4), (0, 0.0));
        assert_eq!(2.0f32.table_pos(4), (3, 1.0));
        assert_eq!(q(0.5).table_pos(4), (2, Q16::ZERO));
        assert_eq!(q(1.0).table_pos(4), (3, Q16::ONE));
        assert_eq!(q(0.375).table_pos(2), (0, q(0.75)));
    }

    #[test]
    fn from_f32_rounds_like_from_f64() {
        let mut x = 1.0e-9f32;
        while x < 4.0e4 {
            for v in [x, -x, x * 1.000_001, x + 0.5 / 65536.0] {
                let (a, b) = (Q16::from_f32(v, &mut 0), Q16::from_f64(v as f64, &mut 0));
                assert_eq!(a, b, "{v}");
            }
            x *= 1.37;
        }
        // Ties and near-ties in raw units, both signs, up to 2^23.
        for k in (-(1i32 << 23)..1 << 23).step_by(997) {
            for f in [0.0f32, 0.25, 0.5, 0.75] {
                let v = (k as f32 + f) / 65536.0;
                let (a, b) = (Q16::from_f32(v, &mut 0), Q16::from_f64(v as f64, &mut 0));
                assert_eq!(a, b, "{v}");
            }
        }
        assert_eq!(Q16::from_f32(1e30, &mut 0), Q16::MAX);
        assert_eq!(Q16::from_f32(-1e30, &mut 0), Q16::MIN);
        assert_eq!(Q16::from_f32(-32768.0, &mut 0), Q16::MIN);
    }

    #[test]
    fn from_fraction_is_from_f32() {
        // Every f32 in [0, 1] that is a multiple of 2^-26 (ties and
        // near-ties of the 2^-16 grid included), then a spread of bit
        // patterns over the whole line (NaN, infinities, subnormals).
        let unit = (0..=1u32 << 26).map(|k| k as f32 / (1u32 << 26) as f32);
        let spread = crate::testing::xorshift(0x2545_F491)
            .take(200_000)
            .map(f32::from_bits);
        let edges = [
            -0.0f32,
            1.0,
            1.0 + f32::EPSILON,
            -f32::MIN_POSITIVE,
            f32::NAN,
        ];
        for v in unit.chain(spread).chain(edges) {
            let (mut s1, mut s2) = (0, 0);
            let (a, b) = (Q16::from_fraction(v, &mut s1), Q16::from_f32(v, &mut s2));
            assert_eq!((a, s1), (b, s2), "{v:e}");
        }
    }

    #[test]
    fn fast32_is_f32_but_for_its_approximations() {
        let (a, b) = (Fast32(0.3), Fast32(0.7));
        assert_eq!(a.mul_add(a, b, &mut 0).0, 0.3f32 + 0.3 * 0.7);
        for x in [0.1f32, 1.0, 3.0] {
            let e = Fast32(x).exp_neg().0 as f64;
            assert!(
                (e - libm::exp(-x as f64)).abs() < 0.01 * libm::exp(-x as f64) + 1e-3,
                "exp(-{x}) = {e}"
            );
            let s = Fast32(x).sqrt().0 as f64;
            assert!(
                (s - libm::sqrt(x as f64)).abs() < 0.07 * libm::sqrt(x as f64),
                "sqrt({x}) = {s}"
            );
        }
    }

    #[test]
    fn unorm_conversions_are_exact_at_the_ends() {
        assert_eq!(Q16::from_unorm8(255), Q16::ONE);
        assert_eq!(Q16::from_unorm16(65535), Q16::ONE);
        assert_eq!(f32::from_unorm8(0), 0.0);
        assert_eq!(f32::from_unorm8(255), 1.0);
    }
}
