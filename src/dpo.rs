//! The DPO family on policy and reference log-probabilities (Section 3.5).
//!
//! With the log-ratio margin `h = [log π(y_w) - log πref(y_w)] - [log π(y_l) - log πref(y_l)]`:
//!
//! | method | per-pair loss |
//! |---|---|
//! | DPO (cDPO with ε > 0) | `-(1-ε) log σ(βh) - ε log σ(-βh)` |
//! | robust DPO | `[-(1-ε) log σ(βh) + ε log σ(-βh)] / (1 - 2ε)` |
//! | IPO | `(h - 1/(2β))²`, on per-token average log-probabilities (TRL; [`DpoLoss::averages_logps`]) |
//! | SLiC-HF | `max(0, 1 - βh)` |
//! | Ada-DPO / Ada-DPO-Quad | the adaptive loss of [`crate::loss`] at `d = βh`, τ per pair |
//!
//! The paper merges β into τ and ρ (`d = h`); the authors' trainer keeps β = 0.1 and applies
//! the adaptive loss to `d = βh`, which is what `beta` does here (set `beta = 1` for `d = h`).

use crate::ident::identity;
use burn::tensor::Tensor;
use burn::tensor::activation::{log_sigmoid, relu};
use serde::{Deserialize, Serialize};

use crate::loss::{AdaptiveConfig, AdaptiveLoss, ConfigError, Regularizer, TauSolver, to_host};

identity! {
    /// Which member of the DPO family.
    pub enum DpoMethod: "DPO loss" {
        /// DPO (Rafailov et al., 2023); conservative cDPO when `label_smoothing > 0`.
        Dpo = "dpo",
        /// Robust DPO (Chowdhury et al., 2024): unbiased under label flips of rate `label_smoothing`.
        Robust = "robust",
        /// IPO (Azar et al., 2023).
        Ipo = "ipo",
        /// SLiC-HF hinge (Zhao et al., 2023).
        Slic = "slic",
        /// Ada-DPO: the linear adaptive loss on `βh`.
        AdaDpo = "ada-dpo",
        /// Ada-DPO-Quad: the quadratic adaptive loss on `βh`.
        AdaDpoQuad = "ada-dpo-quad",
    }
}

/// Hyperparameters of a DPO-family loss.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DpoConfig {
    /// The loss. Default Ada-DPO.
    pub method: DpoMethod,
    /// β, the KL strength of eq. 11. Default 0.1 (the authors' trainer).
    pub beta: f64,
    /// ε, the assumed label-flip rate of cDPO and robust DPO, in [0, 0.5). Default 0.
    pub label_smoothing: f64,
    /// τ0, τmax, ρ0, the solver and the regulariser of Ada-DPO (the regulariser must be the
    /// method's: [`DpoConfig::with_method`] sets both). Default τ0 = 0.1,
    /// τmax = 5, ρ0 = 0.1, Newton K = 5 from τ = 1 (the paper's DPO runs).
    pub adaptive: AdaptiveConfig,
}

impl Default for DpoConfig {
    fn default() -> Self {
        DpoConfig {
            method: DpoMethod::AdaDpo,
            beta: 0.1,
            label_smoothing: 0.0,
            adaptive: AdaptiveConfig::default().with_solver(TauSolver::Newton { iters: 5, tau_init: 1.0 }),
        }
    }
}

/// A DPO-family hyperparameter outside its range.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DpoConfigError {
    /// β must be finite and positive.
    #[error("beta = {value} must be a finite number > 0")]
    Beta { value: f64 },
    /// ε must be in [0, 0.5).
    #[error("label_smoothing = {value} must be in [0, 0.5)")]
    LabelSmoothing { value: f64 },
    /// The adaptive part is invalid.
    #[error(transparent)]
    Adaptive(#[from] ConfigError),
}

/// A validated DPO-family loss.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DpoLoss {
    config: DpoConfig,
    adaptive: Option<AdaptiveLoss>,
}

/// The metrics the reference trainer logs, as batch means (τ per pair).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DpoMetrics {
    /// `rewards/chosen`: mean `β [log π(y_w) - log πref(y_w)]`.
    pub rewards_chosen: f64,
    /// `rewards/rejected`: mean `β [log π(y_l) - log πref(y_l)]`.
    pub rewards_rejected: f64,
    /// `rewards/margins`: mean `βh`.
    pub rewards_margins: f64,
    /// `rewards/accuracies`: share of pairs with chosen reward > rejected reward.
    pub rewards_accuracies: f64,
    /// The fit term alone: for Ada-DPO the mean `−τ log σ(βh/τ)` without the regulariser
    /// (what the authors' trainer logs as its loss); for the other methods the loss itself.
    pub loss_fit: f64,
    /// Per-pair τ (1 for the non-adaptive methods).
    pub tau: Vec<f64>,
}

impl DpoMethod {
    /// The regulariser this method trains with (`None` for the losses without τ).
    pub fn regularizer(self) -> Option<Regularizer> {
        match self {
            DpoMethod::AdaDpo => Some(Regularizer::Linear),
            DpoMethod::AdaDpoQuad => Some(Regularizer::Quadratic),
            _ => None,
        }
    }
}

impl DpoConfig {
    /// This config with `method`, and `adaptive.regularizer` the method's own, so the config
    /// states what the run trains (a config that contradicts its method fails
    /// [`DpoConfig::build`]).
    pub fn with_method(mut self, method: DpoMethod) -> Self {
        self.method = method;
        if let Some(r) = method.regularizer() {
            self.adaptive = self.adaptive.with_regularizer(r);
        }
        self
    }

    /// Validates into a [`DpoLoss`].
    ///
    /// # Errors
    /// A [`DpoConfigError`] naming the offending value.
    pub fn build(self) -> Result<DpoLoss, DpoConfigError> {
        if !(self.beta.is_finite() && self.beta > 0.0) {
            return Err(DpoConfigError::Beta { value: self.beta });
        }
        if !(self.label_smoothing >= 0.0 && self.label_smoothing < 0.5) {
            return Err(DpoConfigError::LabelSmoothing { value: self.label_smoothing });
        }
        let adaptive = self
            .method
            .regularizer()
            .map(|r| self.adaptive.build_for("loss.adaptive.regularizer", self.method.as_str(), r))
            .transpose()?;
        Ok(DpoLoss { config: self, adaptive })
    }
}

impl DpoLoss {
    /// The validated configuration.
    pub fn config(&self) -> &DpoConfig {
        &self.config
    }

    /// Whether the loss takes per-token average log-probabilities `log π(y|x) / |y|` instead
    /// of their sums: IPO, as TRL's `DPOTrainer` computes it (`loss_type="ipo"` divides the
    /// summed log-probabilities by the completion length). The caller divides both the policy's
    /// and the reference's log-probabilities by the response's token count.
    pub fn averages_logps(&self) -> bool {
        self.config.method == DpoMethod::Ipo
    }

    /// [`DpoLoss::forward`] on plain slices of summed log-probabilities (f64 on the CPU
    /// backend): the loss value and the metrics. For notebooks and checks, not training.
    ///
    /// # Panics
    /// If the four slices differ in length.
    pub fn forward_host(
        &self,
        policy_chosen: &[f64],
        policy_rejected: &[f64],
        reference_chosen: &[f64],
        reference_rejected: &[f64],
    ) -> (f64, DpoMetrics) {
        let n = policy_chosen.len();
        for (name, s) in [
            ("policy_rejected", policy_rejected),
            ("reference_chosen", reference_chosen),
            ("reference_rejected", reference_rejected),
        ] {
            assert_eq!(s.len(), n, "{name} has {} entries, policy_chosen {n}", s.len());
        }
        let device = burn::tensor::Device::flex();
        let t = |v: &[f64]| {
            Tensor::<1>::from_data(
                burn::tensor::TensorData::new(v.to_vec(), [n]),
                (&device, burn::tensor::DType::F64),
            )
        };
        let (loss, m) =
            self.forward(t(policy_chosen), t(policy_rejected), t(reference_chosen), t(reference_rejected));
        (to_host(&loss)[0], m)
    }

    /// The mean loss over a batch and its metrics.
    ///
    /// # Shapes
    /// - each input: `[N]` summed log-probabilities of the whole response; returns a `[1]` loss.
    pub fn forward(
        &self,
        policy_chosen: Tensor<1>,
        policy_rejected: Tensor<1>,
        reference_chosen: Tensor<1>,
        reference_rejected: Tensor<1>,
    ) -> (Tensor<1>, DpoMetrics) {
        let beta = self.config.beta;
        let eps = self.config.label_smoothing;
        let chosen = policy_chosen.sub(reference_chosen);
        let rejected = policy_rejected.sub(reference_rejected);
        let h = chosen.clone().sub(rejected.clone());
        let n = h.dims()[0];
        let mut tau = vec![1.0; n];
        let mut fit = None;
        let loss = match self.config.method {
            DpoMethod::Dpo => {
                let z = h.mul_scalar(beta);
                log_sigmoid(z.clone())
                    .mul_scalar(-(1.0 - eps))
                    .sub(log_sigmoid(z.neg()).mul_scalar(eps))
                    .mean()
            }
            DpoMethod::Robust => {
                let z = h.mul_scalar(beta);
                log_sigmoid(z.clone())
                    .mul_scalar(-(1.0 - eps))
                    .add(log_sigmoid(z.neg()).mul_scalar(eps))
                    .div_scalar(1.0 - 2.0 * eps)
                    .mean()
            }
            DpoMethod::Ipo => h.sub_scalar(1.0 / (2.0 * beta)).powi_scalar(2).mean(),
            DpoMethod::Slic => relu(h.mul_scalar(-beta).add_scalar(1.0)).mean(),
            DpoMethod::AdaDpo | DpoMethod::AdaDpoQuad => {
                let adaptive = self.adaptive.expect("adaptive methods carry an AdaptiveLoss");
                let d = h.mul_scalar(beta);
                let host = to_host(&d);
                let (loss, t) = adaptive.tensor_loss(d);
                let f: f64 = host
                    .iter()
                    .zip(&t)
                    .map(|(&d, &tau)| -tau * crate::loss::math::log_sigmoid(d / tau))
                    .sum();
                fit = Some(f / n.max(1) as f64);
                tau = t;
                loss
            }
        };
        let chosen = to_host(&chosen);
        let rejected = to_host(&rejected);
        let nf = n.max(1) as f64;
        let mean = |v: &[f64]| beta * v.iter().sum::<f64>() / nf;
        let metrics = DpoMetrics {
            rewards_chosen: mean(&chosen),
            rewards_rejected: mean(&rejected),
            rewards_margins: mean(&chosen) - mean(&rejected),
            rewards_accuracies: chosen.iter().zip(&rejected).filter(|(c, r)| c > r).count() as f64 / nf,
            loss_fit: fit.unwrap_or_else(|| to_host(&loss)[0]),
            tau,
        };
        (loss, metrics)
    }
}

#[cfg(test)]
mod tests {
    use burn::tensor::Device;

    use super::*;
    use crate::loss::{constant_like, math};

    fn t(values: &[f64], device: &Device) -> Tensor<1> {
        constant_like(values.to_vec(), &Tensor::<1>::zeros([1], device))
    }

    #[test]
    fn forward_host_at_the_reference_gives_ln2_and_tau0() {
        let lp = [-3.0, -7.5, -1.25];
        let dpo = DpoConfig { method: DpoMethod::Dpo, ..DpoConfig::default() }.build().unwrap();
        let (loss, m) = dpo.forward_host(&lp, &lp, &lp, &lp);
        assert!((loss - std::f64::consts::LN_2).abs() < 1e-12, "{loss}");
        assert_eq!(m.rewards_margins, 0.0);
        let ada = DpoConfig::default().build().unwrap();
        let (_, m) = ada.forward_host(&lp, &lp, &lp, &lp);
        assert!(m.tau.iter().all(|&t| (t - 0.1).abs() < 1e-12), "{:?}", m.tau);
    }

    /// Each method's loss equals its scalar formula at `h = (πc - rc) - (πr - rr)`.
    #[test]
    fn each_method_matches_its_formula() {
        let device = Device::flex();
        let (pc, pr, rc, rr) =
            ([-4.0, -9.0, -2.0], [-6.0, -3.0, -2.5], [-5.0, -8.0, -2.2], [-5.5, -4.0, -2.4]);
        let h: Vec<f64> = (0..3).map(|i| (pc[i] - rc[i]) - (pr[i] - rr[i])).collect();
        let (beta, eps) = (0.5, 0.1);
        let adaptive = AdaptiveConfig::default().with_solver(TauSolver::Exact);
        type Formula<'a> = Box<dyn Fn(f64) -> f64 + 'a>;
        let cases: [(DpoMethod, Formula); 6] = [
            (
                DpoMethod::Dpo,
                Box::new(|x| -(1.0 - eps) * math::log_sigmoid(beta * x) - eps * math::log_sigmoid(-beta * x)),
            ),
            (
                DpoMethod::Robust,
                Box::new(|x| {
                    (-(1.0 - eps) * math::log_sigmoid(beta * x) + eps * math::log_sigmoid(-beta * x))
                        / (1.0 - 2.0 * eps)
                }),
            ),
            (DpoMethod::Ipo, Box::new(|x| (x - 1.0 / (2.0 * beta)).powi(2))),
            (DpoMethod::Slic, Box::new(|x| (1.0 - beta * x).max(0.0))),
            (
                DpoMethod::AdaDpo,
                Box::new(|x| {
                    let l = adaptive.build().unwrap();
                    l.value(beta * x, l.solve(beta * x).tau)
                }),
            ),
            (
                DpoMethod::AdaDpoQuad,
                Box::new(|x| {
                    let l = adaptive.with_regularizer(Regularizer::Quadratic).build().unwrap();
                    l.value(beta * x, l.solve(beta * x).tau)
                }),
            ),
        ];
        for (method, formula) in cases {
            let loss = DpoConfig { method, beta, label_smoothing: eps, adaptive }
                .with_method(method)
                .build()
                .unwrap();
            let (l, m) = loss.forward(t(&pc, &device), t(&pr, &device), t(&rc, &device), t(&rr, &device));
            let want = h.iter().map(|&x| formula(x)).sum::<f64>() / 3.0;
            let got = to_host(&l)[0];
            assert!((got - want).abs() < 1e-5 * want.abs().max(1.0), "{method:?}: {got} vs {want}");
            assert_eq!(m.tau.len(), 3);
            // The fit term: the loss itself, or for the adaptive losses the loss without the
            // regulariser (ρ0 − ln 2) τ or ρ0 τ² − τ ln 2.
            let rho0 = adaptive.rho0;
            let reg = |t: f64| match method {
                DpoMethod::AdaDpo => (rho0 - std::f64::consts::LN_2) * t,
                DpoMethod::AdaDpoQuad => rho0 * t * t - std::f64::consts::LN_2 * t,
                _ => 0.0,
            };
            let want_fit = want - m.tau.iter().map(|&t| reg(t)).sum::<f64>() / 3.0;
            assert!((m.loss_fit - want_fit).abs() < 1e-5 * want_fit.abs().max(1.0), "{method:?} fit");
            assert_eq!(loss.averages_logps(), method == DpoMethod::Ipo);
        }
    }

    #[test]
    fn metrics_are_the_reference_trainers() {
        let device = Device::flex();
        let loss = DpoConfig { method: DpoMethod::Dpo, ..DpoConfig::default() }.build().unwrap();
        let (_, m) = loss.forward(
            t(&[-1.0, -2.0], &device),
            t(&[-3.0, -1.0], &device),
            t(&[-2.0, -2.0], &device),
            t(&[-2.0, -2.0], &device),
        );
        // chosen log-ratios (1, 0), rejected (-1, 1), β = 0.1.
        assert!((m.rewards_chosen - 0.05).abs() < 1e-7);
        assert!((m.rewards_rejected - 0.0).abs() < 1e-7);
        assert!((m.rewards_margins - 0.05).abs() < 1e-7);
        assert_eq!(m.rewards_accuracies, 0.5);
        assert_eq!(m.tau, vec![1.0, 1.0]);
    }

    #[test]
    fn invalid_beta_and_smoothing_are_named() {
        let e = DpoConfig { beta: 0.0, ..DpoConfig::default() }.build().unwrap_err();
        assert_eq!(e.to_string(), "beta = 0 must be a finite number > 0");
        let e = DpoConfig { label_smoothing: 0.5, ..DpoConfig::default() }.build().unwrap_err();
        assert!(e.to_string().contains("label_smoothing = 0.5"));
        let e = DpoConfig {
            adaptive: AdaptiveConfig { tau0: -1.0, ..AdaptiveConfig::default() },
            ..DpoConfig::default()
        }
        .build()
        .unwrap_err();
        assert!(e.to_string().contains("tau0 = -1"));
    }

    #[test]
    fn a_config_that_misstates_its_methods_regulariser_is_refused() {
        let quad = DpoConfig::default().with_method(DpoMethod::AdaDpoQuad);
        assert_eq!(quad.adaptive.regularizer, Regularizer::Quadratic);
        assert!(quad.build().is_ok());
        let wrong = DpoConfig { method: DpoMethod::AdaDpoQuad, ..DpoConfig::default() };
        let e = wrong.build().unwrap_err().to_string();
        assert!(
            e.contains("loss.adaptive.regularizer = \"linear\" contradicts method = \"ada-dpo-quad\"")
                && e.contains("expected loss.adaptive.regularizer = \"quadratic\""),
            "{e}"
        );
        // The losses without τ ignore the adaptive block.
        assert!(DpoConfig { method: DpoMethod::Ipo, ..quad }.build().is_ok());
    }
}
