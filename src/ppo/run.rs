//! A run directory: `config.toml`, `updates.parquet` and `evals.parquet` (each frame carries
//! the config in its metadata), and the final `policy.json`. All files are written atomically.

use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::train::{PpoConfig, TrainResult};
use crate::results::{ResultsError, write_atomic, write_parquet};

/// Per-update metrics as a frame (one row per update).
pub fn updates_frame(result: &TrainResult) -> DataFrame {
    let u = &result.updates;
    let col = |f: fn(&super::UpdateMetrics) -> f64| u.iter().map(f).collect::<Vec<f64>>();
    df!(
        "timesteps" => u.iter().map(|m| m.timesteps as u64).collect::<Vec<_>>(),
        "charts/episodic_return" => col(|m| m.episodic_return),
        "charts/episodic_length" => col(|m| m.episodic_length),
        "losses/policy_loss" => col(|m| m.policy_loss),
        "losses/value_loss" => col(|m| m.value_loss),
        "losses/entropy" => col(|m| m.entropy),
        "losses/approx_kl" => col(|m| m.approx_kl),
        "losses/clipfrac" => col(|m| m.clip_fraction),
        "losses/explained_variance" => col(|m| m.explained_variance),
        "charts/learning_rate" => col(|m| m.learning_rate),
        "charts/SPS" => col(|m| m.sps),
    )
    .expect("columns of equal length")
}

/// Evaluations as a frame (one row per evaluation).
pub fn evals_frame(result: &TrainResult) -> DataFrame {
    let e = &result.evals;
    df!(
        "timesteps" => e.iter().map(|m| m.timesteps as u64).collect::<Vec<_>>(),
        "eval/mean_return" => e.iter().map(|m| m.mean_return).collect::<Vec<_>>(),
        "eval/std_return" => e.iter().map(|m| m.std_return).collect::<Vec<_>>(),
        "eval/mean_length" => e.iter().map(|m| m.mean_length).collect::<Vec<_>>(),
        "eval/seconds" => e.iter().map(|m| m.seconds).collect::<Vec<_>>(),
    )
    .expect("columns of equal length")
}

/// Writes the part every run directory shares: `config.toml` (any serialisable config) and
/// PPO's `updates.parquet` and `evals.parquet`, each frame carrying `provenance`.
pub fn write_common(
    dir: &Path,
    config: &impl serde::Serialize,
    provenance: &serde_json::Value,
    result: &TrainResult,
) -> Result<Vec<PathBuf>, ResultsError> {
    let files = vec![dir.join("config.toml"), dir.join("updates.parquet"), dir.join("evals.parquet")];
    write_atomic(&files[0], toml::to_string(config).expect("the config serialises to TOML").as_bytes())?;
    write_parquet(&mut updates_frame(result), &files[1], provenance)?;
    write_parquet(&mut evals_frame(result), &files[2], provenance)?;
    Ok(files)
}

/// Writes a finished run to `dir` (the common files and `policy.json`); returns the files.
pub fn write_run(dir: &Path, config: &PpoConfig, result: &TrainResult) -> Result<Vec<PathBuf>, ResultsError> {
    let mut files = write_common(dir, config, &crate::results::provenance("ppo", config), result)?;
    let policy = dir.join("policy.json");
    write_atomic(&policy, serde_json::to_string(&result.policy).expect("policy serialises").as_bytes())?;
    files.push(policy);
    Ok(files)
}
