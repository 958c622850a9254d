//! Online RLHF for robotic control (Section 5.1, Appendix C.1): a synthetic teacher labels
//! pairs of rollout segments by the true reward, a reward model learns from them with the
//! Bradley–Terry or adaptive loss, and PPO learns from the model's predicted rewards.
//!
//! [`teacher`] labels pairs (perfect, or noisy as in B-Pref); [`RewardModel`] learns from them
//! and reports [`StageMetrics`]; [`LearnedReward`] plugs it into [`crate::ppo::train`]; [`run`]
//! and [`write_run`] make a run directory; [`presets`], [`sweep`] and its tables reproduce the
//! paper's protocol.

pub mod plan;
pub mod presets;
pub mod protocol;
mod reward_model;
pub mod sweep;
pub mod teacher;

use std::path::{Path, PathBuf};

use polars::prelude::*;
use serde::{Deserialize, Serialize};

pub use protocol::{ActionInput, LabelReward, OffsetFit, Relabel, RewardTransform};
pub use reward_model::{
    LearnedReward, Method, PairRecord, RewardModel, RewardModelConfig, StageMetrics, ece,
};

use crate::ppo::{PpoConfig, TrainResult};
use crate::results::{ResultsError, write_parquet};
use crate::rng::Rng;

/// One RLHF run: PPO's settings and the reward model's.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RlhfConfig {
    /// PPO (SB3 defaults); `ppo.env`, `ppo.seed`, `ppo.total_timesteps` pick the run.
    pub ppo: PpoConfig,
    /// Reward model and its loss.
    pub reward_model: RewardModelConfig,
    /// Keep the test pairs (`pairs.parquet`) of every this-many-th stage, counting from the
    /// first; the last stage's are always kept. Default 0: the last stage only.
    pub record_pairs_every: usize,
}

impl RlhfConfig {
    /// The 0-based stages whose test pairs are kept (see `record_pairs_every`).
    pub fn recorded_stages(&self) -> Vec<usize> {
        let stages = self.ppo.total_timesteps.div_ceil(self.ppo.n_steps.max(1));
        let last = stages.saturating_sub(1);
        let mut v: Vec<usize> = match self.record_pairs_every {
            0 => vec![],
            k => (0..stages).step_by(k).collect(),
        };
        if v.last() != Some(&last) {
            v.push(last);
        }
        v
    }
}

/// A finished RLHF run: PPO's result and the reward model's stage metrics.
pub struct RlhfResult {
    /// PPO's metrics and policy (its evaluation uses the true reward).
    pub ppo: TrainResult,
    /// One entry per rollout.
    pub stages: Vec<StageMetrics>,
    /// Test pairs of the recorded stages: `(stage, pair)`.
    pub pairs: Vec<(usize, PairRecord)>,
}

/// Runs the online loop: rollout → reward-model stage → PPO update on predicted rewards.
///
/// # Errors
/// An invalid reward-model configuration.
pub fn run(
    config: &RlhfConfig,
    progress: impl FnMut(&crate::ppo::UpdateMetrics, Option<&crate::ppo::EvalMetrics>),
) -> Result<RlhfResult, crate::loss::ConfigError> {
    run_resumable(config, None, crate::ppo::EvalMode::Inline, |_| {}, progress)
}

/// [`run`], continuing from `resume` when given, evaluating as `eval_mode` says, and handing
/// a checkpoint (PPO's, with the reward model, its optimiser, the teacher's RNG and the stage
/// metrics inside) to `checkpoint` after every update.
///
/// # Errors
/// An invalid reward-model configuration.
pub fn run_resumable(
    config: &RlhfConfig,
    resume: Option<crate::ppo::Checkpoint>,
    eval_mode: crate::ppo::EvalMode,
    checkpoint: impl FnMut(&crate::ppo::Checkpoint),
    progress: impl FnMut(&crate::ppo::UpdateMetrics, Option<&crate::ppo::EvalMetrics>),
) -> Result<RlhfResult, crate::loss::ConfigError> {
    let spec = crate::ppo::training_env(&config.ppo);
    let (obs, act) = (crate::envs::Env::spec(&spec).obs_dim, crate::envs::Env::spec(&spec).act_dim);
    let mut rng = Rng::new(config.ppo.seed ^ 0x005E_ED0F_4E3A);
    let model = RewardModel::new(config.reward_model.clone(), obs, act, &mut rng)?;
    let mut source = LearnedReward::new(model, rng.fork());
    source.record_stages = config.recorded_stages();
    let ppo = crate::ppo::train_resumable(&config.ppo, &mut source, resume, eval_mode, checkpoint, progress);
    Ok(RlhfResult { ppo, stages: source.stages, pairs: source.pairs })
}

/// Stage metrics as a frame.
pub fn stages_frame(result: &RlhfResult) -> DataFrame {
    let s = &result.stages;
    let t: Vec<u64> = result.ppo.updates.iter().map(|u| u.timesteps as u64).collect();
    let col = |f: fn(&StageMetrics) -> f64| s.iter().map(f).collect::<Vec<f64>>();
    df!(
        "timesteps" => t,
        "rm/train_loss" => col(|m| m.train_loss),
        "rm/test_accuracy" => col(|m| m.test_accuracy),
        "rm/test_ece" => col(|m| m.test_ece),
        "rm/tau_mean" => col(|m| m.tau_mean),
        "rm/tau_at_min" => col(|m| m.tau_at_min),
        "rm/tau_at_max" => col(|m| m.tau_at_max),
        "rm/test_pairs" => s.iter().map(|m| m.test_pairs as u64).collect::<Vec<_>>(),
        "rhat/slope" => col(|m| m.offset.slope),
        "rhat/intercept" => col(|m| m.offset.intercept),
        "rhat/offset" => col(|m| m.offset.offset),
        "rhat/live_mean" => col(|m| m.offset.live_mean),
        "rhat/terminal_mean" => col(|m| m.offset.terminal_mean),
        "rhat/live_true_mean" => col(|m| m.offset.live_true_mean),
        "rhat/terminal_steps" => s.iter().map(|m| m.offset.terminal_steps as u64).collect::<Vec<_>>(),
    )
    .expect("one stage per update")
}

/// Test pairs as a frame: `stage, true_diff, learned_diff, tau`.
pub fn pairs_frame(result: &RlhfResult) -> DataFrame {
    let p = &result.pairs;
    df!(
        "stage" => p.iter().map(|(s, _)| *s as u32).collect::<Vec<_>>(),
        "true_diff" => p.iter().map(|(_, r)| r.true_diff).collect::<Vec<_>>(),
        "learned_diff" => p.iter().map(|(_, r)| r.learned_diff).collect::<Vec<_>>(),
        "tau" => p.iter().map(|(_, r)| r.tau).collect::<Vec<_>>(),
    )
    .expect("equal lengths")
}

/// Mean τ and mean learned difference in `bins` equal-count bins of the preference strength
/// (true difference), weakest first: the data of Figure 4's middle and right panels.
/// Returns `(mean strength, mean τ, mean learned difference)` per bin.
pub fn strength_bins(pairs: &[PairRecord], bins: usize) -> Vec<(f64, f64, f64)> {
    let mut v: Vec<&PairRecord> = pairs.iter().collect();
    v.sort_by(|a, b| a.true_diff.total_cmp(&b.true_diff));
    let n = v.len();
    (0..bins)
        .filter_map(|b| {
            let chunk = &v[b * n / bins..(b + 1) * n / bins];
            (!chunk.is_empty()).then(|| {
                let m = chunk.len() as f64;
                let mean = |f: fn(&PairRecord) -> f32| chunk.iter().map(|p| f(p) as f64).sum::<f64>() / m;
                (mean(|p| p.true_diff), mean(|p| p.tau), mean(|p| p.learned_diff))
            })
        })
        .collect()
}

/// Writes `config.toml`, `updates.parquet`, `evals.parquet`, `stages.parquet`, `pairs.parquet`
/// and `policy.json` (the final policy).
pub fn write_run(dir: &Path, config: &RlhfConfig, result: &RlhfResult) -> Result<Vec<PathBuf>, ResultsError> {
    let prov = crate::results::provenance("rlhf", config);
    let mut files = crate::ppo::write_common(dir, config, &prov, &result.ppo)?;
    files.extend([dir.join("stages.parquet"), dir.join("pairs.parquet")]);
    write_parquet(&mut stages_frame(result), &files[3], &prov)?;
    write_parquet(&mut pairs_frame(result), &files[4], &prov)?;
    let policy = dir.join("policy.json");
    crate::results::write_atomic(
        &policy,
        serde_json::to_string(&result.ppo.policy).expect("policy serialises").as_bytes(),
    )?;
    files.push(policy);
    Ok(files)
}
