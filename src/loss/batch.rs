//! Batch API over slices: solve τ for every pair, then the mean loss with τ detached (eq. 6).

use super::AdaptiveLoss;
use super::config::{Regularizer, TauSolver};
use super::kernels;

/// Mean loss over a batch and what a training loop needs from it.
#[derive(Clone, Debug, PartialEq)]
pub struct BatchLoss {
    /// `L = (1/N) Σᵢ ℓ(dᵢ, τᵢ)` (eq. 6).
    pub loss: f64,
    /// `∂L/∂dᵢ = -σ(-dᵢ/τᵢ) / N`, with every τᵢ held fixed.
    pub grad: Vec<f64>,
    /// The per-pair τᵢ.
    pub tau: Vec<f64>,
}

impl AdaptiveLoss {
    /// Writes the configured solver's τ for every `d[i]` into `tau[i]`.
    ///
    /// The hot path: branch-free, vectorised loops with no per-pair reports (use
    /// [`AdaptiveLoss::solve`] for those). Results are bit-identical to [`AdaptiveLoss::solve`].
    ///
    /// # Panics
    /// If the slices differ in length.
    pub fn solve_batch(&self, d: &[f64], tau: &mut [f64]) {
        assert_eq!(
            d.len(),
            tau.len(),
            "solve_batch: {} reward differences but {} τ slots",
            d.len(),
            tau.len()
        );
        let (lo, hi) = self.domain();
        match (self.config().solver, self.config().regularizer) {
            (TauSolver::Exact, Regularizer::Linear) => {
                let c = self.active_logit().expect("linear form has c(ρ0)");
                for (t, &x) in tau.iter_mut().zip(d) {
                    *t = (x.abs() / c).max(lo).min(hi);
                }
            }
            (TauSolver::Exact, Regularizer::Quadratic) => {
                for (t, &x) in tau.iter_mut().zip(d) {
                    *t = self.solve_exact(x).tau;
                }
            }
            (TauSolver::Newton { iters, tau_init }, regularizer) => {
                let start = tau_init.max(lo).min(hi);
                let p = self.step_params();
                match regularizer {
                    Regularizer::Linear => kernels::newton_batch::<false>(p, iters, start, d, tau),
                    Regularizer::Quadratic => kernels::newton_batch::<true>(p, iters, start, d, tau),
                }
            }
        }
    }

    /// Solves τ for each pair, then returns the mean loss and its gradient in each `d`.
    ///
    /// Only `-σ(-dᵢ/τᵢ)/N` reaches the model: τ is a constant of the backward pass. At an
    /// interior exact τ* this is also the total derivative (envelope theorem).
    pub fn batch_loss(&self, d: &[f64]) -> BatchLoss {
        let mut tau = vec![0.0; d.len()];
        self.solve_batch(d, &mut tau);
        let n = d.len().max(1) as f64;
        let loss = d.iter().zip(&tau).map(|(&x, &t)| self.value(x, t)).sum::<f64>() / n;
        let grad = d.iter().zip(&tau).map(|(&x, &t)| self.grad_d(x, t) / n).collect();
        BatchLoss { loss, grad, tau }
    }
}
