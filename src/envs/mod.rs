//! Locomotion environments on rapier3d to PyBullet's definitions (Section 5.1; SPEC §2):
//! HalfCheetah, Ant and Hopper, with the PyBullet observation, reward terms, alive and
//! termination rules, a 1000-step time limit kept apart from termination, and a vector of
//! environments with auto-reset.
//!
//! ```
//! use adapref::envs::{Env, EnvName, make};
//! let mut env = make(EnvName::Hopper);
//! let obs = env.reset(Some(0));
//! assert_eq!(obs.len(), 15);
//! let step = env.step(&[0.0; 3]).unwrap();
//! assert!(step.reward.is_finite());
//! ```

mod locomotion;
pub mod parity;
mod physics;
mod random_search;
pub mod robots;
mod runner;
mod server;

use crate::ident::identity;
use serde::{Deserialize, Serialize};

pub use locomotion::{BULLET_DAMPING, Locomotion, Snapshot};
pub use physics::{AxisModel, CHEETAH_SOLVER_ITERATIONS, Physics, Sim};
pub use random_search::{ArsConfig, LearnabilityReport, learnability};
pub use runner::{ActionsError, CheckPolicy, RunReport, parse_actions, run_actions, run_policy};
pub use server::{ServeError, serve};

/// Environment step length, s: 4 PyBullet substeps of 0.0165/4.
pub const DT: f64 = 0.0165;
/// Time limit, steps per episode.
pub const MAX_EPISODE_STEPS: usize = 1000;
/// Bound of every observation entry (PyBullet clips to ±5).
pub const OBS_CLIP: f64 = 5.0;

identity! {
    /// The three tasks.
    pub enum EnvName: "task" {
        /// PyBullet HalfCheetahBulletEnv: obs 26, act 6, never terminates.
        HalfCheetah = "half-cheetah",
        /// PyBullet AntBulletEnv: obs 28, act 8.
        Ant = "ant",
        /// PyBullet HopperBulletEnv: obs 15, act 3.
        Hopper = "hopper",
    }
}

impl EnvName {
    /// The robot definition.
    pub fn robot(self) -> robots::Robot {
        match self {
            EnvName::HalfCheetah => robots::half_cheetah(),
            EnvName::Ant => robots::ant(),
            EnvName::Hopper => robots::hopper(),
        }
    }
}

/// A new environment of the named task on the current model ([`Sim::default`]).
pub fn make(name: EnvName) -> Locomotion {
    make_on(name, Sim::default())
}

/// A new environment of the named task on the model `sim` (a run's `ppo.sim`).
pub fn make_on(name: EnvName, sim: Sim) -> Locomotion {
    Locomotion::with_physics(name.robot(), sim.physics_for(name))
}

/// Observation and action spaces.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnvSpec {
    /// Task name.
    pub name: String,
    /// Observation length.
    pub obs_dim: usize,
    /// Action length.
    pub act_dim: usize,
    /// Every action entry is meant to lie in `[act_low, act_high]` (torque = max · clip(a, -1, 1)).
    pub act_low: f64,
    /// Upper action bound.
    pub act_high: f64,
    /// Observations lie in `[-obs_clip, obs_clip]`.
    pub obs_clip: f64,
    /// Steps before truncation.
    pub max_episode_steps: usize,
}

/// PyBullet's per-step reward terms; the reward is their sum.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RewardTerms {
    /// +1 while the alive condition holds, -1 otherwise.
    pub alive: f64,
    /// Decrease of the distance to the target (x = 1000) divided by the step length.
    pub progress: f64,
    /// `-2.0 · mean|a · 0.1 q̇| - 0.1 · mean(a²)`.
    pub electricity: f64,
    /// `-0.1 · #(|q_scaled| > 0.99)`.
    pub joints_at_limit: f64,
}

impl RewardTerms {
    /// The reward: the sum of the terms.
    pub fn total(&self) -> f64 {
        self.alive + self.progress + self.electricity + self.joints_at_limit
    }

    /// Each term divided by `steps` (at least 1): the mean per step of a running sum.
    pub fn per_step(self, steps: usize) -> RewardTerms {
        let n = steps.max(1) as f64;
        RewardTerms {
            alive: self.alive / n,
            progress: self.progress / n,
            electricity: self.electricity / n,
            joints_at_limit: self.joints_at_limit / n,
        }
    }
}

impl std::ops::AddAssign for RewardTerms {
    fn add_assign(&mut self, t: RewardTerms) {
        self.alive += t.alive;
        self.progress += t.progress;
        self.electricity += t.electricity;
        self.joints_at_limit += t.joints_at_limit;
    }
}

/// What one step returns.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The next observation.
    pub obs: Vec<f64>,
    /// The true reward (sum of `terms`).
    pub reward: f64,
    /// Its terms, for logging.
    pub terms: RewardTerms,
    /// The episode ended in a terminal state (no bootstrapping).
    pub terminated: bool,
    /// The episode hit the time limit (bootstrap from `obs`).
    pub truncated: bool,
    /// The simulation produced a non-finite state; the episode is `terminated` (PyBullet:
    /// `done = True` on a non-finite state) and `obs` and the reward terms are zeroed where
    /// they were not finite.
    pub diverged: bool,
}

/// A bad call to an environment.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EnvError {
    /// The action has the wrong length.
    #[error("action has {got} entries; {env} expects {expected}")]
    ActionLength { env: String, expected: usize, got: usize },
    /// An action entry is NaN or infinite.
    #[error("action[{index}] = {value} is not finite")]
    ActionNotFinite { index: usize, value: f64 },
    /// `step` after the episode ended, without `reset`.
    #[error("the episode has ended (terminated or truncated); call reset before step")]
    EpisodeOver,
}

/// A reinforcement-learning environment, gymnasium style.
pub trait Env {
    /// Spaces and limits.
    fn spec(&self) -> &EnvSpec;
    /// Starts an episode; `Some(seed)` reseeds the reset noise, `None` continues the stream.
    fn reset(&mut self, seed: Option<u64>) -> Vec<f64>;
    /// Applies an action for one step.
    ///
    /// # Errors
    /// [`EnvError`] for a wrong-length or non-finite action, or a step after the episode ended.
    fn step(&mut self, action: &[f64]) -> Result<Step, EnvError>;
}
