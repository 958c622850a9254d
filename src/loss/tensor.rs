//! The batch losses on burn tensors, for models trained with autodiff.
//!
//! τ is solved on the host in f64 from a detached copy of `d`, then enters the graph as a
//! constant, so the backward pass carries exactly `∂L/∂dᵢ = -σ(-dᵢ/τᵢ)/N`.

use std::f64::consts::LN_2;

use burn::tensor::activation::log_sigmoid;
use burn::tensor::{Tensor, TensorData};

use super::AdaptiveLoss;
use super::config::Regularizer;

/// Reads a rank-1 tensor into host f64 values (detached; no gradient flows through this).
pub fn to_host(t: &Tensor<1>) -> Vec<f64> {
    t.to_data_as::<f64>().try_to_vec::<f64>().expect("an f64 tensor reads back as f64")
}

/// A rank-1 constant tensor with the dtype and device of `like`.
pub fn constant_like(values: Vec<f64>, like: &Tensor<1>) -> Tensor<1> {
    let n = values.len();
    Tensor::from_data(TensorData::new(values, [n]), (&like.device(), like.dtype()))
}

/// Mean Bradley–Terry loss `(1/N) Σ -log σ(dᵢ)` of a `[N]` tensor of reward differences.
pub fn bradley_terry_mean(d: Tensor<1>) -> Tensor<1> {
    log_sigmoid(d).neg().mean()
}

impl AdaptiveLoss {
    /// The mean adaptive loss (eq. 6 or 12) of a `[N]` tensor of reward differences, and the τᵢ.
    ///
    /// # Shapes
    /// - `d`: `[N]`, returns a `[1]` loss and N values of τ.
    pub fn tensor_loss(&self, d: Tensor<1>) -> (Tensor<1>, Vec<f64>) {
        let host = to_host(&d);
        let mut tau = vec![0.0; host.len()];
        self.solve_batch(&host, &mut tau);
        let rho0 = self.config().rho0;
        let reg: Vec<f64> = match self.config().regularizer {
            Regularizer::Linear => tau.iter().map(|&t| (rho0 - LN_2) * t).collect(),
            Regularizer::Quadratic => tau.iter().map(|&t| rho0 * t * t - LN_2 * t).collect(),
        };
        let tau_t = constant_like(tau.clone(), &d);
        let reg_t = constant_like(reg, &d);
        let fit = log_sigmoid(d.div(tau_t.clone())).mul(tau_t).neg();
        (fit.add(reg_t).mean(), tau)
    }
}

#[cfg(test)]
mod tests {
    use burn::tensor::Device;

    use super::*;
    use crate::loss::{AdaptiveConfig, TauSolver};

    /// Protects the detached-τ contract: autodiff's gradient is `-σ(-d/τ)/N`, nothing more.
    #[test]
    fn autodiff_gradient_is_minus_sigmoid_of_minus_d_over_tau() {
        let device = Device::flex().autodiff();
        let values = vec![-3.0, -0.4, 0.0, 0.3, 1.7, 6.0, 40.0];
        for config in [
            AdaptiveConfig::default(),
            AdaptiveConfig::default().with_solver(TauSolver::Exact),
            AdaptiveConfig { rho0: 0.5, ..AdaptiveConfig::default() }
                .with_regularizer(Regularizer::Quadratic)
                .with_solver(TauSolver::Exact),
        ] {
            let loss = config.build().unwrap();
            let d = constant_like(values.clone(), &Tensor::<1>::zeros([1], &device)).require_grad();
            let (l, tau) = loss.tensor_loss(d.clone());
            let grads = l.clone().backward();
            let got = to_host(&d.grad(&grads).unwrap());
            let values = to_host(&d); // as stored in the tensor's dtype
            let host = loss.batch_loss(&values);
            assert_eq!(tau, host.tau);
            let lv = to_host(&l)[0];
            assert!((lv - host.loss).abs() < 1e-5 * host.loss.abs().max(1.0), "{lv} vs {}", host.loss);
            for (i, (&g, &want)) in got.iter().zip(&host.grad).enumerate() {
                let formula = -crate::loss::math::sigmoid(-values[i] / tau[i]) / values.len() as f64;
                assert!((want - formula).abs() < 1e-15);
                assert!((g - want).abs() < 1e-6, "pair {i}: autodiff {g} vs formula {want}");
            }
        }
    }

    #[test]
    fn bradley_terry_mean_matches_scalar_loss() {
        let device = Device::flex();
        let values = vec![-2.0, 0.0, 3.0];
        let d = constant_like(values.clone(), &Tensor::<1>::zeros([1], &device));
        let want = values.iter().map(|&x| crate::loss::bradley_terry(x)).sum::<f64>() / 3.0;
        assert!((to_host(&bradley_terry_mean(d))[0] - want).abs() < 1e-6);
    }
}
