//! What each PPO update records (CleanRL / SB3 names), the rows of a run's `updates.parquet`.

use serde::{Deserialize, Serialize};

/// Logged after every update (CleanRL / SB3 names in the docs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UpdateMetrics {
    /// Timesteps so far.
    pub timesteps: usize,
    /// `charts/episodic_return`: mean true return of episodes finished in this rollout (NaN if none).
    #[serde(with = "crate::store::nan_as_null")]
    pub episodic_return: f64,
    /// `charts/episodic_length`.
    #[serde(with = "crate::store::nan_as_null")]
    pub episodic_length: f64,
    /// `losses/policy_loss` (mean over minibatches).
    #[serde(with = "crate::store::nan_as_null")]
    pub policy_loss: f64,
    /// `losses/value_loss`.
    #[serde(with = "crate::store::nan_as_null")]
    pub value_loss: f64,
    /// `losses/entropy`.
    #[serde(with = "crate::store::nan_as_null")]
    pub entropy: f64,
    /// `losses/approx_kl`: mean `(r - 1) - log r` over the minibatches of the update's last
    /// epoch (SB3's `train/approx_kl`).
    #[serde(with = "crate::store::nan_as_null")]
    pub approx_kl: f64,
    /// `losses/clipfrac`: share of samples with `|r - 1| > ε` (all epochs).
    #[serde(with = "crate::store::nan_as_null")]
    pub clip_fraction: f64,
    /// `losses/explained_variance` of the rollout's values.
    #[serde(with = "crate::store::nan_as_null")]
    pub explained_variance: f64,
    /// `charts/learning_rate`.
    #[serde(with = "crate::store::nan_as_null")]
    pub learning_rate: f64,
    /// `charts/SPS`: training timesteps per second (evaluation excluded).
    #[serde(with = "crate::store::nan_as_null")]
    pub sps: f64,
    /// `losses/approx_kl` of the first minibatch of the first epoch (0: ratio exactly 1).
    #[serde(with = "crate::store::nan_as_null")]
    pub first_minibatch_kl: f64,
}
