//! PPO's settings, one home: every hyperparameter with its default (Stable-Baselines3's, the
//! paper's Table 7) written once, in its field's doc.

use serde::{Deserialize, Serialize};

use crate::envs::{EnvName, Sim};

/// PPO hyperparameters; defaults are Stable-Baselines3's (paper Table 7).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PpoConfig {
    /// Task. Default Hopper.
    pub env: EnvName,
    /// The version of the rapier model the task runs on (train and evaluation envs alike).
    /// Default the current one, [`Sim::BulletAnkles`]; runs made on the first model say
    /// `motor-only-ankles`.
    pub sim: Sim,
    /// Training timesteps. Default 1,000,000.
    pub total_timesteps: usize,
    /// Seed of the policy's initialisation, actions, minibatches and env resets. Default 0.
    pub seed: u64,
    /// Steps per rollout (`n_steps`, one env). Default 2048.
    pub n_steps: usize,
    /// Minibatch size. Default 64.
    pub batch_size: usize,
    /// Passes over each rollout. Default 10.
    pub n_epochs: usize,
    /// Adam learning rate (constant). Default 3e-4.
    pub learning_rate: f32,
    /// Adam ε. Default 1e-5.
    pub adam_eps: f32,
    /// Discount γ. Default 0.99.
    pub gamma: f64,
    /// GAE λ. Default 0.95.
    pub gae_lambda: f64,
    /// Clip range ε of the surrogate. Default 0.2.
    pub clip_range: f32,
    /// Entropy coefficient. Default 0.
    pub ent_coef: f32,
    /// Value-loss coefficient. Default 0.5.
    pub vf_coef: f32,
    /// Global gradient-norm clip. Default 0.5.
    pub max_grad_norm: f32,
    /// Hidden width of actor and critic. Default 64.
    pub hidden: usize,
    /// Evaluate every this many timesteps (0: never). Default 10,000.
    pub eval_every: usize,
    /// Deterministic evaluation episodes, run side by side. Default 20.
    pub eval_episodes: usize,
    /// Beyond the paper: after training, one more deterministic evaluation of the final policy
    /// with this many episodes, from reset seeds of its own, written to `final_eval.json`
    /// (every episode's return and length), for a protocol that evaluates lightly during
    /// training and more at the end (the hop-rate comparison: 10 episodes every 50k, 20
    /// at the end). 0: none. Default 0.
    pub final_eval_episodes: usize,
    /// Beyond the paper: train on a fixed horizon, the episode never terminating on a fall
    /// (only at the time limit), as Christiano et al.'s code and `imitation` recommend for
    /// learned rewards. Evaluation keeps the env's termination. Default false.
    pub fixed_horizon: bool,
    /// Beyond the paper: a constant `c` subtracted from every step's learning reward (after
    /// the reward source, before the truncation bootstrap), to measure what an offset alone
    /// does. Default 0.
    pub reward_offset: f64,
}

impl Default for PpoConfig {
    fn default() -> Self {
        PpoConfig {
            env: EnvName::Hopper,
            sim: Sim::default(),
            total_timesteps: 1_000_000,
            seed: 0,
            n_steps: 2048,
            batch_size: 64,
            n_epochs: 10,
            learning_rate: 3e-4,
            adam_eps: 1e-5,
            gamma: 0.99,
            gae_lambda: 0.95,
            clip_range: 0.2,
            ent_coef: 0.0,
            vf_coef: 0.5,
            max_grad_norm: 0.5,
            hidden: 64,
            eval_every: 10_000,
            eval_episodes: 20,
            final_eval_episodes: 0,
            fixed_horizon: false,
            reward_offset: 0.0,
        }
    }
}

impl PpoConfig {
    /// Checks every setting, naming the first bad one (a `batch_size` of 0, say, instead of a
    /// panic deep inside the update).
    ///
    /// # Errors
    /// The offending key, its value and what was expected.
    pub fn validate(&self) -> Result<(), crate::loss::ConfigError> {
        use crate::loss::ConfigError::{NonFinite, OutOfRange};
        let at_least_one = |name, v: usize| {
            if v == 0 { Err(OutOfRange { name, value: 0.0, expected: "an integer >= 1" }) } else { Ok(()) }
        };
        at_least_one("ppo.n_steps", self.n_steps)?;
        at_least_one("ppo.batch_size", self.batch_size)?;
        at_least_one("ppo.n_epochs", self.n_epochs)?;
        at_least_one("ppo.hidden", self.hidden)?;
        if self.eval_every > 0 {
            at_least_one("ppo.eval_episodes", self.eval_episodes)?;
        }
        let floats: [(&'static str, f64); 9] = [
            ("ppo.learning_rate", self.learning_rate as f64),
            ("ppo.adam_eps", self.adam_eps as f64),
            ("ppo.gamma", self.gamma),
            ("ppo.gae_lambda", self.gae_lambda),
            ("ppo.clip_range", self.clip_range as f64),
            ("ppo.ent_coef", self.ent_coef as f64),
            ("ppo.vf_coef", self.vf_coef as f64),
            ("ppo.max_grad_norm", self.max_grad_norm as f64),
            ("ppo.reward_offset", self.reward_offset),
        ];
        for (name, value) in floats {
            if !value.is_finite() {
                return Err(NonFinite { name, value });
            }
        }
        let positive = [
            ("ppo.learning_rate", self.learning_rate as f64),
            ("ppo.adam_eps", self.adam_eps as f64),
            ("ppo.clip_range", self.clip_range as f64),
            ("ppo.max_grad_norm", self.max_grad_norm as f64),
        ];
        for (name, value) in positive {
            if value <= 0.0 {
                return Err(OutOfRange { name, value, expected: "a number > 0" });
            }
        }
        for (name, value) in [("ppo.gamma", self.gamma), ("ppo.gae_lambda", self.gae_lambda)] {
            if !(0.0..=1.0).contains(&value) {
                return Err(OutOfRange { name, value, expected: "a number in [0, 1]" });
            }
        }
        if self.vf_coef < 0.0 {
            return Err(OutOfRange {
                name: "ppo.vf_coef",
                value: self.vf_coef as f64,
                expected: "a number >= 0",
            });
        }
        Ok(())
    }
}
