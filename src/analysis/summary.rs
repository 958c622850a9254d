//! Per-run summaries of a folder of finished run directories, as frames (the numbers
//! `BENCHMARKS.md` quotes, printed by `examples/{ppo,rlhf}_summary.rs` and `rlhf_strength.rs`).

use std::path::Path;

use polars::prelude::*;

use crate::rlhf::{PairRecord, strength_bins};

use crate::stats::mean;

use crate::store::{StoreError, col, f64_column, file, finished_runs, num_column, read_parquet};

fn pol(path: &Path) -> impl Fn(PolarsError) -> StoreError + '_ {
    move |source| StoreError::Polars { path: path.to_path_buf(), source }
}

fn name(dir: &Path) -> String {
    dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
}

/// One row per finished PPO (or RLHF) run under `root`: `run, final_eval, mean_last5_eval,
/// train_seconds` (timesteps / the last update's SPS), `eval_seconds, final_sps`.
///
/// # Errors
/// A run's frames cannot be read or lack the columns.
pub fn ppo_run_summary(root: &Path) -> Result<DataFrame, StoreError> {
    let mut names: Vec<String> = vec![];
    let mut cols: [Vec<f64>; 5] = Default::default();
    for d in finished_runs(root)? {
        let (ev, _) = read_parquet(&d.join(file::EVALS))?;
        let (up, _) = read_parquet(&d.join(file::UPDATES))?;
        let r = f64_column(&ev, col::eval::MEAN_RETURN).map_err(pol(&d))?;
        let es = f64_column(&ev, col::eval::SECONDS).map_err(pol(&d))?;
        let sps = f64_column(&up, col::update::SPS).map_err(pol(&d))?;
        let ts = num_column(&up, col::TIMESTEPS).map_err(pol(&d))?;
        let (Some(&last_r), Some(&last_sps), Some(&last_t)) = (r.last(), sps.last(), ts.last()) else {
            continue;
        };
        names.push(name(&d));
        let values =
            [last_r, mean(&r[r.len().saturating_sub(5)..]), last_t / last_sps, es.iter().sum(), last_sps];
        for (c, v) in cols.iter_mut().zip(values) {
            c.push(v);
        }
    }
    let [a, b, c, d, e] = cols;
    df!(
        "run" => names, "final_eval" => a, "mean_last5_eval" => b, "train_seconds" => c,
        "eval_seconds" => d, "final_sps" => e,
    )
    .map_err(pol(root))
}

/// One row per finished RLHF run under `root`: `run, final_eval, best_eval, mean_accuracy,
/// mean_ece` (over the run's stages), `last_tau_mean, last_at_tau0, last_at_taumax` (the last
/// stage), `final_sps`.
///
/// # Errors
/// A run's frames cannot be read or lack the columns.
pub fn rlhf_run_summary(root: &Path) -> Result<DataFrame, StoreError> {
    let mut names = vec![];
    let mut cols: [Vec<f64>; 8] = Default::default();
    for d in finished_runs(root)?.into_iter().filter(|d| d.join(file::STAGES).exists()) {
        let (ev, _) = read_parquet(&d.join(file::EVALS))?;
        let (st, _) = read_parquet(&d.join(file::STAGES))?;
        let (up, _) = read_parquet(&d.join(file::UPDATES))?;
        let r = f64_column(&ev, col::eval::MEAN_RETURN).map_err(pol(&d))?;
        let s = |c| f64_column(&st, c).map_err(pol(&d));
        let (acc, ece) = (s(col::stage::TEST_ACCURACY)?, s(col::stage::TEST_ECE)?);
        let (tm, t0, tx) = (s(col::stage::TAU_MEAN)?, s(col::stage::TAU_AT_MIN)?, s(col::stage::TAU_AT_MAX)?);
        let sps = f64_column(&up, col::update::SPS).map_err(pol(&d))?;
        let last = |v: &[f64]| v.last().copied().unwrap_or(f64::NAN);
        names.push(name(&d));
        let values = [
            last(&r),
            r.iter().copied().fold(f64::MIN, f64::max),
            mean(&acc),
            mean(&ece),
            last(&tm),
            last(&t0),
            last(&tx),
            last(&sps),
        ];
        for (c, v) in cols.iter_mut().zip(values) {
            c.push(v);
        }
    }
    let [a, b, c, d, e, f, g, h] = cols;
    df!(
        "run" => names, "final_eval" => a, "best_eval" => b, "mean_accuracy" => c, "mean_ece" => d,
        "last_tau_mean" => e, "last_at_tau0" => f, "last_at_taumax" => g, "final_sps" => h,
    )
    .map_err(pol(root))
}

/// τ and the learned reward gap against preference strength per finished RLHF run under
/// `root`: the recorded test pairs of its last stage in `bins` equal-count bins of the true
/// difference ([`strength_bins`]); rows `run, pairs, bin, strength, tau, learned_gap`.
///
/// # Errors
/// A run's pairs cannot be read or lack the columns.
pub fn strength_summary(root: &Path, bins: usize) -> Result<DataFrame, StoreError> {
    let (mut runs, mut counts, mut bin_ids): (Vec<String>, Vec<u64>, Vec<u32>) = Default::default();
    let mut cols: [Vec<f64>; 3] = Default::default();
    for d in finished_runs(root)?.into_iter().filter(|d| d.join(file::PAIRS).exists()) {
        let (df, _) = read_parquet(&d.join(file::PAIRS))?;
        let c = |n| num_column(&df, n).map_err(pol(&d));
        let (stage, t, l, tau) = (
            c(col::rlhf_pair::STAGE)?,
            c(col::rlhf_pair::TRUE_DIFF)?,
            c(col::rlhf_pair::LEARNED_DIFF)?,
            c(col::rlhf_pair::TAU)?,
        );
        let last = stage.iter().copied().fold(f64::MIN, f64::max);
        let pairs: Vec<PairRecord> = (0..t.len())
            .filter(|&i| stage[i] == last)
            .map(|i| PairRecord { true_diff: t[i] as f32, learned_diff: l[i] as f32, tau: tau[i] as f32 })
            .collect();
        for (k, (s, m, g)) in strength_bins(&pairs, bins).into_iter().enumerate() {
            runs.push(name(&d));
            counts.push(pairs.len() as u64);
            bin_ids.push(k as u32);
            for (c, v) in cols.iter_mut().zip([s, m, g]) {
                c.push(v);
            }
        }
    }
    let [strength, tau, gap] = cols;
    df!(
        "run" => runs, "pairs" => counts, "bin" => bin_ids, "strength" => strength, "tau" => tau,
        "learned_gap" => gap,
    )
    .map_err(pol(root))
}
