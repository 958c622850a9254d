//! Trained policies moved between the two simulators (issue 31's Ant placement, beyond the
//! learning comparisons): a PPO policy learned on adapref's env, or on PyBullet 3.2.7's, run
//! deterministically on both (`benches/pybullet/cross_eval.py`). A policy that keeps its return on
//! the other simulator found a gait both simulate alike; one that loses it found a gait that
//! rests on where they differ, which the parity suite's recorded runs (zero, random and replayed
//! actions) do not visit.
//!
//! The folder holds one `<task>-<policies>.json` per call of `cross_eval.py`: per policy and
//! simulator (`adapref`, `pybullet`, and `pybullet-<N>`, PyBullet at N substeps a step, the
//! control for how much a return rests on the integration itself) the episodes' returns. A
//! policy is named by its run: `adapref-<task>-s<seed>/policy.json` (adapref PPO on adapref's
//! env) or `<stack>-<task>-s<seed>.policy.pt` (SB3 on adapref's env, `sb3-adapref`, or on
//! PyBullet's, `sb3-pybullet`). **Retained** is the return on the other simulator over the return
//! on its own: `pybullet / adapref` for a policy trained on adapref's env, the inverse for one
//! trained on PyBullet's.

use std::path::Path;

use polars::prelude::*;
use serde::Deserialize;

use crate::store::{StoreError, read_json};

/// The simulators a policy is evaluated on, in table order.
pub const ENGINES: [&str; 3] = ["adapref", "pybullet", "pybullet-16"];

#[derive(Deserialize)]
struct Row {
    policy: String,
    engine: String,
    returns: Vec<f64>,
    mean_return: f64,
}

#[derive(Deserialize)]
struct CrossEval {
    task: String,
    rows: Vec<Row>,
}

/// `(stack, seed)` of a policy file named as the module doc says, or `None`.
fn policy_run(path: &str, task: &str) -> Option<(String, u64)> {
    let p = Path::new(path);
    let name = p.file_name()?.to_str()?;
    let run = if name == "policy.json" {
        p.parent()?.file_name()?.to_str()?.to_string()
    } else {
        name.strip_suffix(".policy.pt")?.to_string()
    };
    let (stack, seed) = run.rsplit_once(&format!("-{task}-s"))?;
    Some((stack.to_string(), seed.parse().ok()?))
}

/// The simulator a stack trains on: `pybullet` for `sb3-pybullet`, else `adapref`.
pub fn trained_on(stack: &str) -> &'static str {
    if stack == "sb3-pybullet" { "pybullet" } else { "adapref" }
}

/// One policy's evaluation on one simulator, as read.
struct Evaluated {
    task: String,
    stack: String,
    seed: u64,
    engine: String,
    episodes: f64,
    mean_return: f64,
}

/// One row per policy and simulator under `dir`: `task, stack, seed, trained_on, engine,
/// episodes, mean_return`, sorted by task, stack, seed and [`ENGINES`] order. A missing folder
/// is no rows; the `-terms-` files of `gait_terms.py` are not read here.
///
/// # Errors
/// An unreadable or malformed file, or a policy not named as the module doc says.
pub fn transfer_frame(dir: &Path) -> Result<DataFrame, StoreError> {
    let mut rows: Vec<Evaluated> = vec![];
    for f in if dir.exists() { crate::store::entries(dir)? } else { vec![] } {
        let name = f.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        if !name.ends_with(".json") || name.contains("-terms-") {
            continue;
        }
        let x: CrossEval = read_json(&f, "a cross-evaluation (benches/pybullet/cross_eval.py)")?;
        for r in x.rows {
            let Some((stack, seed)) = policy_run(&r.policy, &x.task) else {
                return Err(StoreError::Invalid {
                    path: f.clone(),
                    message: format!(
                        "policy {:?}: expected <stack>-{}-s<seed>/policy.json or <stack>-{}-s<seed>.policy.pt",
                        r.policy, x.task, x.task
                    ),
                });
            };
            let (episodes, mean_return) = (r.returns.len() as f64, r.mean_return);
            rows.push(Evaluated {
                task: x.task.clone(),
                stack,
                seed,
                engine: r.engine,
                episodes,
                mean_return,
            });
        }
    }
    let rank = |e: &str| ENGINES.iter().position(|&x| x == e).unwrap_or(ENGINES.len());
    let key = |r: &Evaluated| (r.task.clone(), r.stack.clone(), r.seed, rank(&r.engine), r.engine.clone());
    rows.sort_by_key(key);
    let text = |f: fn(&Evaluated) -> &str| rows.iter().map(f).collect::<Vec<_>>();
    df!(
        "task" => text(|r| &r.task),
        "stack" => text(|r| &r.stack),
        "seed" => rows.iter().map(|r| r.seed).collect::<Vec<_>>(),
        "trained_on" => text(|r| trained_on(&r.stack)),
        "engine" => text(|r| &r.engine),
        "episodes" => rows.iter().map(|r| r.episodes).collect::<Vec<_>>(),
        "mean_return" => rows.iter().map(|r| r.mean_return).collect::<Vec<_>>(),
    )
    .map_err(|source| StoreError::Polars { path: dir.to_path_buf(), source })
}

/// One row per policy of [`transfer_frame`] (whose order keeps a policy's rows together):
/// `task, stack, seed, trained_on`, its mean return on each of [`ENGINES`] (`return_<engine>`,
/// NaN where not evaluated) and `retained` (see the module doc).
///
/// # Errors
/// A frame without [`transfer_frame`]'s columns.
pub fn transfer_table_frame(runs: &DataFrame) -> PolarsResult<DataFrame> {
    let (task, stack) = (crate::store::str_column(runs, "task")?, crate::store::str_column(runs, "stack")?);
    let (engine, on) =
        (crate::store::str_column(runs, "engine")?, crate::store::str_column(runs, "trained_on")?);
    let seed = crate::store::num_column(runs, "seed")?;
    let ret = crate::store::num_column(runs, "mean_return")?;
    let mut keys: Vec<(String, String, u64, String)> = vec![];
    let mut returns: Vec<[f64; 3]> = vec![];
    for i in 0..runs.height() {
        let key = (task[i].clone(), stack[i].clone(), seed[i] as u64, on[i].clone());
        if keys.last() != Some(&key) {
            keys.push(key);
            returns.push([f64::NAN; 3]);
        }
        if let Some(k) = ENGINES.iter().position(|&e| e == engine[i]) {
            returns.last_mut().expect("a row per key")[k] = ret[i];
        }
    }
    let retained: Vec<f64> = keys
        .iter()
        .zip(&returns)
        .map(|(k, r)| if k.3 == "pybullet" { r[0] / r[1] } else { r[1] / r[0] })
        .collect();
    let mut columns = vec![
        Column::new("task".into(), keys.iter().map(|k| k.0.as_str()).collect::<Vec<_>>()),
        Column::new("stack".into(), keys.iter().map(|k| k.1.as_str()).collect::<Vec<_>>()),
        Column::new("seed".into(), keys.iter().map(|k| k.2).collect::<Vec<_>>()),
        Column::new("trained_on".into(), keys.iter().map(|k| k.3.as_str()).collect::<Vec<_>>()),
    ];
    for (k, e) in ENGINES.iter().enumerate() {
        columns.push(Column::new(
            format!("return_{e}").into(),
            returns.iter().map(|r| r[k]).collect::<Vec<_>>(),
        ));
    }
    columns.push(Column::new("retained".into(), retained));
    DataFrame::new_infer_height(columns)
}
