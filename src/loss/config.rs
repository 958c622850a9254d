//! The adaptive loss's hyperparameters, checked once ([`AdaptiveConfig::validate`]) into an
//! [`AdaptiveLoss`](super::AdaptiveLoss) by [`AdaptiveConfig::build`].

use std::f64::consts::LN_2;

use serde::{Deserialize, Serialize};

/// Which regulariser on τ the adaptive loss uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Regularizer {
    /// `(ρ0 - ln 2) τ` on `τ0 ≤ τ ≤ τmax` (eq. 4, 6): Ada-Pref.
    #[default]
    Linear,
    /// `ρ0 τ² - (ln 2) τ` on `τ ≥ τ0` (eq. 12, Section 3.6): Ada-Pref-Quad. `τmax` is not used.
    Quadratic,
}

impl Regularizer {
    /// Its name in configs (`linear`, `quadratic`).
    pub fn as_str(self) -> &'static str {
        match self {
            Regularizer::Linear => "linear",
            Regularizer::Quadratic => "quadratic",
        }
    }
}

/// How τ is solved for each pair.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum TauSolver {
    /// The paper's projected Newton (eq. 8–9, Algorithm 1): `τ ← Π_Ω[τ - ℓ'(τ)/ℓ''(τ)]`,
    /// `iters` fixed steps from `tau_init`.
    Newton {
        /// K, the number of projected Newton steps (3 for robotic control, 5 for DPO).
        iters: u32,
        /// τ⁽⁰⁾, the starting point of every pair (1 in the paper).
        tau_init: f64,
    },
    /// The exact minimiser: closed form `clip(|d| / c(ρ0), τ0, τmax)` for the linear regulariser,
    /// a safeguarded Newton/bisection root of `ℓ'(τ) = 0` to full precision for the quadratic.
    Exact,
}

impl Default for TauSolver {
    fn default() -> Self {
        TauSolver::Newton { iters: 3, tau_init: 1.0 }
    }
}

/// Hyperparameters of the adaptive preference loss, as written in a config file.
///
/// Unchecked; [`AdaptiveConfig::build`] validates it into an [`AdaptiveLoss`](super::AdaptiveLoss).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AdaptiveConfig {
    /// Regulariser on τ (linear: Ada-Pref, quadratic: Ada-Pref-Quad). Default linear.
    pub regularizer: Regularizer,
    /// τ0, the lower bound of τ (and the DRO temperature of eq. 3). Default 0.1.
    pub tau0: f64,
    /// τmax, the upper bound of τ for the linear regulariser. Default 5.0.
    pub tau_max: f64,
    /// ρ0, the KL budget of the DRO constraint (eq. 3); the linear coefficient is `ρ = ρ0 - ln 2`.
    /// Default 0.1.
    pub rho0: f64,
    /// The per-pair τ solver. Default the paper's projected Newton, K = 3 from τ = 1.
    pub solver: TauSolver,
}

impl Default for AdaptiveConfig {
    fn default() -> Self {
        AdaptiveConfig {
            regularizer: Regularizer::Linear,
            tau0: 0.1,
            tau_max: 5.0,
            rho0: 0.1,
            solver: TauSolver::default(),
        }
    }
}

/// A hyperparameter outside its allowed range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ConfigError {
    /// A value is NaN or infinite.
    #[error("{name} = {value} is not finite; expected a finite number")]
    NonFinite { name: &'static str, value: f64 },
    /// τ0 must be positive.
    #[error("tau0 = {value} must be > 0")]
    Tau0NotPositive { value: f64 },
    /// τmax must exceed τ0.
    #[error("tau_max = {tau_max} must be > tau0 = {tau0}")]
    TauMaxNotAboveTau0 { tau_max: f64, tau0: f64 },
    /// The linear form needs ρ0 ∈ (0, ln 2).
    #[error(
        "rho0 = {value} is outside (0, ln 2) = (0, {LN_2:.6}) for the linear regulariser: \
         with rho0 >= ln 2 every tau is pinned to tau0, with rho0 <= 0 every tau is pinned to tau_max"
    )]
    Rho0OutsideLinearRange { value: f64 },
    /// The quadratic form needs ρ0 > 0.
    #[error("rho0 = {value} must be > 0 for the quadratic regulariser")]
    Rho0NotPositive { value: f64 },
    /// The Newton start must be a positive number.
    #[error("tau_init = {value} must be > 0")]
    TauInitNotPositive { value: f64 },
    /// A method that fixes its regulariser holds a config naming the other one: the config would
    /// misstate what the run trains.
    #[error(
        "{name} = \"{regularizer}\" contradicts method = \"{method}\", which trains the {expected} \
         regulariser; expected {name} = \"{expected}\" (`with_method` sets both)"
    )]
    RegularizerContradictsMethod {
        name: &'static str,
        regularizer: &'static str,
        method: &'static str,
        expected: &'static str,
    },
    /// Any other setting outside its range (for example the teacher's).
    #[error("{name} = {value} is outside its range; expected {expected}")]
    OutOfRange { name: &'static str, value: f64, expected: &'static str },
}

impl AdaptiveConfig {
    /// The configuration with another regulariser.
    pub fn with_regularizer(self, regularizer: Regularizer) -> Self {
        AdaptiveConfig { regularizer, ..self }
    }

    /// The configuration with another solver.
    pub fn with_solver(self, solver: TauSolver) -> Self {
        AdaptiveConfig { solver, ..self }
    }

    /// Checks every value: the first offending one is named with its allowed range.
    /// [`AdaptiveConfig::build`] checks with this, then precomputes what the solvers need.
    ///
    /// # Errors
    /// A [`ConfigError`] naming the first offending value and its allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let finite = |name, value: f64| {
            if value.is_finite() { Ok(()) } else { Err(ConfigError::NonFinite { name, value }) }
        };
        finite("tau0", self.tau0)?;
        finite("rho0", self.rho0)?;
        if self.tau0 <= 0.0 {
            return Err(ConfigError::Tau0NotPositive { value: self.tau0 });
        }
        match self.regularizer {
            Regularizer::Linear => {
                finite("tau_max", self.tau_max)?;
                if self.tau_max <= self.tau0 {
                    return Err(ConfigError::TauMaxNotAboveTau0 { tau_max: self.tau_max, tau0: self.tau0 });
                }
                if !(self.rho0 > 0.0 && self.rho0 < LN_2) {
                    return Err(ConfigError::Rho0OutsideLinearRange { value: self.rho0 });
                }
            }
            Regularizer::Quadratic => {
                if self.rho0 <= 0.0 {
                    return Err(ConfigError::Rho0NotPositive { value: self.rho0 });
                }
            }
        }
        if let TauSolver::Newton { tau_init, .. } = self.solver {
            finite("tau_init", tau_init)?;
            if tau_init <= 0.0 {
                return Err(ConfigError::TauInitNotPositive { value: tau_init });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_papers() {
        let c = AdaptiveConfig::default();
        assert_eq!((c.tau0, c.tau_max, c.rho0), (0.1, 5.0, 0.1));
        assert_eq!(c.solver, TauSolver::Newton { iters: 3, tau_init: 1.0 });
        assert_eq!(c.regularizer, Regularizer::Linear);
    }

    #[test]
    fn each_invalid_value_is_named_in_its_error() {
        let base = AdaptiveConfig::default();
        let err = |c: AdaptiveConfig| c.build().unwrap_err();
        assert_eq!(err(AdaptiveConfig { tau0: 0.0, ..base }), ConfigError::Tau0NotPositive { value: 0.0 });
        assert_eq!(
            err(AdaptiveConfig { tau_max: 0.1, ..base }),
            ConfigError::TauMaxNotAboveTau0 { tau_max: 0.1, tau0: 0.1 }
        );
        assert!(matches!(
            err(AdaptiveConfig { rho0: f64::NAN, ..base }),
            ConfigError::NonFinite { name: "rho0", .. }
        ));
        assert!(matches!(
            err(AdaptiveConfig { tau_max: f64::INFINITY, ..base }),
            ConfigError::NonFinite { name: "tau_max", .. }
        ));
        let e = err(AdaptiveConfig { rho0: 0.7, ..base });
        assert_eq!(e, ConfigError::Rho0OutsideLinearRange { value: 0.7 });
        let text = e.to_string();
        assert!(text.contains("rho0 = 0.7") && text.contains("pinned to tau0"), "{text}");
        assert!(err(AdaptiveConfig { rho0: 0.0, ..base }).to_string().contains("pinned to tau_max"));
        let quad = base.with_regularizer(Regularizer::Quadratic);
        assert_eq!(err(AdaptiveConfig { rho0: -1.0, ..quad }), ConfigError::Rho0NotPositive { value: -1.0 });
        assert!(AdaptiveConfig { rho0: 2.0, tau_max: f64::NAN, ..quad }.build().is_ok());
        let newton0 = base.with_solver(TauSolver::Newton { iters: 3, tau_init: -1.0 });
        assert_eq!(err(newton0), ConfigError::TauInitNotPositive { value: -1.0 });
    }

    #[test]
    fn config_round_trips_through_json() {
        let c = AdaptiveConfig { rho0: 0.3, ..AdaptiveConfig::default() }.with_solver(TauSolver::Exact);
        let text = serde_json::to_string(&c).unwrap();
        assert_eq!(serde_json::from_str::<AdaptiveConfig>(&text).unwrap(), c);
        let partial: AdaptiveConfig = serde_json::from_str(r#"{"rho0": 0.2}"#).unwrap();
        assert_eq!(partial, AdaptiveConfig { rho0: 0.2, ..AdaptiveConfig::default() });
        assert!(serde_json::from_str::<AdaptiveConfig>(r#"{"rh0": 0.2}"#).is_err());
    }
}
