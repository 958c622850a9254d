//! The reward model trained on recorded rollouts instead of PPO's own: one fixed policy's
//! steps, recorded on PyBullet's robot or on ours (`benches/authors/same_policy_rollouts.py`),
//! cut into rollouts of `n_steps` and fed to [`RewardModel::train_stage`] one by one, as the
//! online loop feeds it (Section 5.1: per rollout, a random 50/50 split of its steps, `epochs`
//! passes over the train half's minibatches, every pair labelled by the larger true reward, the
//! test half's accuracy).
//!
//! With the policy held fixed, a difference between the two recordings' reward models is the
//! simulator's data alone, not the gait each simulator's PPO found (`adapref rm-probe`; the
//! comparison is [`crate::analysis::same_policy`]).
//!
//! The labels are each step's reward as recorded. The online loop's buffer adds `γ·V(s_T)` on a
//! time-limit truncation (about two steps a HalfCheetah rollout); a recording has no value
//! function of the run, so those steps keep their plain reward.

use std::path::Path;

use ndarray::{Array1, Array2};
use polars::prelude::*;

use super::{Method, RewardModel, RewardModelConfig, StageMetrics, presets};
use crate::envs::EnvName;
use crate::loss::ConfigError;
use crate::ppo::Rollout;
use crate::rng::Rng;
use crate::store::{StoreError, num_column, read_parquet};

/// A recording: its rollouts, three statistics of each rollout's reward, and the recording's
/// provenance (the policy, the simulator, the versions).
#[derive(Clone, Debug)]
pub struct Recording {
    /// Consecutive rollouts of `n_steps` (a last partial one is dropped).
    pub rollouts: Vec<Rollout>,
    /// Per rollout: the share of steps with the alive term at +1.
    pub alive_share: Vec<f64>,
    /// Per rollout: the share of steps whose alive term differs from the step before it in the
    /// same episode (the first step of a rollout or an episode never counts): how often the
    /// contact that sets the term flickers.
    pub alive_flips: Vec<f64>,
    /// Per rollout: the standard deviation of the step reward (population), the spread the
    /// pairs' labels are drawn from.
    pub reward_sd: Vec<f64>,
    /// The file's provenance (`Null` if it has none).
    pub provenance: serde_json::Value,
}

/// Reads a recording written by `same_policy_rollouts.py`: columns `obs_0…`, `act_0…`,
/// `reward`, `terminated`, `truncated`, `alive`, cut into rollouts of `n_steps`.
///
/// # Errors
/// The file cannot be read, lacks a column, or holds fewer than `n_steps` steps.
pub fn read_recording(path: &Path, n_steps: usize) -> Result<Recording, StoreError> {
    let invalid = |message: String| StoreError::Invalid { path: path.to_path_buf(), message };
    let (df, provenance) = read_parquet(path)?;
    let pol = |source| StoreError::Polars { path: path.to_path_buf(), source };
    let names: Vec<String> = df.get_column_names().iter().map(|s| s.to_string()).collect();
    let block = |prefix: &str| -> Result<Vec<Vec<f64>>, StoreError> {
        let cols: Vec<Vec<f64>> = (0..)
            .map(|i| format!("{prefix}{i}"))
            .take_while(|n| names.contains(n))
            .map(|n| num_column(&df, &n).map_err(pol))
            .collect::<Result<_, _>>()?;
        if cols.is_empty() {
            return Err(invalid(format!("no {prefix}0 column: not a same_policy_rollouts.py recording")));
        }
        Ok(cols)
    };
    let (obs, act) = (block("obs_")?, block("act_")?);
    let column = |n: &str| {
        if names.iter().any(|c| c == n) {
            num_column(&df, n).map_err(pol)
        } else {
            Err(invalid(format!("no {n} column: not a same_policy_rollouts.py recording")))
        }
    };
    let (reward, alive) = (column("reward")?, column("alive")?);
    let (terminated, truncated) = (column("terminated")?, column("truncated")?);
    let steps = reward.len();
    if n_steps == 0 {
        return Err(invalid("a rollout length of 0 steps: expected at least 1".into()));
    }
    if steps < n_steps {
        return Err(invalid(format!("{steps} steps: fewer than one rollout of {n_steps}")));
    }
    let matrix = |cols: &[Vec<f64>], lo: usize| {
        Array2::from_shape_fn((n_steps, cols.len()), |(t, j)| cols[j][lo + t] as f32)
    };
    let (mut rollouts, mut alive_share, mut alive_flips, mut reward_sd) = (vec![], vec![], vec![], vec![]);
    for lo in (0..=steps - n_steps).step_by(n_steps) {
        let r = reward[lo..lo + n_steps].to_vec();
        let dones: Vec<bool> =
            (lo..lo + n_steps).map(|t| terminated[t] != 0.0 || truncated[t] != 0.0).collect();
        let flips = (1..n_steps).filter(|&k| !dones[k - 1] && alive[lo + k] != alive[lo + k - 1]).count();
        alive_flips.push(flips as f64 / n_steps as f64);
        let mean = r.iter().sum::<f64>() / n_steps as f64;
        reward_sd.push((r.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n_steps as f64).sqrt());
        rollouts.push(Rollout {
            obs: matrix(&obs, lo),
            actions: matrix(&act, lo),
            true_rewards: r.clone(),
            rewards: r,
            dones,
            truncation_values: vec![None; n_steps],
            obs_dim: obs.len(),
            act_dim: act.len(),
            gamma: 0.99,
            last_obs: Array1::zeros(obs.len()),
        });
        alive_share
            .push(alive[lo..lo + n_steps].iter().filter(|&&a| a > 0.0).count() as f64 / n_steps as f64);
    }
    Ok(Recording { rollouts, alive_share, alive_flips, reward_sd, provenance })
}

/// A fresh reward model of `config`, trained on `rollouts` in order, one stage each (none for
/// no rollouts).
///
/// # Errors
/// An invalid reward-model configuration.
pub fn train_on(
    rollouts: &[Rollout],
    config: &RewardModelConfig,
    seed: u64,
) -> Result<Vec<StageMetrics>, ConfigError> {
    let Some(first) = rollouts.first() else { return Ok(vec![]) };
    let mut rng = Rng::new(seed ^ 0x005E_ED0F_4E3A);
    let mut model = RewardModel::new(config.clone(), first.obs_dim, first.act_dim, &mut rng)?;
    Ok(rollouts.iter().map(|ro| model.train_stage(ro, &mut rng)).collect())
}

/// One row per stage: `stage`, the reward model's test accuracy and τ statistics, and the
/// statistics of that stage's rollout in `rec` ([`Recording`]).
///
/// # Panics
/// `stages` longer than `rec`'s rollouts.
pub fn probe_frame(stages: &[StageMetrics], rec: &Recording) -> DataFrame {
    let n = stages.len();
    let col = |f: fn(&StageMetrics) -> f64| stages.iter().map(f).collect::<Vec<f64>>();
    df!(
        "stage" => (0..stages.len() as u32).collect::<Vec<_>>(),
        "test_accuracy" => col(|m| m.test_accuracy),
        "train_loss" => col(|m| m.train_loss),
        "tau_mean" => col(|m| m.tau_mean),
        "tau_at_min" => col(|m| m.tau_at_min),
        "alive_share" => rec.alive_share[..n].to_vec(),
        "alive_flips" => rec.alive_flips[..n].to_vec(),
        "reward_sd" => rec.reward_sd[..n].to_vec(),
    )
    .expect("one row per stage")
}

/// What `adapref rm-probe` computes: Pref's and Ada-Pref's reward models with the paper's
/// settings for `env` (Table 5), each trained from scratch on `rec` with seeds `0..seeds`; one
/// [`probe_frame`] per loss and seed, tagged `method` and `seed` and stacked, and the two
/// configurations (for the result's provenance).
///
/// # Errors
/// An invalid reward-model configuration.
pub fn probe(
    rec: &Recording,
    env: EnvName,
    seeds: u64,
) -> Result<(DataFrame, Vec<RewardModelConfig>), ConfigError> {
    let methods = [Method::Pref, Method::AdaPref];
    let configs: Vec<RewardModelConfig> = methods
        .iter()
        .map(|&m| presets::paper(env, m, presets::Criterion::BestReturn, 0).reward_model)
        .collect();
    let mut df = DataFrame::empty();
    for (method, config) in methods.iter().zip(&configs) {
        for seed in 0..seeds {
            let mut f = probe_frame(&train_on(&rec.rollouts, config, seed)?, rec);
            let n = f.height();
            f.with_column(Column::new("method".into(), vec![method.as_str(); n])).expect("one per stage");
            f.with_column(Column::new("seed".into(), vec![seed; n])).expect("one per stage");
            if df.height() == 0 {
                df = f;
            } else {
                df.vstack_mut(&f).expect("the same columns");
            }
        }
    }
    Ok((df, configs))
}
