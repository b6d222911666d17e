//! Q15.16 fixed point.

use super::Num;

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
