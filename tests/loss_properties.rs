//! Properties of the adaptive loss and its τ solvers over random inputs:
//! derivatives agree with finite differences, many Newton steps reach the exact τ, the loss is
//! finite in extreme regimes, and τ never leaves its domain.

use adapref::loss::{
    AdaptiveConfig, AdaptiveLoss, Regularizer, TauSolver, bradley_terry, bradley_terry_grad,
};
use proptest::prelude::*;

fn linear(tau0: f64, tau_max: f64, rho0: f64) -> AdaptiveLoss {
    AdaptiveConfig { tau0, tau_max, rho0, ..AdaptiveConfig::default() }.build().unwrap()
}

fn quadratic(tau0: f64, rho0: f64) -> AdaptiveLoss {
    AdaptiveConfig { tau0, rho0, ..AdaptiveConfig::default() }
        .with_regularizer(Regularizer::Quadratic)
        .build()
        .unwrap()
}

/// Central difference of `f` at `x` with a step scaled to `x`.
fn central(f: impl Fn(f64) -> f64, x: f64) -> f64 {
    let h = 1e-5 * x.abs().max(1e-2);
    (f(x + h) - f(x - h)) / (2.0 * h)
}

fn assert_close(got: f64, want: f64, rel: f64, abs: f64, what: &str) {
    assert!((got - want).abs() <= rel * want.abs() + abs, "{what}: analytic {got} vs numeric {want}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn derivatives_match_finite_differences(
        d in -20.0f64..20.0, tau in 0.2f64..6.0, rho0 in 0.01f64..0.69, quad in any::<bool>(),
    ) {
        let loss = if quad { quadratic(0.1, rho0) } else { linear(0.1, 10.0, rho0) };
        assert_close(loss.grad_d(d, tau), central(|x| loss.value(x, tau), d), 1e-6, 1e-8, "∂ℓ/∂d");
        assert_close(loss.grad_tau(d, tau), central(|t| loss.value(d, t), tau), 1e-6, 1e-8, "∂ℓ/∂τ");
        assert_close(loss.hess_tau(d, tau), central(|t| loss.grad_tau(d, t), tau), 1e-5, 1e-7, "∂²ℓ/∂τ²");
        assert_close(bradley_terry_grad(d), central(bradley_terry, d), 1e-6, 1e-8, "BT ∂/∂d");
    }

    /// In the paper's regime (τ0 = 0.1, τmax ∈ [1, 5], ρ0 ≤ 0.12) the projected Newton
    /// converges; see `paper_newton_can_cycle_for_large_rho0` for where it does not.
    #[test]
    fn many_newton_steps_reach_the_exact_linear_tau(
        d in prop_oneof![-50.0f64..50.0, -3.0f64..3.0], tau_max in 1.0f64..5.0, rho0 in 0.005f64..0.12,
    ) {
        let loss = linear(0.1, tau_max, rho0);
        let newton = loss.solve_newton(d, 60, 1.0).tau;
        let exact = loss.solve_exact(d).tau;
        prop_assert!((newton - exact).abs() <= 1e-9 * exact, "d = {d}: newton {newton} exact {exact}");
    }

    #[test]
    fn many_newton_steps_reach_the_exact_quadratic_tau(
        d in prop_oneof![-50.0f64..50.0, -3.0f64..3.0], rho0 in 0.01f64..2.0,
    ) {
        let loss = quadratic(0.1, rho0);
        let newton = loss.solve_newton(d, 60, 1.0).tau;
        let exact = loss.solve_exact(d);
        prop_assert!((newton - exact.tau).abs() <= 1e-9 * exact.tau, "d = {d}: newton {newton} exact {}", exact.tau);
        // The exact root is a stationary point (or τ0 with an outward gradient).
        let g = loss.grad_tau(d, exact.tau);
        prop_assert!(g.abs() < 1e-12 || (exact.tau == 0.1 && g >= 0.0), "gradient {g} at τ = {}", exact.tau);
    }

    #[test]
    fn loss_is_finite_in_extreme_regimes(
        d in prop_oneof![-1e6f64..1e6, -1.0f64..1.0, Just(0.0), Just(1e6), Just(-1e6)],
        log_tau0 in -3.0f64..-0.5, rho0 in 0.001f64..0.692, quad in any::<bool>(), exact in any::<bool>(),
    ) {
        let tau0 = 10f64.powf(log_tau0);
        let base = if quad { quadratic(tau0, rho0) } else { linear(tau0, 5.0, rho0) };
        let solver = if exact { TauSolver::Exact } else { TauSolver::Newton { iters: 3, tau_init: 1.0 } };
        let loss = base.config().with_solver(solver).build().unwrap();
        let e = loss.eval(d);
        prop_assert!(e.tau.is_finite() && e.loss.is_finite() && e.grad.is_finite(), "{e:?}");
        let (g, h) = loss.grad_hess_tau(d, e.tau);
        prop_assert!(g.is_finite() && h.is_finite() && h >= 0.0);
        prop_assert!(bradley_terry(d).is_finite());
    }

    #[test]
    fn tau_stays_in_its_domain(
        d in -1e4f64..1e4, tau0 in 0.001f64..1.0, span in 1.01f64..100.0, rho0 in 0.001f64..0.692,
        iters in 0u32..8, tau_init in 0.001f64..100.0, quad in any::<bool>(),
    ) {
        let base = if quad { quadratic(tau0, rho0) } else { linear(tau0, tau0 * span, rho0) };
        let (lo, hi) = base.domain();
        for solver in [TauSolver::Exact, TauSolver::Newton { iters, tau_init }] {
            let loss = base.config().with_solver(solver).build().unwrap();
            let s = loss.solve(d);
            prop_assert!(s.tau >= lo && s.tau <= hi, "{solver:?}: τ = {} outside [{lo}, {hi}]", s.tau);
            let mut batch = [0.0];
            loss.solve_batch(&[d], &mut batch);
            prop_assert_eq!(batch[0], s.tau, "batch and per-pair solvers agree");
        }
    }
}

/// The paper's projected Newton written with libm's `exp` and `ln_1p`: the reference the
/// vectorised kernels must match.
fn libm_newton(d: f64, tau0: f64, hi: f64, rho0: f64, quad: bool, iters: u32) -> f64 {
    let ln2 = std::f64::consts::LN_2;
    let mut tau = 1.0f64.max(tau0).min(hi);
    for _ in 0..iters {
        let u = d / tau;
        let a = u.abs();
        let e = (-a).exp();
        let q = 1.0 / (1.0 + e);
        let entropy = e.ln_1p() + a * e * q;
        let curv = e * q * q * u * u / tau;
        let (g, h) = if quad {
            (entropy - ln2 + 2.0 * rho0 * tau, curv + 2.0 * rho0)
        } else {
            (entropy - ln2 + rho0, curv)
        };
        tau = (tau - g / h).max(tau0).min(hi);
    }
    tau
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    /// Speed never costs accuracy: the batched, vectorised τ, and the loss and gradient at it,
    /// stay within 1e-12 relative of the same math done with libm (the issue asks for 1e-9).
    #[test]
    fn vectorised_newton_matches_libm_reference(
        ds in proptest::collection::vec(prop_oneof![-30.0f64..30.0, -1e3f64..1e3], 1..600),
        rho0 in 0.01f64..0.12, iters in 1u32..6, quad in any::<bool>(),
    ) {
        let loss = if quad { quadratic(0.1, rho0) } else { linear(0.1, 5.0, rho0) };
        let loss = loss.config().with_solver(TauSolver::Newton { iters, tau_init: 1.0 }).build().unwrap();
        let (_, hi) = loss.domain();
        let batch = loss.batch_loss(&ds);
        for (i, &d) in ds.iter().enumerate() {
            let want = libm_newton(d, 0.1, hi, rho0, quad, iters);
            let got = batch.tau[i];
            prop_assert!((got - want).abs() <= 1e-12 * want, "d = {d}: τ {got} vs libm {want}");
            let (l_got, l_want) = (loss.value(d, got), loss.value(d, want));
            prop_assert!((l_got - l_want).abs() <= 1e-12 * l_want.abs().max(1e-300));
            let (g_got, g_want) = (loss.grad_d(d, got), loss.grad_d(d, want));
            prop_assert!((g_got - g_want).abs() <= 1e-12 * g_want.abs());
        }
    }
}
