//! The adaptive preference loss of one pair and its per-pair τ (Sections 3.2, 3.4, 3.6).

use std::f64::consts::LN_2;

use serde::{Deserialize, Serialize};

use super::config::{AdaptiveConfig, ConfigError, Regularizer, TauSolver};
use super::kernels::{self, StepParams};
use super::math::{logit_terms, sigmoid, softplus};
use super::root::{Root, safeguarded_root};

/// Why a τ solver stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// Newton ran all of its K steps.
    MaxIters,
    /// Newton reached a fixed point (a bound with the gradient pointing out, or a zero step)
    /// before K steps: every further step would return the same τ.
    FixedPoint,
    /// The linear form's closed form `clip(|d| / c(ρ0), τ0, τmax)`.
    ClosedForm,
    /// The quadratic form's gradient is ≥ 0 at τ0, so τ0 is optimal.
    LowerBound,
    /// The root-finder met its tolerance (full f64 precision).
    Converged,
}

/// The τ of one pair and what the solver did to find it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TauSolution {
    /// The solved τ, inside the domain.
    pub tau: f64,
    /// Newton steps or root-finder iterations used (0 for a closed form).
    pub iterations: u32,
    /// Why the solver stopped.
    pub termination: Termination,
}

/// τ, the loss and its gradient in `d` for one pair: what the τ explorer prints.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairEval {
    /// The reward difference `d = r(z_w) - r(z_l)`.
    pub reward_diff: f64,
    /// The solved τ.
    pub tau: f64,
    /// `ℓ(d, τ)`.
    pub loss: f64,
    /// `∂ℓ/∂d = -σ(-d/τ)` at the detached τ.
    pub grad: f64,
}

/// The adaptive preference loss with validated hyperparameters: build it from an
/// [`AdaptiveConfig`].
///
/// Linear (eq. 4): `ℓ(d, τ) = -τ log σ(d/τ) + (ρ0 - ln 2) τ` on `τ0 ≤ τ ≤ τmax`.
/// Quadratic (eq. 12): `ℓ(d, τ) = -τ log σ(d/τ) + ρ0 τ² - (ln 2) τ` on `τ ≥ τ0`.
///
/// It serialises as its config and validates again when deserialised.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "AdaptiveConfig", into = "AdaptiveConfig")]
pub struct AdaptiveLoss {
    config: AdaptiveConfig,
    /// c(ρ0) for the linear form (NaN for the quadratic).
    c: f64,
    /// Upper end of the τ domain: τmax (linear) or +∞ (quadratic).
    hi: f64,
}

impl TryFrom<AdaptiveConfig> for AdaptiveLoss {
    type Error = ConfigError;
    fn try_from(config: AdaptiveConfig) -> Result<Self, ConfigError> {
        config.build()
    }
}

impl From<AdaptiveLoss> for AdaptiveConfig {
    fn from(loss: AdaptiveLoss) -> Self {
        loss.config
    }
}

impl Default for AdaptiveLoss {
    fn default() -> Self {
        AdaptiveConfig::default().build().expect("the default config is valid")
    }
}

/// `c(ρ0) > 0`, the logit at which the linear form's KL constraint is active:
/// `H(σ(c)) = ln 2 - ρ0`, i.e. `KL(σ(c) ‖ 1/2) = ρ0`, for `0 < ρ0 < ln 2`.
///
/// The linear form's exact minimiser is then `τ* = clip(|d| / c, τ0, τmax)`.
/// Solved to full precision by safeguarded Newton on a doubling bracket.
///
/// # Panics
/// If `rho0` is outside `(0, ln 2)`.
pub fn active_logit(rho0: f64) -> f64 {
    assert!(rho0 > 0.0 && rho0 < LN_2, "rho0 = {rho0} must be in (0, ln 2)");
    let target = LN_2 - rho0;
    // f(c) = target - H(σ(c)) increases from -ρ0 at c = 0 towards target > 0.
    let f = |c: f64| {
        let t = logit_terms(c);
        (target - t.entropy, c * t.variance)
    };
    let mut hi = 1.0;
    while f(hi).0 < 0.0 {
        hi *= 2.0;
    }
    safeguarded_root(f, 0.0, hi).x
}

impl AdaptiveConfig {
    /// Checks every value ([`AdaptiveConfig::validate`]) and precomputes what the solvers need
    /// (c(ρ0) for the linear form).
    ///
    /// # Errors
    /// A [`ConfigError`] naming the first offending value and its allowed range.
    pub fn build(self) -> Result<AdaptiveLoss, ConfigError> {
        self.validate()?;
        Ok(AdaptiveLoss::from_checked(self))
    }

    /// Builds the loss of a method that trains the `expected` regulariser (`method` names it,
    /// `name` is this block's key in its config, e.g. `loss.adaptive.regularizer`).
    ///
    /// # Errors
    /// [`ConfigError::RegularizerContradictsMethod`] when this configuration names the other
    /// regulariser, else any error of [`AdaptiveConfig::build`].
    pub fn build_for(
        self,
        name: &'static str,
        method: &'static str,
        expected: Regularizer,
    ) -> Result<AdaptiveLoss, ConfigError> {
        if self.regularizer != expected {
            return Err(ConfigError::RegularizerContradictsMethod {
                name,
                regularizer: self.regularizer.as_str(),
                method,
                expected: expected.as_str(),
            });
        }
        self.build()
    }
}

impl AdaptiveLoss {
    pub(super) fn from_checked(config: AdaptiveConfig) -> Self {
        match config.regularizer {
            Regularizer::Linear => AdaptiveLoss { config, c: active_logit(config.rho0), hi: config.tau_max },
            Regularizer::Quadratic => AdaptiveLoss { config, c: f64::NAN, hi: f64::INFINITY },
        }
    }

    /// The validated configuration.
    pub fn config(&self) -> &AdaptiveConfig {
        &self.config
    }

    /// The τ domain `[τ0, τmax]` (linear) or `[τ0, ∞)` (quadratic).
    pub fn domain(&self) -> (f64, f64) {
        (self.config.tau0, self.hi)
    }

    /// c(ρ0) of [`active_logit`] for the linear form; `None` for the quadratic.
    pub fn active_logit(&self) -> Option<f64> {
        (self.config.regularizer == Regularizer::Linear).then_some(self.c)
    }

    /// `ℓ(d, τ)` (eq. 4 or 12), with `-log σ(x) = softplus(-x)`.
    #[inline]
    pub fn value(&self, d: f64, tau: f64) -> f64 {
        let fit = tau * softplus(-d / tau);
        let rho0 = self.config.rho0;
        match self.config.regularizer {
            Regularizer::Linear => fit + (rho0 - LN_2) * tau,
            Regularizer::Quadratic => fit + rho0 * tau * tau - LN_2 * tau,
        }
    }

    /// `∂ℓ/∂d = -σ(-d/τ)`: the only gradient that reaches the model (τ is detached).
    #[inline]
    pub fn grad_d(&self, d: f64, tau: f64) -> f64 {
        -sigmoid(-d / tau)
    }

    /// `∂ℓ/∂τ = H(σ(d/τ)) - ln 2 + ρ0` (linear) or `… + 2 ρ0 τ` (quadratic).
    #[inline]
    pub fn grad_tau(&self, d: f64, tau: f64) -> f64 {
        self.grad_hess_tau(d, tau).0
    }

    /// `∂²ℓ/∂τ² = σ(u)(1-σ(u)) d² / τ³` (plus `2 ρ0` for the quadratic), `u = d/τ`.
    #[inline]
    pub fn hess_tau(&self, d: f64, tau: f64) -> f64 {
        self.grad_hess_tau(d, tau).1
    }

    /// `(∂ℓ/∂τ, ∂²ℓ/∂τ²)` from one `exp` and one `log1p`.
    #[inline]
    pub fn grad_hess_tau(&self, d: f64, tau: f64) -> (f64, f64) {
        match self.config.regularizer {
            Regularizer::Linear => kernels::grad_hess::<false>(self.config.rho0, d, tau),
            Regularizer::Quadratic => kernels::grad_hess::<true>(self.config.rho0, d, tau),
        }
    }

    pub(super) fn step_params(&self) -> StepParams {
        StepParams { tau0: self.config.tau0, hi: self.hi, rho0: self.config.rho0 }
    }

    /// One projected Newton step (eq. 8–9): `Π_Ω[τ - ℓ'(τ)/ℓ''(τ)]`.
    ///
    /// At `d = 0` the linear form's Hessian is 0 and its gradient is `ρ0 > 0`: the step is `-∞`
    /// and projects to τ0, the exact minimiser. (The authors' code floors the Hessian at 1e-8,
    /// which gives the same τ whenever the step leaves the domain.) For `0 < ρ0 < ln 2` the
    /// gradient is never 0 where the Hessian underflows to 0, so the step is never NaN.
    #[inline]
    pub fn newton_step(&self, d: f64, tau: f64) -> f64 {
        match self.config.regularizer {
            Regularizer::Linear => kernels::newton_step::<false>(self.step_params(), d, tau),
            Regularizer::Quadratic => kernels::newton_step::<true>(self.step_params(), d, tau),
        }
    }

    /// Solves τ for one pair with the configured solver, reporting what it did.
    pub fn solve(&self, d: f64) -> TauSolution {
        match self.config.solver {
            TauSolver::Newton { iters, tau_init } => self.solve_newton(d, iters, tau_init),
            TauSolver::Exact => self.solve_exact(d),
        }
    }

    /// The paper's projected Newton from `tau_init`, at most `iters` steps; stops early only at
    /// a fixed point, where the remaining steps would not change τ.
    pub fn solve_newton(&self, d: f64, iters: u32, tau_init: f64) -> TauSolution {
        let mut tau = tau_init.max(self.config.tau0).min(self.hi);
        for k in 0..iters {
            let next = self.newton_step(d, tau);
            if next == tau {
                return TauSolution { tau, iterations: k + 1, termination: Termination::FixedPoint };
            }
            tau = next;
        }
        TauSolution { tau, iterations: iters, termination: Termination::MaxIters }
    }

    /// The exact minimiser of `ℓ(d, ·)` over the domain.
    pub fn solve_exact(&self, d: f64) -> TauSolution {
        let tau0 = self.config.tau0;
        match self.config.regularizer {
            Regularizer::Linear => TauSolution {
                tau: (d.abs() / self.c).max(tau0).min(self.hi),
                iterations: 0,
                termination: Termination::ClosedForm,
            },
            Regularizer::Quadratic => {
                if self.grad_tau(d, tau0) >= 0.0 {
                    return TauSolution { tau: tau0, iterations: 0, termination: Termination::LowerBound };
                }
                // H ≥ 0, so ℓ'(τ) ≥ 2ρ0τ - ln 2 ≥ 0 at τ = ln 2 / (2ρ0): a bracket.
                let hi = (LN_2 / (2.0 * self.config.rho0)).max(tau0);
                let Root { x, iterations } = safeguarded_root(|tau| self.grad_hess_tau(d, tau), tau0, hi);
                TauSolution { tau: x, iterations, termination: Termination::Converged }
            }
        }
    }

    /// τ, loss and `∂ℓ/∂d` for one reward difference.
    pub fn eval(&self, d: f64) -> PairEval {
        let tau = self.solve(d).tau;
        PairEval { reward_diff: d, tau, loss: self.value(d, tau), grad: self.grad_d(d, tau) }
    }
}

/// The Bradley–Terry (cross-entropy) loss of eq. 1–2: `-log σ(d) = softplus(-d)`.
#[inline]
pub fn bradley_terry(d: f64) -> f64 {
    softplus(-d)
}

/// `∂/∂d` of [`bradley_terry`]: `-σ(-d)`.
#[inline]
pub fn bradley_terry_grad(d: f64) -> f64 {
    -sigmoid(-d)
}

/// The reward-learning loss of a pair: the baseline or the adaptive loss.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "kebab-case")]
pub enum PreferenceLoss {
    /// Pref: Bradley–Terry cross-entropy, τ ≡ 1.
    Pref,
    /// Ada-Pref / Ada-Pref-Quad: the adaptive loss with per-pair τ.
    Ada(AdaptiveLoss),
}

impl PreferenceLoss {
    /// τ, loss and gradient in d for one pair.
    pub fn eval(&self, d: f64) -> PairEval {
        match self {
            PreferenceLoss::Pref => {
                PairEval { reward_diff: d, tau: 1.0, loss: bradley_terry(d), grad: bradley_terry_grad(d) }
            }
            PreferenceLoss::Ada(loss) => loss.eval(d),
        }
    }
}
