//! A run directory: `config.toml`, `updates.parquet` and `evals.parquet` (each frame carries
//! the config in its metadata), the final `policy.json`, then the completion marker `done.json`
//! ([`crate::store::is_done`]). All files are written atomically.

use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::config::PpoConfig;
use super::train::TrainResult;
use crate::store::{StoreError, write_atomic, write_parquet};
use crate::store::{col, file};

/// Per-update metrics as a frame (one row per update).
pub fn updates_frame(result: &TrainResult) -> DataFrame {
    let u = &result.updates;
    let col = |f: fn(&super::UpdateMetrics) -> f64| u.iter().map(f).collect::<Vec<f64>>();
    df!(
        col::TIMESTEPS => u.iter().map(|m| m.timesteps as u64).collect::<Vec<_>>(),
        col::update::EPISODIC_RETURN => col(|m| m.episodic_return),
        col::update::EPISODIC_LENGTH => col(|m| m.episodic_length),
        col::update::POLICY_LOSS => col(|m| m.policy_loss),
        col::update::VALUE_LOSS => col(|m| m.value_loss),
        col::update::ENTROPY => col(|m| m.entropy),
        col::update::APPROX_KL => col(|m| m.approx_kl),
        col::update::CLIPFRAC => col(|m| m.clip_fraction),
        col::update::EXPLAINED_VARIANCE => col(|m| m.explained_variance),
        col::update::LEARNING_RATE => col(|m| m.learning_rate),
        col::update::SPS => col(|m| m.sps),
    )
    .expect("columns of equal length")
}

/// Evaluations as a frame (one row per evaluation).
pub fn evals_frame(result: &TrainResult) -> DataFrame {
    let e = &result.evals;
    df!(
        col::TIMESTEPS => e.iter().map(|m| m.timesteps as u64).collect::<Vec<_>>(),
        col::eval::MEAN_RETURN => e.iter().map(|m| m.mean_return).collect::<Vec<_>>(),
        col::eval::STD_RETURN => e.iter().map(|m| m.std_return).collect::<Vec<_>>(),
        col::eval::MEAN_LENGTH => e.iter().map(|m| m.mean_length).collect::<Vec<_>>(),
        col::eval::SECONDS => e.iter().map(|m| m.seconds).collect::<Vec<_>>(),
    )
    .expect("columns of equal length")
}

/// Writes the part every run directory shares: `config.toml` (any serialisable config) and
/// PPO's `updates.parquet` and `evals.parquet`, each frame carrying `provenance`, and
/// `final_eval.json` when the run made one.
pub fn write_common(
    dir: &Path,
    config: &impl serde::Serialize,
    provenance: &serde_json::Value,
    result: &TrainResult,
) -> Result<Vec<PathBuf>, StoreError> {
    crate::store::clear_done(dir)?;
    let mut files = vec![dir.join(file::CONFIG), dir.join(file::UPDATES), dir.join(file::EVALS)];
    write_atomic(&files[0], toml::to_string(config).expect("the config serialises to TOML").as_bytes())?;
    write_parquet(&mut updates_frame(result), &files[1], provenance)?;
    write_parquet(&mut evals_frame(result), &files[2], provenance)?;
    if let Some(f) = &result.final_eval {
        let path = dir.join(file::FINAL_EVAL);
        crate::store::write_json(&path, f)?;
        files.push(path);
    }
    Ok(files)
}

/// Writes a finished run to `dir` (the common files, `policy.json`, the completion marker);
/// returns the files.
pub fn write_run(dir: &Path, config: &PpoConfig, result: &TrainResult) -> Result<Vec<PathBuf>, StoreError> {
    let mut files = write_common(dir, config, &crate::store::provenance("ppo", config), result)?;
    let policy = dir.join(file::POLICY);
    crate::store::write_json(&policy, &result.policy)?;
    files.push(policy);
    files.push(crate::store::mark_done(dir, &files)?);
    Ok(files)
}
