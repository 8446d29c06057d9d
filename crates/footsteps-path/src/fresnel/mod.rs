//! Fresnel integrals and the generalised Fresnel integrals of Bertolazzi & Frego.
//!
//! The clothoid through `(x0, y0)` with angle `θ(s) = θ0 + κ0 s + κ′ s²/2` has
//! `x(L) = x0 + L·X_0(κ′L², κ0 L, θ0)` and `y(L) = y0 + L·Y_0(κ′L², κ0 L, θ0)` where
//!
//! ```text
//!   X_k(a, b, c) = ∫₀¹ τᵏ cos(a τ²/2 + b τ + c) dτ,   Y_k(a, b, c) = ∫₀¹ τᵏ sin(a τ²/2 + b τ + c) dτ.
//! ```
//!
//! Two regimes keep full precision over the whole range:
//! - `|a| ≥ 1` ("large a"): completing the square turns `X_0 + i Y_0` into a difference
//!   of standard Fresnel integrals `C`, `S`; `X_1`, `X_2` follow from exact integration-by-
//!   parts recurrences whose divisions by `a` are harmless because `|a| ≥ 1`.
//! - `|a| < 1` ("small a"): expand `e^{i a τ²/2}` in powers of `a`; the terms are the
//!   integrals `I_m(b) = ∫₀¹ τᵐ e^{i b τ} dτ`, computed by forward recursion for `m ≤ |b|`
//!   and backward (Miller) recursion for `m > |b|`, the direction in which each is stable.
//!
//! `C` and `S` themselves use the Laplace continued fraction of `erfc` (modified Lentz)
//! for `|x| ≥ 6.25`, and below a Taylor table: 101 nodes `x0 = j/16` whose values come
//! once from the power series (`x0 < 1.5`) or the continued fraction, each with 18 Taylor
//! coefficients, so an evaluation is one table look-up and an 18-term Horner sum
//! (`|h| ≤ 1/32`), with no trigonometric call. The continued fraction needs ~110
//! iterations at 1.5 and the series ~30 terms, which is why neither is used per call.

mod complex;

pub(crate) use complex::Complex;

use std::f64::consts::{FRAC_PI_2, PI};

/// Below this `|x|` the tabulated nodes take their values from the Fresnel power series,
/// above from the `erfc` continued fraction (each is fast and exact on its side).
const SERIES_X_MAX: f64 = 1.5;
/// Up to this `|x|` the Fresnel integrals come from the Taylor table.
const TABLE_X_MAX: f64 = 6.25;
/// Tabulated nodes per unit of `x` (nodes at `j/16`, so every step is `|h| ≤ 1/32`).
const TABLE_NODES_PER_UNIT: f64 = 16.0;
/// Number of tabulated nodes (0, 1/16, …, 6.25).
const TABLE_NODES: usize = 101;
/// Taylor coefficients per node: the last kept term at `x0 = 6.25`, `|h| = 1/32` is
/// `≈ (π x0 |h|)^17 / 17! · |h| ≈ 2e-20`.
const TAYLOR_TERMS: usize = 18;
/// Below this `|a|` the generalised integrals use the small-`a` series.
const SMALL_A_MAX: f64 = 1.0;
/// Relative size of the last kept term of every series.
const SERIES_EPS: f64 = 1e-17;
/// The most terms of the small-`a` series (`(1/2)^16 / 16! ≈ 7e-19`).
const MAX_A_TERMS: usize = 16;

/// `1/m` for the recursions' indices (a division costs ~10× a multiplication).
const RECIPROCALS: [f64; 512] = {
    let mut r = [0.0; 512];
    let mut m = 1;
    while m < 512 {
        r[m] = 1.0 / m as f64;
        m += 1;
    }
    r
};

/// `1/m`, from the table when it holds `m`.
fn recip(m: usize) -> f64 {
    if m < RECIPROCALS.len() {
        RECIPROCALS[m]
    } else {
        1.0 / m as f64
    }
}

/// The Fresnel integrals `(C(x), S(x)) = ∫₀ˣ (cos, sin)(π t²/2) dt`.
pub fn fresnel_cs(x: f64) -> (f64, f64) {
    if !x.is_finite() {
        if x.is_nan() {
            return (f64::NAN, f64::NAN);
        }
        return (0.5f64.copysign(x), 0.5f64.copysign(x));
    }
    let ax = x.abs();
    let (c, s) = if ax < TABLE_X_MAX {
        fresnel_from_table(ax)
    } else {
        fresnel_continued_fraction(ax)
    };
    (c.copysign(x), s.copysign(x))
}

/// `C + iS = Σ_k (iπx²/2)^k / k! · x / (2k+1)`; the real parts are `C`, the imaginary `S`.
fn fresnel_series(x: f64) -> (f64, f64) {
    let z = FRAC_PI_2 * x * x;
    let mut term = Complex::new(x, 0.0);
    let mut sum = term;
    for k in 1..60 {
        term = term.mul_i().scale(z * recip(k));
        let contribution = term.scale(recip(2 * k + 1));
        sum = sum + contribution;
        if contribution.norm1() < SERIES_EPS * sum.norm1() {
            break;
        }
    }
    (sum.re, sum.im)
}

/// The Taylor expansion of `C + iS` about one node `x0`: coefficient `n` multiplies `hⁿ`.
type TaylorNode = [Complex; TAYLOR_TERMS];

/// The Taylor table (computed once, ~29 KB).
///
/// With `g(t) = e^{iπt²/2}` expanded about `x0` as `Σ cₙ hⁿ`, `g′ = iπt·g` gives
/// `c₀ = e^{iπx0²/2}`, `(n+1)·c_{n+1} = iπ(x0·cₙ + c_{n−1})`, and integrating term by term
/// `F(x0 + h) = F(x0) + Σ cₙ h^{n+1}/(n+1)`. Every coefficient comes out with a relative
/// rounding of a few ulps, and the terms shrink at least as fast as `(π x0 |h|)ⁿ/n!`.
fn taylor_table() -> &'static [TaylorNode; TABLE_NODES] {
    static TABLE: std::sync::OnceLock<[TaylorNode; TABLE_NODES]> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let mut table = [[Complex::ZERO; TAYLOR_TERMS]; TABLE_NODES];
        for (j, node) in table.iter_mut().enumerate() {
            let x0 = j as f64 / TABLE_NODES_PER_UNIT;
            let (c, s) = if x0 < SERIES_X_MAX {
                fresnel_series(x0)
            } else {
                fresnel_continued_fraction(x0)
            };
            node[0] = Complex::new(c, s);
            let mut previous = Complex::ZERO;
            let mut current = Complex::cis(FRAC_PI_2 * x0 * x0);
            for n in 0..TAYLOR_TERMS - 1 {
                node[n + 1] = current.scale(recip(n + 1));
                let next = (current.scale(x0) + previous)
                    .mul_i()
                    .scale(PI * recip(n + 1));
                previous = current;
                current = next;
            }
        }
        table
    })
}

/// `C + iS` from the nearest node of the Taylor table (`0 ≤ x < 6.25`), by Horner's rule.
fn fresnel_from_table(x: f64) -> (f64, f64) {
    let j = ((x * TABLE_NODES_PER_UNIT).round() as usize).min(TABLE_NODES - 1);
    let h = x - j as f64 / TABLE_NODES_PER_UNIT;
    let node = &taylor_table()[j];
    let mut v = node[TAYLOR_TERMS - 1];
    for coefficient in node[..TAYLOR_TERMS - 1].iter().rev() {
        v = v.scale(h) + *coefficient;
    }
    (v.re, v.im)
}

/// `C + iS = (1+i)/2 · (1 − erfc(z))` with `z = (√π/2)(1−i) x`, and `erfc` from its
/// Laplace continued fraction `e^{−z²}/√π · 1/(z + (1/2)/(z + 1/(z + (3/2)/(z + …))))`.
fn fresnel_continued_fraction(x: f64) -> (f64, f64) {
    let half_sqrt_pi = 0.5 * PI.sqrt();
    let z = Complex::new(half_sqrt_pi * x, -half_sqrt_pi * x);
    // Modified Lentz: f = b0 + a1/(b1 + a2/(b2 + …)) with b_n = z, a_n = n/2.
    let tiny = Complex::new(1e-300, 0.0);
    let mut f = z;
    let mut c = f;
    let mut d = Complex::ZERO;
    for n in 1..500 {
        let a = 0.5 * n as f64;
        d = z + d.scale(a);
        if d.norm1() < 1e-300 {
            d = tiny;
        }
        d = d.recip();
        c = z + c.recip().scale(a);
        if c.norm1() < 1e-300 {
            c = tiny;
        }
        let delta = c * d;
        f = f * delta;
        if (delta - Complex::new(1.0, 0.0)).norm1() < 1e-16 {
            break;
        }
    }
    // e^{−z²} = e^{iπx²/2}.
    let erfc = Complex::cis(FRAC_PI_2 * x * x) / f.scale(PI.sqrt());
    let one_minus = Complex::new(1.0 - erfc.re, -erfc.im);
    let value = Complex::new(0.5, 0.5) * one_minus;
    (value.re, value.im)
}

/// The generalised Fresnel integrals `X_k(a,b,c)`, `Y_k(a,b,c)` for `k = 0, 1, 2`.
///
/// Returns `([X_0, X_1, X_2], [Y_0, Y_1, Y_2])`. Accurate to a few ulps of the values'
/// scale (≈ 1e-15) for `|a|` and `|b|` up to a few hundred; beyond that the phase
/// `b²/(2a)` itself carries the rounding error of its arguments.
pub fn generalized_fresnel(a: f64, b: f64, c: f64) -> ([f64; 3], [f64; 3]) {
    let base = if a.abs() < SMALL_A_MAX {
        small_a(a, b)
    } else {
        large_a(a, b)
    };
    let rot = Complex::cis(c);
    let mut xs = [0.0; 3];
    let mut ys = [0.0; 3];
    for k in 0..3 {
        let v = rot * base[k];
        xs[k] = v.re;
        ys[k] = v.im;
    }
    (xs, ys)
}

/// `X_0(a,b,c)` and `Y_0(a,b,c)` only (what evaluating a clothoid needs).
pub fn generalized_fresnel_0(a: f64, b: f64, c: f64) -> (f64, f64) {
    let v = if a.abs() < SMALL_A_MAX {
        small_a_k0(a, b)
    } else {
        large_a(a, b)[0]
    };
    let w = Complex::cis(c) * v;
    (w.re, w.im)
}

/// `X_k + i Y_k` at `c = 0`, `k = 0..2`, via standard Fresnel integrals (`|a| ≥ 1`).
fn large_a(a: f64, b: f64) -> [Complex; 3] {
    let sign = a.signum();
    let abs_a = a.abs();
    let z = (abs_a / PI).sqrt();
    let ell = sign * b / (PI * abs_a).sqrt();
    let (c_minus, s_minus) = fresnel_cs(ell);
    let (c_plus, s_plus) = fresnel_cs(ell + z);
    let eta = b * b / (2.0 * a);
    let v0 = Complex::cis(-eta)
        * Complex::new(c_plus - c_minus, sign * (s_plus - s_minus)).scale(1.0 / z);
    let (sin_t, cos_t) = (0.5 * a + b).sin_cos();
    // Integration by parts: a·(X_1 + iY_1) + b·(X_0 + iY_0) = sin θ1 + i(1 − cos θ1), and
    // a·(X_2 + iY_2) + b·(X_1 + iY_1) = (sin θ1 − Y_0) + i(X_0 − cos θ1), θ1 = a/2 + b.
    let v1 = Complex::new((sin_t - b * v0.re) / a, (1.0 - cos_t - b * v0.im) / a);
    let v2 = Complex::new(
        (sin_t - v0.im - b * v1.re) / a,
        (v0.re - cos_t - b * v1.im) / a,
    );
    [v0, v1, v2]
}

/// Number of terms `N` of the small-`a` series with `(|a|/2)^N / N! < SERIES_EPS`.
fn a_terms(a: f64) -> usize {
    let h = 0.5 * a.abs();
    let mut term = 1.0;
    let mut n = 0;
    while n < MAX_A_TERMS && term > SERIES_EPS {
        n += 1;
        term *= h * recip(n);
    }
    n
}

/// `I_m(b) = ∫₀¹ τᵐ e^{ibτ} dτ` for `m = 0..out.len()`, each in its stable direction.
fn moments(b: f64, out: &mut [Complex]) {
    let m_max = out.len() - 1;
    let abs_b = b.abs();
    // One sin/cos pair of b/2 gives both I_0 = e^{ib/2}·sin(b/2)/(b/2) and e^{ib}.
    let half = 0.5 * b;
    let (sin_half, cos_half) = half.sin_cos();
    let half_turn = Complex::new(cos_half, sin_half);
    let eb = Complex::new(
        cos_half * cos_half - sin_half * sin_half,
        2.0 * sin_half * cos_half,
    );
    // Forward recursion I_m = (e^{ib} − m I_{m−1}) / (ib) loses nothing while m ≤ |b|.
    let forward_top = (abs_b.floor() as usize).min(m_max);
    let sinc = if half.abs() < 1e-4 {
        1.0 - half * half / 6.0
    } else {
        sin_half / half
    };
    out[0] = half_turn.scale(sinc);
    for m in 1..=forward_top {
        let num = eb - out[m - 1].scale(m as f64);
        // Division by i·b: (re + i im)/(i b) = (im − i re)/b.
        out[m] = Complex::new(num.im / b, -num.re / b);
    }
    if forward_top == m_max {
        return;
    }
    // Backward recursion I_{m−1} = (e^{ib} − ib I_m)/m shrinks errors while m > |b|; start
    // high enough that the arbitrary start value has decayed below SERIES_EPS.
    let mut top = m_max;
    let mut decay = 1.0;
    while decay > SERIES_EPS && top < m_max + 400 {
        top += 1;
        decay *= abs_b * recip(top);
    }
    let mut value = Complex::ZERO;
    for m in (m_max + 1..=top).rev() {
        value = (eb - value.mul_i().scale(b)).scale(recip(m));
    }
    out[m_max] = value;
    for m in (forward_top + 2..=m_max).rev() {
        out[m - 1] = (eb - out[m].mul_i().scale(b)).scale(recip(m));
    }
}

/// `X_k + i Y_k` at `c = 0`, `k = 0..2`, by the series `Σ_n (ia/2)ⁿ/n! · I_{k+2n}(b)`.
fn small_a(a: f64, b: f64) -> [Complex; 3] {
    let n_terms = a_terms(a);
    let mut buf = [Complex::ZERO; 3 + 2 * MAX_A_TERMS];
    let m = &mut buf[..3 + 2 * n_terms];
    moments(b, m);
    let mut out = [Complex::ZERO; 3];
    let mut coef = Complex::new(1.0, 0.0);
    for n in 0..=n_terms {
        for (k, o) in out.iter_mut().enumerate() {
            *o = *o + coef * m[k + 2 * n];
        }
        coef = coef.mul_i().scale(0.5 * a * recip(n + 1));
    }
    out
}

/// `X_0 + i Y_0` at `c = 0` by the small-`a` series.
fn small_a_k0(a: f64, b: f64) -> Complex {
    let n_terms = a_terms(a);
    let mut buf = [Complex::ZERO; 1 + 2 * MAX_A_TERMS];
    let m = &mut buf[..1 + 2 * n_terms];
    moments(b, m);
    let mut out = Complex::ZERO;
    let mut coef = Complex::new(1.0, 0.0);
    for n in 0..=n_terms {
        out = out + coef * m[2 * n];
        coef = coef.mul_i().scale(0.5 * a * recip(n + 1));
    }
    out
}

#[cfg(test)]
mod tests;
