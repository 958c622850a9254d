//! The final evaluations of the PPO learning-parity studies (`benches/learning_parity.sh`: the
//! hop rate, HalfCheetah's learner comparison, Ant's placement): one row per finished run, its
//! final policy's mean return and episode length over the episodes run at the end.
//!
//! In a study folder, stack `adapref` is `adapref-<task>-s<seed>/final_eval.json` of a finished
//! run (`adapref ppo --final-eval-episodes`); any other stack (`sb3-adapref`, `sb3-pybullet`) is
//! `<stack>-<task>-s<seed>.json` with its `final` episodes (`benches/pybullet/sb3_pybullet.py`).

use std::path::Path;

use polars::prelude::*;
use serde::Deserialize;

use crate::store::{StoreError, file, read_json};

#[derive(Deserialize)]
struct Sb3Final {
    returns: Vec<f64>,
    lengths: Vec<f64>,
}

#[derive(Deserialize)]
struct Sb3Run {
    #[serde(rename = "final", default)]
    last: Option<Sb3Final>,
}

/// One row per finished run of `stacks` on `task` under `dir`: `stack, seed, final_return,
/// final_length`, in `stacks`' order then by seed. A missing folder is no runs; an SB3 file
/// without its `final` episodes (another protocol) is refused by name, naming `driver`.
///
/// # Errors
/// An unreadable or malformed run file.
pub fn final_evals_frame(
    dir: &Path,
    task: &str,
    stacks: &[&str],
    driver: &str,
) -> Result<DataFrame, StoreError> {
    let mut rows: Vec<(usize, u64, f64, f64)> = vec![];
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    if dir.exists() {
        for p in crate::store::entries(dir)? {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or_default().to_string();
            for (k, stack) in stacks.iter().enumerate() {
                let prefix = format!("{stack}-{task}-s");
                let Some(rest) = name.strip_prefix(&prefix) else { continue };
                if *stack == "adapref" {
                    let Ok(seed) = rest.parse::<u64>() else { continue };
                    if !crate::store::is_done(&p) {
                        continue;
                    }
                    let f: crate::ppo::FinalEval =
                        read_json(&p.join(file::FINAL_EVAL), "a final evaluation")?;
                    let lengths: Vec<f64> = f.lengths.iter().map(|&l| l as f64).collect();
                    rows.push((k, seed, f.mean_return, mean(&lengths)));
                } else {
                    let Some(seed) = rest.strip_suffix(".json").and_then(|s| s.parse::<u64>().ok()) else {
                        continue;
                    };
                    let run: Sb3Run = read_json(&p, "an SB3 run")?;
                    let f = run.last.ok_or_else(|| StoreError::Invalid {
                        path: p.clone(),
                        message: format!("no 'final' episodes: run {driver} (FINAL = 20)"),
                    })?;
                    rows.push((k, seed, mean(&f.returns), mean(&f.lengths)));
                }
            }
        }
    }
    rows.sort_by_key(|r| (r.0, r.1));
    df!(
        "stack" => rows.iter().map(|r| stacks[r.0].to_string()).collect::<Vec<_>>(),
        "seed" => rows.iter().map(|r| r.1).collect::<Vec<_>>(),
        "final_return" => rows.iter().map(|r| r.2).collect::<Vec<_>>(),
        "final_length" => rows.iter().map(|r| r.3).collect::<Vec<_>>(),
    )
    .map_err(|source| StoreError::Polars { path: dir.to_path_buf(), source })
}

/// The final returns of `stack` in a [`final_evals_frame`], by seed.
pub fn finals_of(runs: &DataFrame, stack: &str) -> PolarsResult<Vec<f64>> {
    let s = crate::store::str_column(runs, "stack")?;
    let r = crate::store::num_column(runs, "final_return")?;
    Ok((0..runs.height()).filter(|&i| s[i] == stack).map(|i| r[i]).collect())
}
