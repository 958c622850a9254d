//! The actor-critic of Stable-Baselines3's `MlpPolicy` for continuous actions: separate actor
//! and critic MLPs (64-64, tanh), orthogonal init (gains √2 hidden, 0.01 action head, 1.0 value
//! head), a state-independent log-std initialised to 0, a diagonal Gaussian policy.

use std::f32::consts::PI;

use serde::{Deserialize, Serialize};

use crate::nn::{Cache, Mlp};
use crate::rng::Rng;

/// Actor, critic and log-std, with all parameters in one flat view for Adam.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActorCritic {
    /// Mean of the Gaussian: obs → 64 → 64 → act.
    pub actor: Mlp,
    /// Value: obs → 64 → 64 → 1.
    pub critic: Mlp,
    /// log σ per action dimension.
    pub log_std: Vec<f32>,
}

/// `log N(a; μ, σ²)` summed over dimensions: `Σ_j -(a_j-μ_j)²/(2σ_j²) - log σ_j - ½ log 2π`.
pub fn gaussian_log_prob(a: &[f32], mean: &[f32], log_std: &[f32]) -> f32 {
    a.iter()
        .zip(mean)
        .zip(log_std)
        .map(|((&x, &m), &ls)| {
            let z = (x - m) * (-ls).exp();
            -0.5 * z * z - ls - 0.5 * (2.0 * PI).ln()
        })
        .sum()
}

/// Entropy of the diagonal Gaussian: `Σ_j log σ_j + ½ log(2πe)`.
pub fn gaussian_entropy(log_std: &[f32]) -> f32 {
    log_std.iter().map(|&ls| ls + 0.5 * (2.0 * PI * std::f32::consts::E).ln()).sum()
}

impl ActorCritic {
    /// SB3's initialisation for `obs_dim → act_dim`.
    pub fn new(obs_dim: usize, act_dim: usize, hidden: usize, rng: &mut Rng) -> Self {
        let g = 2f32.sqrt();
        ActorCritic {
            actor: Mlp::orthogonal(&[obs_dim, hidden, hidden, act_dim], g, 0.01, rng),
            critic: Mlp::orthogonal(&[obs_dim, hidden, hidden, 1], g, 1.0, rng),
            log_std: vec![0.0; act_dim],
        }
    }

    /// Number of parameters (actor, then log-std, then critic).
    pub fn num_params(&self) -> usize {
        self.actor.params.len() + self.log_std.len() + self.critic.params.len()
    }

    /// Copies all parameters into `out` (actor, log-std, critic).
    pub fn flat(&self) -> Vec<f32> {
        let mut v = Vec::with_capacity(self.num_params());
        v.extend(&self.actor.params);
        v.extend(&self.log_std);
        v.extend(&self.critic.params);
        v
    }

    /// The deterministic action (the mean, clipped to [-1, 1]) for one observation, as in
    /// evaluation.
    pub fn act_deterministic(&self, obs: &[f64]) -> Vec<f64> {
        let x = ndarray::Array2::from_shape_fn((1, obs.len()), |(_, k)| obs[k] as f32);
        let mut cache = Cache::default();
        self.actor.forward(x.view(), &mut cache);
        cache.output().iter().map(|&m| (m as f64).clamp(-1.0, 1.0)).collect()
    }

    /// Means and values of a batch of observations.
    pub fn forward(&self, obs: ndarray::ArrayView2<'_, f32>, actor: &mut Cache, critic: &mut Cache) {
        self.actor.forward(obs, actor);
        self.critic.forward(obs, critic);
    }
}
