//! Propositions 1 and 2: minimising the expected adaptive loss over (reward gap, τ) for a true
//! preference probability p* recovers τ* and the reward gap τ* σ⁻¹(p*).
//!
//! The minimisation is numerical and knows nothing of the closed forms: golden-section search
//! over τ of an inner golden-section search over the reward gap.

use std::f64::consts::LN_2;

use adapref::loss::math::{binary_entropy, logit};
use adapref::loss::{AdaptiveConfig, AdaptiveLoss, Regularizer};

/// Minimises a unimodal `f` on `[a, b]` by golden-section search.
fn golden(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..200 {
        if fc < fd {
            (b, d, fd) = (d, c, fc);
            c = b - r * (b - a);
            fc = f(c);
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

/// `E[ℓ] = p* ℓ(g, τ) + (1 - p*) ℓ(-g, τ)` with the regulariser counted once (eq. 7).
fn expected(loss: &AdaptiveLoss, p: f64, g: f64, tau: f64) -> f64 {
    let reg = loss.value(0.0, tau) - tau * LN_2; // R(τ): ℓ(0, τ) = τ ln 2 + R(τ)
    p * (loss.value(g, tau) - reg) + (1.0 - p) * (loss.value(-g, tau) - reg) + reg
}

fn minimise(loss: &AdaptiveLoss, p: f64, tau_hi: f64) -> (f64, f64) {
    let (tau0, _) = loss.domain();
    let best_gap = |tau: f64| golden(|g| expected(loss, p, g, tau), -60.0, 60.0);
    let tau = golden(|tau| expected(loss, p, best_gap(tau), tau), tau0, tau_hi);
    (tau, best_gap(tau))
}

const P_GRID: [f64; 8] = [0.52, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99, 0.999];

#[test]
fn proposition_1_linear_tau_is_at_a_bound_and_gap_is_tau_logit() {
    let loss = AdaptiveConfig { rho0: 0.3, tau_max: 3.0, ..AdaptiveConfig::default() }.build().unwrap();
    let rho = 0.3 - LN_2;
    for p in P_GRID {
        let (tau, gap) = minimise(&loss, p, 3.0);
        let want_tau = if binary_entropy(p) + rho > 0.0 { 0.1 } else { 3.0 };
        assert!((tau - want_tau).abs() < 1e-4, "p* = {p}: τ = {tau}, want {want_tau}");
        let want_gap = want_tau * logit(p);
        assert!((gap - want_gap).abs() < 1e-4 * want_gap.abs().max(1.0), "p* = {p}: gap {gap} vs {want_gap}");
    }
}

#[test]
fn proposition_2_quadratic_tau_is_entropy_gap_over_two_rho0() {
    let rho0 = 0.2;
    let loss = AdaptiveConfig { rho0, ..AdaptiveConfig::default() }
        .with_regularizer(Regularizer::Quadratic)
        .build()
        .unwrap();
    for p in P_GRID {
        let (tau, gap) = minimise(&loss, p, 10.0);
        let want_tau = f64::max(0.1, (LN_2 - binary_entropy(p)) / (2.0 * rho0));
        assert!((tau - want_tau).abs() < 1e-4, "p* = {p}: τ = {tau}, want {want_tau}");
        let want_gap = want_tau * logit(p);
        assert!((gap - want_gap).abs() < 1e-4 * want_gap.abs().max(1.0), "p* = {p}: gap {gap} vs {want_gap}");
    }
}
