//! Adam (Kingma & Ba 2015) on a flat parameter vector, as PyTorch implements it, and global
//! gradient-norm clipping (`clip_grad_norm_`).

use serde::{Deserialize, Serialize};

/// Adam's state and hyperparameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Adam {
    /// Learning rate.
    pub lr: f32,
    /// β1. Default 0.9.
    pub beta1: f32,
    /// β2. Default 0.999.
    pub beta2: f32,
    /// ε. PPO (SB3) uses 1e-5.
    pub eps: f32,
    m: Vec<f32>,
    v: Vec<f32>,
    t: u32,
}

impl Adam {
    /// Adam for `n` parameters.
    pub fn new(n: usize, lr: f32, eps: f32) -> Self {
        Adam { lr, beta1: 0.9, beta2: 0.999, eps, m: vec![0.0; n], v: vec![0.0; n], t: 0 }
    }

    /// One step: `p ← p - lr · m̂ / (√v̂ + ε)`.
    pub fn step(&mut self, params: &mut [f32], grad: &[f32]) {
        assert_eq!(params.len(), self.m.len());
        self.t += 1;
        let (b1, b2) = (self.beta1, self.beta2);
        let bc1 = 1.0 - b1.powi(self.t as i32);
        let bc2 = 1.0 - b2.powi(self.t as i32);
        let step = self.lr / bc1;
        let bc2_sqrt = bc2.sqrt();
        for (((p, &g), m), v) in params.iter_mut().zip(grad).zip(&mut self.m).zip(&mut self.v) {
            *m = b1 * *m + (1.0 - b1) * g;
            *v = b2 * *v + (1.0 - b2) * g * g;
            *p -= step * *m / ((*v).sqrt() / bc2_sqrt + self.eps);
        }
    }
}

/// Scales `grads` (all parameter groups together) so their global L2 norm is at most
/// `max_norm`; returns the norm before clipping.
pub fn clip_grad_norm(grads: &mut [&mut [f32]], max_norm: f32) -> f32 {
    let total =
        grads.iter().flat_map(|g| g.iter()).map(|&x| (x as f64) * (x as f64)).sum::<f64>().sqrt() as f32;
    let coef = max_norm / (total + 1e-6);
    if coef < 1.0 {
        for g in grads.iter_mut() {
            g.iter_mut().for_each(|x| *x *= coef);
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_adam_step_moves_each_parameter_by_lr() {
        // With bias correction, step 1 is lr · g / (|g| + ε') ≈ lr · sign(g).
        let mut p = vec![1.0f32, -2.0, 0.5];
        let mut adam = Adam::new(3, 0.1, 1e-8);
        adam.step(&mut p, &[3.0, -0.5, 1e-3]);
        assert!((p[0] - 0.9).abs() < 1e-6 && (p[1] + 1.9).abs() < 1e-6 && (p[2] - 0.4).abs() < 1e-4, "{p:?}");
    }

    #[test]
    fn clipping_caps_the_global_norm() {
        let (mut a, mut b) = (vec![3.0f32, 0.0], vec![4.0f32]);
        let n = clip_grad_norm(&mut [&mut a, &mut b], 0.5);
        assert!((n - 5.0).abs() < 1e-6);
        let after = (a[0] * a[0] + b[0] * b[0]).sqrt();
        assert!((after - 0.5).abs() < 1e-5);
        let mut c = vec![0.1f32];
        clip_grad_norm(&mut [&mut c], 0.5);
        assert_eq!(c, vec![0.1]);
    }
}
