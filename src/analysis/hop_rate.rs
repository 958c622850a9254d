//! The hop-rate comparison: does adapref's PPO learn to hop on Hopper as often as
//! Stable-Baselines3's on the same env? Hopper's seeds split into those that learn to hop and
//! those that collapse, so the quantity is the share of seeds that hop; a mean return mixes
//! the two clusters.
//!
//! The protocol was fixed before the runs (`benches/hop_rate.sh`): PPO on the true reward with
//! SB3's defaults, 300k timesteps; 10 deterministic evaluation episodes every 50k, and 20 more of
//! the final policy at the end; a seed **hops** when the mean return of those final 20 episodes
//! is above [`HOPS_ABOVE`]. adapref's runs are `<dir>/adapref-hopper-s<seed>/final_eval.json`
//! (`adapref ppo --final-eval-episodes 20`); SB3's (2.3.2, through `adapref env-server`) are
//! `<dir>/sb3-adapref-hopper-s<seed>.json` with their `final` episodes.
//!
//! Per stack: the count and its Clopper–Pearson 95% interval; between the stacks: Fisher's
//! exact p, and the design's power ([`crate::stats::fisher_power`]) to tell a 50% rate from
//! 85% at the seed counts run.

use std::path::Path;

use polars::prelude::*;
use serde::Deserialize;

use crate::stats::{Count, clopper_pearson, fisher_exact, fisher_power};
use crate::store::{StoreError, file, read_json};

/// A seed hops when its final mean return is above this (fixed before the runs).
pub const HOPS_ABOVE: f64 = 1500.0;

/// The two rates the design's power is stated for (50% against 85%).
pub const POWER_RATES: (f64, f64) = (0.5, 0.85);

/// The stacks, in table order.
pub const STACKS: [&str; 2] = ["adapref", "sb3-adapref"];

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

/// One row per finished run under `dir`: `stack, seed, final_return, final_length, hops`
/// (`final_length` the mean episode length of the final episodes). A missing folder is no runs;
/// an SB3 file without its `final` episodes is refused by name.
///
/// # Errors
/// An unreadable or malformed run file.
pub fn hop_rate_frame(dir: &Path) -> Result<DataFrame, StoreError> {
    let mut rows: Vec<(String, u64, f64, f64)> = vec![];
    if dir.exists() {
        let io = |source| StoreError::Io { path: dir.to_path_buf(), source };
        let mut entries: Vec<_> =
            std::fs::read_dir(dir).map_err(io)?.filter_map(|e| e.ok().map(|e| e.path())).collect();
        entries.sort();
        for p in entries {
            let name = p.file_name().and_then(|n| n.to_str()).unwrap_or_default().to_string();
            if let Some(seed) = name.strip_prefix("adapref-hopper-s").and_then(|s| s.parse::<u64>().ok()) {
                if !crate::store::is_done(&p) {
                    continue;
                }
                let f: crate::ppo::FinalEval = read_json(&p.join(file::FINAL_EVAL), "a final evaluation")?;
                let len = f.lengths.iter().sum::<usize>() as f64 / f.lengths.len().max(1) as f64;
                rows.push(("adapref".into(), seed, f.mean_return, len));
            } else if let Some(seed) = name
                .strip_prefix("sb3-adapref-hopper-s")
                .and_then(|s| s.strip_suffix(".json"))
                .and_then(|s| s.parse::<u64>().ok())
            {
                let run: Sb3Run = read_json(&p, "an SB3 run")?;
                let f = run.last.ok_or_else(|| StoreError::Invalid {
                    path: p.clone(),
                    message: "no 'final' episodes: run benches/hop_rate.sh (FINAL = 20)".into(),
                })?;
                let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
                rows.push(("sb3-adapref".into(), seed, mean(&f.returns), mean(&f.lengths)));
            }
        }
    }
    rows.sort_by(|a, b| {
        (STACKS.iter().position(|s| *s == a.0), a.1).cmp(&(STACKS.iter().position(|s| *s == b.0), b.1))
    });
    df!(
        "stack" => rows.iter().map(|r| r.0.clone()).collect::<Vec<_>>(),
        "seed" => rows.iter().map(|r| r.1).collect::<Vec<_>>(),
        "final_return" => rows.iter().map(|r| r.2).collect::<Vec<_>>(),
        "final_length" => rows.iter().map(|r| r.3).collect::<Vec<_>>(),
        "hops" => rows.iter().map(|r| r.2 > HOPS_ABOVE).collect::<Vec<_>>(),
    )
    .map_err(|source| StoreError::Polars { path: dir.to_path_buf(), source })
}

/// The comparison: per stack its seeds, hopping seeds, rate and Clopper–Pearson 95% interval,
/// and the median final return; the Fisher p and the power of the design at [`POWER_RATES`]
/// (the same for both rows: they belong to the pair).
pub fn hop_rate_table_frame(runs: &DataFrame) -> PolarsResult<DataFrame> {
    let stack = crate::store::str_column(runs, "stack")?;
    let ret = crate::store::num_column(runs, "final_return")?;
    let mut counts = vec![];
    let mut medians = vec![];
    for s in STACKS {
        let v: Vec<f64> = (0..runs.height()).filter(|&i| stack[i] == s).map(|i| ret[i]).collect();
        let k = v.iter().filter(|r| **r > HOPS_ABOVE).count() as u64;
        counts.push(Count { k, n: v.len() as u64 });
        let mut sorted = v.clone();
        sorted.sort_by(f64::total_cmp);
        medians.push(if sorted.is_empty() {
            f64::NAN
        } else {
            let m = sorted.len() / 2;
            if sorted.len() % 2 == 1 { sorted[m] } else { 0.5 * (sorted[m - 1] + sorted[m]) }
        });
    }
    let both = counts.iter().all(|c| c.n > 0);
    let p = if both { fisher_exact(counts[0], counts[1]) } else { f64::NAN };
    let power = if both {
        fisher_power(counts[0].n, POWER_RATES.0, counts[1].n, POWER_RATES.1, crate::stats::ALPHA)
    } else {
        f64::NAN
    };
    let ci: Vec<(f64, f64)> = counts
        .iter()
        .map(|c| {
            if c.n == 0 {
                (f64::NAN, f64::NAN)
            } else {
                let i = clopper_pearson(*c, 0.95);
                (i.lo, i.hi)
            }
        })
        .collect();
    df!(
        "stack" => STACKS.to_vec(),
        "seeds" => counts.iter().map(|c| c.n).collect::<Vec<_>>(),
        "hops" => counts.iter().map(|c| c.k).collect::<Vec<_>>(),
        "rate" => counts.iter().map(|c| if c.n == 0 { f64::NAN } else { c.rate() }).collect::<Vec<_>>(),
        "ci_lo" => ci.iter().map(|c| c.0).collect::<Vec<_>>(),
        "ci_hi" => ci.iter().map(|c| c.1).collect::<Vec<_>>(),
        "median_return" => medians,
        "fisher_p" => vec![p; 2],
        "power" => vec![power; 2],
    )
}
