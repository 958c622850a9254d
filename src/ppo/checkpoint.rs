//! A training run's checkpoint: everything needed to continue exactly where it stopped, and
//! the check that it belongs to the run being resumed.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::config::PpoConfig;
use super::eval::{EvalMetrics, PendingEval};
use super::metrics::UpdateMetrics;
use super::policy::ActorCritic;
use super::state::{Episode, RunState};
use crate::nn::Adam;
use crate::rng::Rng;
use crate::store::{StoreError, file, read_json};

/// Everything needed to continue a run exactly where it stopped, taken after an update.
///
/// The environment is restored by replaying: its episode's reset seed and the actions taken
/// since, which reproduce its state bit for bit (the simulation is deterministic).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// The run's configuration.
    pub config: PpoConfig,
    /// Timesteps done.
    pub timesteps: usize,
    /// Next evaluation's timestep.
    pub next_eval: usize,
    /// Training wall-clock seconds so far (for SPS).
    pub train_seconds: f64,
    /// Policy weights.
    pub policy: ActorCritic,
    /// Optimiser state.
    pub adam: Adam,
    /// The trainer's random stream.
    pub rng: Rng,
    /// Reset seed of the current episode.
    pub episode_seed: u64,
    /// Actions (clipped, as given to the env) since that reset.
    pub episode_actions: Vec<Vec<f64>>,
    /// Return and length of the current episode so far.
    pub episode_return: f64,
    /// Length of the current episode so far.
    pub episode_length: usize,
    /// Metrics so far.
    pub updates: Vec<UpdateMetrics>,
    /// Evaluations so far.
    pub evals: Vec<EvalMetrics>,
    /// The reward source's state ([`super::RewardSource::save_state`]).
    #[serde(default)]
    pub reward_source: serde_json::Value,
    /// Evaluations submitted to the evaluation thread and not finished at the checkpoint;
    /// a resumed run evaluates them first.
    #[serde(default)]
    pub pending_evals: Vec<PendingEval>,
}

impl Checkpoint {
    /// The checkpoint of a run of `config` in `state` after an update, with the reward source's
    /// state and the evaluations still pending on the evaluation thread.
    pub fn capture(
        config: &PpoConfig,
        state: &RunState,
        reward_source: serde_json::Value,
        pending_evals: Vec<PendingEval>,
    ) -> Self {
        Checkpoint {
            config: config.clone(),
            timesteps: state.timesteps,
            next_eval: state.next_eval,
            train_seconds: state.train_seconds,
            policy: state.policy.clone(),
            adam: state.adam.clone(),
            rng: state.rng.clone(),
            episode_seed: state.episode.seed,
            episode_actions: state.episode.actions.clone(),
            episode_return: state.episode.ret,
            episode_length: state.episode.len,
            updates: state.updates.clone(),
            evals: state.evals.clone(),
            reward_source,
            pending_evals,
        }
    }

    /// The run state this checkpoint continues, the reward source's state, and the evaluations
    /// to finish first (the inverse of [`Checkpoint::capture`]).
    pub fn into_state(self) -> (RunState, serde_json::Value, Vec<PendingEval>) {
        let state = RunState {
            rng: self.rng,
            policy: self.policy,
            adam: self.adam,
            timesteps: self.timesteps,
            next_eval: self.next_eval,
            train_seconds: self.train_seconds,
            episode: Episode {
                seed: self.episode_seed,
                actions: self.episode_actions,
                ret: self.episode_return,
                len: self.episode_length,
            },
            updates: self.updates,
            evals: self.evals,
        };
        (state, self.reward_source, self.pending_evals)
    }
}

impl Checkpoint {
    /// Reads the checkpoint of the run directory `dir` ([`file::CHECKPOINT`]).
    ///
    /// An Ant checkpoint whose config has no `sim` predates the field: its run was made on the
    /// first model (`motor-only-ankles`), while a missing key now reads as the current one, so
    /// resuming it would switch simulators mid-run. It is refused (the cheetah and the Hopper
    /// are the same on both models).
    ///
    /// # Errors
    /// The file is missing, does not hold a checkpoint, or is such an Ant checkpoint.
    pub fn read(dir: &Path) -> Result<Self, ResumeError> {
        let path = dir.join(file::CHECKPOINT);
        let raw: serde_json::Value = read_json(&path, "a checkpoint")?;
        let config = &raw["config"];
        if config.get("sim").is_none() && config["env"] == crate::envs::EnvName::Ant.as_str() {
            return Err(StoreError::Invalid {
                path,
                message: format!(
                    "this Ant checkpoint predates `sim`, so its run was made on the first model (`{}`); \
                     resuming it on the model its config now means (`{}`) would switch simulators mid-run. \
                     Start the run afresh, or finish it on the first model: add `\"sim\": \"{0}\"` to the \
                     checkpoint's `config` and `sim = \"{0}\"` to `[ppo]` in its config.toml",
                    crate::envs::Sim::MotorOnlyAnkles.as_str(),
                    crate::envs::Sim::default().as_str()
                ),
            }
            .into());
        }
        serde_json::from_value(raw).map_err(|e| {
            StoreError::Invalid { path: path.clone(), message: format!("not a checkpoint: {e}") }.into()
        })
    }

    /// Checks that this checkpoint was made with `config`, but for `total_timesteps` (a
    /// resumed run may go further than the one that saved it).
    ///
    /// # Errors
    /// [`ResumeError::Settings`], carrying the checkpoint's settings.
    pub fn verify(&self, config: &PpoConfig) -> Result<(), ResumeError> {
        let same = PpoConfig { total_timesteps: config.total_timesteps, ..self.config.clone() };
        if &same == config {
            Ok(())
        } else {
            Err(ResumeError::Settings { saved: Box::new(self.config.clone()) })
        }
    }
}

/// Why a run cannot continue from a checkpoint.
#[derive(Debug, thiserror::Error)]
pub enum ResumeError {
    /// The checkpoint cannot be read.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// The checkpoint was made with other PPO settings (`saved`).
    #[error("the checkpoint was made with other PPO settings: {saved:?}")]
    Settings {
        /// The checkpoint's settings.
        saved: Box<PpoConfig>,
    },
    /// The reward source's saved state does not fit the current reward source.
    #[error("the checkpoint's reward source does not fit this run: {0}")]
    RewardSource(String),
}
