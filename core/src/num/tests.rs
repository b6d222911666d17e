//! The numeric types against their definitions.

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
                let (a, b, t) = (Q16::from_bits(a), Q16::from_bits(b), Q16::from_bits(t));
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
            let got = Q16::from_bits(a).div(Q16::from_bits(b), &mut sat).to_bits();
            assert_eq!(got, div(a, b), "{a} / {b}");
        }
        if a > 0 {
            assert_eq!(Q16::from_bits(a).sqrt().to_bits(), root(a), "sqrt {a}");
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

/// A weight in `[0, 1]` converts without a test to what `from_f32` gives,
/// in every numeric type (every multiple of 2^-24 there, and the ends).
#[test]
fn from_unit_is_from_f32_in_the_unit_interval() {
    fn same<N: Num>(v: f32) {
        assert_eq!(N::from_unit(v), N::from_f32(v, &mut 0), "{v:e}");
    }
    let unit = (0..=1u32 << 24).map(|k| k as f32 / (1u32 << 24) as f32);
    for v in unit.chain([-0.0, 1.0f32.next_down(), f32::MIN_POSITIVE]) {
        same::<f32>(v);
        same::<f64>(v);
        same::<Q16>(v);
        same::<Fast32>(v);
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
