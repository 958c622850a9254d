//! Numerically stable scalar building blocks shared by every loss.
//!
//! All functions are written in terms of `e = exp(-|x|) ∈ (0, 1]`, so nothing overflows and no
//! `log(σ + ε)` fudge is needed: `log σ(x) = -softplus(-x)` exactly.

use std::f64::consts::LN_2;

/// `softplus(x) = log(1 + eˣ) = max(x, 0) + log1p(e^{-|x|})`.
#[inline]
pub fn softplus(x: f64) -> f64 {
    x.max(0.0) + (-x.abs()).exp().ln_1p()
}

/// `log σ(x) = -softplus(-x)`.
#[inline]
pub fn log_sigmoid(x: f64) -> f64 {
    -softplus(-x)
}

/// The logistic function `σ(x) = 1 / (1 + e^{-x})`, accurate in both tails.
#[inline]
pub fn sigmoid(x: f64) -> f64 {
    let e = (-x.abs()).exp();
    let p = 1.0 / (1.0 + e);
    if x >= 0.0 { p } else { e * p }
}

/// The logit `σ⁻¹(p) = ln(p / (1 - p))`, for `p ∈ (0, 1)`.
#[inline]
pub fn logit(p: f64) -> f64 {
    (p / (1.0 - p)).ln()
}

/// Binary entropy in nats, `H(p) = -p ln p - (1-p) ln(1-p)`, with `H(0) = H(1) = 0`.
#[inline]
pub fn binary_entropy(p: f64) -> f64 {
    let term = |q: f64| if q > 0.0 { -q * q.ln() } else { 0.0 };
    term(p) + term(1.0 - p)
}

/// Everything the τ derivatives need at one logit `u = d/τ`, computed from one `exp`.
///
/// With `a = |u|`, `e = e^{-a}`: `H(σ(u)) = log1p(e) + a·e/(1+e)` (symmetric in u) and
/// `σ(u)(1-σ(u)) = e / (1+e)²`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LogitTerms {
    /// `H(σ(u))`, the binary entropy of the model's preference probability.
    pub entropy: f64,
    /// `σ(u)(1-σ(u))`, the logistic variance.
    pub variance: f64,
}

#[inline]
pub(crate) fn logit_terms(u: f64) -> LogitTerms {
    let (entropy, variance) = super::kernels::entropy_variance(u);
    LogitTerms { entropy, variance }
}

/// `ln 2 - H(σ(u))`, the KL divergence `KL(σ(u) ‖ 1/2)` in nats.
#[inline]
pub fn kl_from_half(u: f64) -> f64 {
    LN_2 - logit_terms(u).entropy
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn softplus_matches_naive_where_naive_is_accurate() {
        for x in [-3.0, -0.5, 0.0, 0.5, 3.0, 30.0] {
            let naive = f64::exp(x).ln_1p();
            assert!((softplus(x) - naive).abs() <= 4.0 * f64::EPSILON * naive, "x = {x}");
        }
        assert_eq!(softplus(1e6), 1e6);
        assert_eq!(softplus(-1e6), 0.0);
    }

    #[test]
    fn sigmoid_is_accurate_in_both_tails() {
        assert_eq!(sigmoid(0.0), 0.5);
        let x = -700.0;
        assert!((sigmoid(x) / f64::exp(x) - 1.0).abs() < 1e-12);
        assert!((sigmoid(2.0) + sigmoid(-2.0) - 1.0).abs() <= f64::EPSILON);
    }

    #[test]
    fn logit_terms_entropy_equals_binary_entropy_of_sigmoid() {
        for u in [-8.0, -1.3, -1e-3, 0.0, 0.7, 5.0] {
            let s = sigmoid(u);
            let t = logit_terms(u);
            assert!((t.entropy - binary_entropy(s)).abs() < 1e-14, "u = {u}");
            assert!((t.variance - s * (1.0 - s)).abs() < 1e-15, "u = {u}");
        }
        assert!((kl_from_half(0.0)).abs() < 1e-16);
    }

    #[test]
    fn logit_inverts_sigmoid() {
        for p in [0.01, 0.3, 0.5, 0.9, 0.999] {
            assert!((sigmoid(logit(p)) - p).abs() < 1e-14);
        }
    }
}
