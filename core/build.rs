//! Computes the filters of the semi-orthogonal cardinal B-spline wavelets
//! (thesis §3.4.2) for m = 2, 3, 4 and writes them as constants:
//!
//! - refinement `p_i = C(m, i) / 2^(m-1)` (eq 3.31) and wavelet
//!   `q_i = (-1)^i / 2^(m-1) Σ_j C(m, j) N_2m(i - j + 1)` (eq 3.32), the
//!   synthesis `f_j = Σ_l p_(j-2l) c_l + q_(j-2l) d_l`;
//! - the infinite dual analysis filters `a`, `b` (`c_l = Σ_k a_k f_(2l+k)`,
//!   `d_l = Σ_k b_k f_(2l+k)`), truncated where they fall below 2e-16 (past the
//!   rounding floor of the computation, below an ulp of unit signals).
//!
//! The duals come from the polyphase form: with blocks `F_n = (f_2n,
//! f_2n+1)` synthesis is the block convolution `F_n = Σ_l H_(n-l) (c_l,
//! d_l)`, `H_t = [[p_2t, q_2t], [p_2t+1, q_2t+1]]`, so the analysis blocks
//! `A_s = [[a_2s, a_2s+1], [b_2s, b_2s+1]]` (`(c_l, d_l) = Σ_s A_s F_(l+s)`)
//! have `Σ_s A_s e^(iωs) = Ĥ(ω)^-1`. They are the inverse DFT of that
//! inverse over 4096 frequencies; the taps decay geometrically, so the
//! periodisation error is far below f64 rounding. Folding them modulo `N`
//! gives the exact analysis of a signal of period `N`, for every `N`.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::{env, fs, path::PathBuf};

fn binomial(n: u64, k: u64) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// The cardinal B-spline of order `n` (support `[0, n]`) at `x`.
fn cardinal(n: u32, x: f64) -> f64 {
    if n == 1 {
        return if (0.0..1.0).contains(&x) { 1.0 } else { 0.0 };
    }
    let k = (n - 1) as f64;
    x / k * cardinal(n - 1, x) + (n as f64 - x) / k * cardinal(n - 1, x - 1.0)
}

#[derive(Clone, Copy)]
struct C(f64, f64);
impl C {
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn sub(self, o: C) -> C {
        C(self.0 - o.0, self.1 - o.1)
    }
    fn add(self, o: C) -> C {
        C(self.0 + o.0, self.1 + o.1)
    }
    fn div(self, o: C) -> C {
        let d = o.0 * o.0 + o.1 * o.1;
        C(
            (self.0 * o.0 + self.1 * o.1) / d,
            (self.1 * o.0 - self.0 * o.1) / d,
        )
    }
    fn expi(t: f64) -> C {
        C(libm::cos(t), libm::sin(t))
    }
}

fn filters(m: u32) -> (Vec<f64>, Vec<f64>, i64, Vec<f64>, Vec<f64>) {
    let scale = 1.0 / (1u64 << (m - 1)) as f64;
    let p: Vec<f64> = (0..=m)
        .map(|i| binomial(m as u64, i as u64) * scale)
        .collect();
    let q: Vec<f64> = (0..=3 * m - 2)
        .map(|i| {
            let s: f64 = (0..=m)
                .map(|j| binomial(m as u64, j as u64) * cardinal(2 * m, i as f64 - j as f64 + 1.0))
                .sum();
            if i % 2 == 0 {
                s * scale
            } else {
                -s * scale
            }
        })
        .collect();
    let tap = |f: &[f64], i: i64| {
        if i >= 0 && (i as usize) < f.len() {
            f[i as usize]
        } else {
            0.0
        }
    };
    let blocks = 4096usize;
    let reach = 160i64; // blocks s in [-reach, reach]
    let mut a = vec![0.0; (4 * reach + 2) as usize];
    let mut b = vec![0.0; (4 * reach + 2) as usize];
    // Ĥ(ω)^-1 at every frequency.
    let inv: Vec<[C; 4]> = (0..blocks)
        .map(|j| {
            let w = 2.0 * PI * j as f64 / blocks as f64;
            let mut h = [C(0.0, 0.0); 4];
            for t in 0..=(3 * m as i64) / 2 + 1 {
                let e = C::expi(-w * t as f64);
                let entries = [
                    tap(&p, 2 * t),
                    tap(&q, 2 * t),
                    tap(&p, 2 * t + 1),
                    tap(&q, 2 * t + 1),
                ];
                for (k, v) in entries.into_iter().enumerate() {
                    h[k] = h[k].add(C(e.0 * v, e.1 * v));
                }
            }
            let det = h[0].mul(h[3]).sub(h[1].mul(h[2]));
            [
                h[3].div(det),
                C(0.0, 0.0).sub(h[1]).div(det),
                C(0.0, 0.0).sub(h[2]).div(det),
                h[0].div(det),
            ]
        })
        .collect();
    for s in -reach..=reach {
        let mut acc = [C(0.0, 0.0); 4];
        for (j, v) in inv.iter().enumerate() {
            // A_s = (1/K) Σ_j Â(ω_j) e^(-iω_j s); the phase j·s is reduced
            // modulo K in integers so its rounding stays at one ulp of 2π.
            let phase = (j as i64 * s).rem_euclid(blocks as i64);
            let e = C::expi(-2.0 * PI * phase as f64 / blocks as f64);
            for k in 0..4 {
                acc[k] = acc[k].add(v[k].mul(e));
            }
        }
        let i = (2 * (s + reach)) as usize;
        a[i] = acc[0].0 / blocks as f64;
        a[i + 1] = acc[1].0 / blocks as f64;
        b[i] = acc[2].0 / blocks as f64;
        b[i + 1] = acc[3].0 / blocks as f64;
    }
    // Trim the negligible ends (both filters share one index range).
    // Below ~1e-17 the values are the DFT's rounding, not the filter.
    let keep = |v: f64| libm::fabs(v) > 2e-16;
    let first = (0..a.len()).find(|&i| keep(a[i]) || keep(b[i])).unwrap();
    let last = (0..a.len())
        .rev()
        .find(|&i| keep(a[i]) || keep(b[i]))
        .unwrap();
    let origin = -2 * reach + first as i64;
    (
        p,
        q,
        origin,
        a[first..=last].to_vec(),
        b[first..=last].to_vec(),
    )
}

fn array(name: &str, v: &[f64]) -> String {
    let mut s = format!("pub(crate) const {name}: [f64; {}] = [", v.len());
    for x in v {
        write!(s, "{x:e}, ").unwrap();
    }
    s + "];\n"
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let mut out = String::from("// Generated by core/build.rs: B-spline wavelet filters.\n");
    for m in 2..=4 {
        let (p, q, origin, a, b) = filters(m);
        out += &array(&format!("P{m}"), &p);
        out += &array(&format!("Q{m}"), &q);
        out += &array(&format!("A{m}"), &a);
        out += &array(&format!("B{m}"), &b);
        out += &format!("pub(crate) const AB{m}_FIRST: i64 = {origin};\n");
    }
    let path = PathBuf::from(env::var("OUT_DIR").unwrap()).join("bspline.rs");
    fs::write(path, out).unwrap();
}
