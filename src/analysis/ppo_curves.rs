//! PPO's learning curves on the true reward: every evaluation of every PPO run under a folder.

use std::path::Path;

use polars::prelude::*;

use crate::store::{StoreError, col, f64_column, file, finished_runs, read_parquet};

/// Builds the long frame `env, seed, timesteps, mean_return` from the finished run directories
/// (`done.json` written; runs made before the marker existed need one) under `runs`.
pub fn ppo_curves_frame(runs: &Path) -> Result<DataFrame, StoreError> {
    let dirs = finished_runs(runs)?;
    let (mut env, mut seed, mut t, mut r) = (vec![], vec![], vec![], vec![]);
    for dir in dirs {
        let Some(name) = dir.file_name().and_then(|n| n.to_str()).map(str::to_string) else { continue };
        let Some((e, s)) = name.rsplit_once("-s") else { continue };
        let Ok(s) = s.parse::<u64>() else { continue };
        let (df, _) = read_parquet(&dir.join(file::EVALS))?;
        let pol = |source| StoreError::Polars { path: dir.join(file::EVALS), source };
        let ts: Vec<f64> = df
            .column(col::TIMESTEPS)
            .and_then(|c| c.cast(&DataType::Float64))
            .map_err(pol)?
            .f64()
            .map_err(pol)?
            .into_no_null_iter()
            .collect();
        let rs = f64_column(&df, col::eval::MEAN_RETURN).map_err(pol)?;
        for (a, b) in ts.into_iter().zip(rs) {
            env.push(e.to_string());
            seed.push(s);
            t.push(a);
            r.push(b);
        }
    }
    Ok(df!("env" => env, "seed" => seed, "timesteps" => t, "mean_return" => r).expect("equal lengths"))
}
