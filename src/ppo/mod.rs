//! PPO with Stable-Baselines3's defaults (paper Table 7; SPEC §2 "PPO"), on the hand-written
//! networks of [`crate::nn`].
//!
//! - [`gae`]: the rollout buffer's advantages and returns; [`bootstrap_truncation`].
//! - [`ActorCritic`]: separate 64-64 tanh actor and critic, orthogonal init, state-independent
//!   log-std, diagonal Gaussian.
//! - [`ppo_loss`]: the clipped surrogate, value and entropy terms and their gradient.
//! - [`Evaluator`]: deterministic evaluation, inline or on a second thread.
//! - [`train`]: rollout → [`RewardSource::relabel`] → truncation bootstrap → GAE → clipped
//!   surrogate updates; deterministic evaluation every `eval_every` timesteps.

mod buffer;
mod checkpoint;
mod config;
mod eval;
mod loss;
mod metrics;
mod policy;
mod run;
mod state;
mod train;

pub use buffer::{bootstrap_truncation, gae, shuffle_minibatches};
pub use checkpoint::{Checkpoint, ResumeError};
pub use config::PpoConfig;
pub use eval::{EvalMetrics, EvalMode, Evaluator, FinalEval, PendingEval, evaluate, final_evaluation};
pub use loss::{LossBatch, LossCoefficients, LossGradient, LossTerms, normalise_advantages, ppo_loss};
pub use metrics::UpdateMetrics;
pub use policy::{ActorCritic, gaussian_entropy, gaussian_log_prob};
pub use run::{evals_frame, updates_frame, write_common, write_run};
pub use state::{Episode, RunState};
pub use train::{
    RecordedTrueReward, RewardSource, Rollout, TrainResult, TrueReward, train, train_resumable, training_env,
};
