//! Online RLHF for robotic control (Section 5.1, Appendix C.1): a synthetic teacher labels
//! pairs of rollout segments by the true reward, a reward model learns from them with the
//! Bradley–Terry or adaptive loss, and PPO learns from the model's predicted rewards.
//!
//! [`teacher`] labels pairs (perfect, or noisy as in B-Pref); [`RewardModel`] learns from them
//! and reports [`StageMetrics`]; [`LearnedReward`] plugs it into [`crate::ppo::train`];
//! [`recorded`] trains it on a fixed policy's recorded rollouts instead; [`run`]
//! and [`write_run`] make a run directory; [`presets`] hold the paper's settings; every setting and its default lives in `config.rs`
//! ([`RlhfConfig`], [`RewardModelConfig`], [`TeacherConfig`]). Sweeps and
//! the figures' runs are planned a floor above, in `experiments`.

mod config;
pub mod presets;
pub mod protocol;
pub mod recorded;
mod reward_model;
pub mod teacher;

use std::path::{Path, PathBuf};

use polars::prelude::*;

pub use config::{Method, RewardModelConfig, RlhfConfig, SegmentCut, TeacherConfig};
pub use protocol::{ActionInput, LabelReward, OffsetFit, Relabel, RewardTransform};
pub use reward_model::{LearnedReward, PairRecord, RewardModel, StageMetrics, ece};

use crate::ppo::TrainResult;
use crate::rng::Rng;
use crate::store::{StoreError, write_parquet};
use crate::store::{col, file};

/// A finished RLHF run: PPO's result and the reward model's stage metrics.
pub struct RlhfResult {
    /// PPO's metrics and policy (its evaluation uses the true reward).
    pub ppo: TrainResult,
    /// One entry per rollout.
    pub stages: Vec<StageMetrics>,
    /// Test pairs of the recorded stages: `(stage, pair)`.
    pub pairs: Vec<(usize, PairRecord)>,
}

/// Why an RLHF run could not start.
#[derive(Debug, thiserror::Error)]
pub enum RlhfError {
    /// The reward model's configuration is invalid.
    #[error("invalid reward-model configuration: {0}")]
    Config(#[from] crate::loss::ConfigError),
    /// The checkpoint does not belong to this run.
    #[error(transparent)]
    Resume(#[from] crate::ppo::ResumeError),
}

/// Runs the online loop: rollout → reward-model stage → PPO update on predicted rewards.
///
/// # Errors
/// An invalid reward-model configuration.
pub fn run(
    config: &RlhfConfig,
    progress: impl FnMut(&crate::ppo::UpdateMetrics, Option<&crate::ppo::EvalMetrics>),
) -> Result<RlhfResult, RlhfError> {
    run_resumable(config, None, crate::ppo::EvalMode::Inline, |_| {}, progress)
}

/// [`run`], continuing from `resume` when given, evaluating as `eval_mode` says, and handing
/// a checkpoint (PPO's, with the reward model, its optimiser, the teacher's RNG and the stage
/// metrics inside) to `checkpoint` after every update.
///
/// # Errors
/// An invalid reward-model configuration; a checkpoint made with other PPO or reward-model
/// settings.
pub fn run_resumable(
    config: &RlhfConfig,
    resume: Option<crate::ppo::Checkpoint>,
    eval_mode: crate::ppo::EvalMode,
    checkpoint: impl FnMut(&crate::ppo::Checkpoint),
    progress: impl FnMut(&crate::ppo::UpdateMetrics, Option<&crate::ppo::EvalMetrics>),
) -> Result<RlhfResult, RlhfError> {
    let spec = crate::ppo::training_env(&config.ppo);
    let (obs, act) = (crate::envs::Env::spec(&spec).obs_dim, crate::envs::Env::spec(&spec).act_dim);
    let mut rng = Rng::new(config.ppo.seed ^ 0x005E_ED0F_4E3A);
    let model = RewardModel::new(config.reward_model.clone(), obs, act, &mut rng)?;
    let mut source = LearnedReward::new(model, rng.fork());
    source.record_stages = config.recorded_stages();
    let ppo = crate::ppo::train_resumable(&config.ppo, &mut source, resume, eval_mode, checkpoint, progress)?;
    Ok(RlhfResult { ppo, stages: source.stages, pairs: source.pairs })
}

/// Stage metrics as a frame.
pub fn stages_frame(result: &RlhfResult) -> DataFrame {
    let s = &result.stages;
    let t: Vec<u64> = result.ppo.updates.iter().map(|u| u.timesteps as u64).collect();
    let col = |f: fn(&StageMetrics) -> f64| s.iter().map(f).collect::<Vec<f64>>();
    df!(
        col::TIMESTEPS => t,
        col::stage::TRAIN_LOSS => col(|m| m.train_loss),
        col::stage::TEST_ACCURACY => col(|m| m.test_accuracy),
        col::stage::TEST_ECE => col(|m| m.test_ece),
        col::stage::TAU_MEAN => col(|m| m.tau_mean),
        col::stage::TAU_AT_MIN => col(|m| m.tau_at_min),
        col::stage::TAU_AT_MAX => col(|m| m.tau_at_max),
        col::stage::TEST_PAIRS => s.iter().map(|m| m.test_pairs as u64).collect::<Vec<_>>(),
        col::stage::SLOPE => col(|m| m.offset.slope),
        col::stage::INTERCEPT => col(|m| m.offset.intercept),
        col::stage::OFFSET => col(|m| m.offset.offset),
        col::stage::LIVE_MEAN => col(|m| m.offset.live_mean),
        col::stage::TERMINAL_MEAN => col(|m| m.offset.terminal_mean),
        col::stage::LIVE_TRUE_MEAN => col(|m| m.offset.live_true_mean),
        col::stage::TERMINAL_STEPS => s.iter().map(|m| m.offset.terminal_steps as u64).collect::<Vec<_>>(),
    )
    .expect("one stage per update")
}

/// Test pairs as a frame: `stage, true_diff, learned_diff, tau`.
pub fn pairs_frame(result: &RlhfResult) -> DataFrame {
    let p = &result.pairs;
    df!(
        col::rlhf_pair::STAGE => p.iter().map(|(s, _)| *s as u32).collect::<Vec<_>>(),
        col::rlhf_pair::TRUE_DIFF => p.iter().map(|(_, r)| r.true_diff).collect::<Vec<_>>(),
        col::rlhf_pair::LEARNED_DIFF => p.iter().map(|(_, r)| r.learned_diff).collect::<Vec<_>>(),
        col::rlhf_pair::TAU => p.iter().map(|(_, r)| r.tau).collect::<Vec<_>>(),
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
/// and `policy.json` (the final policy), then the completion marker `done.json`.
pub fn write_run(dir: &Path, config: &RlhfConfig, result: &RlhfResult) -> Result<Vec<PathBuf>, StoreError> {
    let prov = crate::store::provenance("rlhf", config);
    let mut files = crate::ppo::write_common(dir, config, &prov, &result.ppo)?;
    files.extend([dir.join(file::STAGES), dir.join(file::PAIRS)]);
    write_parquet(&mut stages_frame(result), &files[3], &prov)?;
    write_parquet(&mut pairs_frame(result), &files[4], &prov)?;
    let policy = dir.join(file::POLICY);
    crate::store::write_json(&policy, &result.ppo.policy)?;
    files.push(policy);
    files.push(crate::store::mark_done(dir, &files)?);
    Ok(files)
}
