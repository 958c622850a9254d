//! Golden values of c(ρ0) and of the paper's projected Newton iterates (SPEC §1).
//!
//! Reference code (plain Python, f64) that produced every number below:
//! ```python
//! import math
//! def H(u): a = abs(u); e = math.exp(-a); return math.log1p(e) + a * e / (1 + e)
//! def newton(d, rho0=0.1, tau0=0.1, tmax=5.0, K=3, t=1.0):
//!     for _ in range(K):
//!         u = d / t; e = math.exp(-abs(u)); s = 1 / (1 + e)
//!         g = H(u) - math.log(2) + rho0; h = e * s * s * u * u / t
//!         t = min(max(t - g / h, tau0), tmax)
//!     return t
//! def c(rho0):  # bisection on H(σ(c)) = ln 2 - rho0
//!     lo, hi = 0.0, 50.0
//!     for _ in range(200):
//!         m = (lo + hi) / 2
//!         lo, hi = (m, hi) if H(m) > math.log(2) - rho0 else (lo, m)
//!     return lo
//! # newton(2, K=1..5) = 1.542445818468852, 1.9395632022015805, 2.1007393711942783,
//! #                     2.1196716929929798, 2.1198946011114037
//! # c(0.1), c(0.2), c(0.6) = 0.9434431175778435, 1.418944138246455, 3.9574475456840243
//! # 2 / c(0.1) = 2.119894631416377
//! ```

use adapref::loss::{AdaptiveConfig, Termination, active_logit};

fn close(got: f64, want: f64, rel: f64) -> bool {
    (got - want).abs() <= rel * want.abs()
}

#[test]
fn active_logit_matches_reference_values() {
    for (rho0, want) in [(0.1, 0.9434431175778435), (0.2, 1.418944138246455), (0.6, 3.9574475456840243)] {
        let c = active_logit(rho0);
        assert!(close(c, want, 1e-12), "c({rho0}) = {c}, want {want}");
    }
    // The issue's six-digit values.
    assert_eq!(format!("{:.6}", active_logit(0.1)), "0.943443");
    assert_eq!(format!("{:.6}", active_logit(0.2)), "1.418944");
    assert_eq!(format!("{:.6}", active_logit(0.6)), "3.957448");
}

#[test]
fn newton_iterates_from_one_match_reference() {
    let loss = AdaptiveConfig::default().build().unwrap();
    let want =
        [1.542445818468852, 1.9395632022015805, 2.1007393711942783, 2.1196716929929798, 2.1198946011114037];
    for (k, &w) in want.iter().enumerate() {
        let s = loss.solve_newton(2.0, k as u32 + 1, 1.0);
        assert!(close(s.tau, w, 1e-12), "K = {}: {} vs {w}", k + 1, s.tau);
        assert_eq!(s.iterations, k as u32 + 1);
        assert_eq!(s.termination, Termination::MaxIters);
    }
    assert_eq!(format!("{:.6}", loss.solve_newton(2.0, 1, 1.0).tau), "1.542446");
    assert_eq!(format!("{:.6}", loss.solve(2.0).tau), "2.100739"); // default K = 3
}

#[test]
fn exact_tau_matches_reference() {
    let loss = AdaptiveConfig::default().with_solver(adapref::loss::TauSolver::Exact).build().unwrap();
    let s = loss.solve(2.0);
    assert!(close(s.tau, 2.119894631416377, 1e-12));
    assert_eq!(format!("{:.6}", s.tau), "2.119895");
    assert_eq!((s.iterations, s.termination), (0, Termination::ClosedForm));
    // The closed form is symmetric in d and clipped to the domain.
    assert_eq!(loss.solve(-2.0).tau, s.tau);
    assert_eq!(loss.solve(0.0).tau, 0.1);
    assert_eq!(loss.solve(1e3).tau, 5.0);
}

#[test]
fn newton_at_zero_difference_goes_to_tau0() {
    // d = 0: Hessian 0, gradient ρ0 > 0, so the step is -∞ and projects onto τ0 at once.
    let loss = AdaptiveConfig::default().build().unwrap();
    let s = loss.solve(0.0);
    assert_eq!(s.tau, 0.1);
    assert_eq!((s.iterations, s.termination), (2, Termination::FixedPoint));
}

/// The paper's projected Newton is a plain Newton: for ρ0 near the upper end of the values the
/// paper tunes (0.3, 0.5), some pairs overshoot and cycle between two points instead of
/// converging. This test pins that documented behaviour: the implementation is the paper's,
/// and [`adapref::loss::TauSolver::Exact`] is the remedy.
#[test]
fn paper_newton_can_cycle_for_large_rho0() {
    let loss = AdaptiveConfig { rho0: 0.5, tau_max: 3.0, ..AdaptiveConfig::default() }.build().unwrap();
    let d = 1.0;
    let a = loss.solve_newton(d, 40, 1.0).tau;
    let b = loss.solve_newton(d, 41, 1.0).tau;
    let exact = d / active_logit(0.5);
    assert!((a - b).abs() > 0.1, "iterates {a} and {b} should alternate");
    assert!((a - exact).abs() > 0.1 && (b - exact).abs() > 0.1);
}
