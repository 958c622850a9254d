//! The tables of the loop study (issue 13; SPEC §5), from run directories under
//! `<data>/loop/` made by `benches/loop_study.sh`:
//!
//! - `order/`: the paper preset under the authors' loop and under this port's original one;
//! - `remedy/`: Hopper under the authors' loop with a remedy beyond the paper, beside the
//!   `order/` runs of the authors' loop cut at the same budget;
//! - `offset/`: PPO on Hopper's true reward minus a constant `c` per step.
//!
//! Every table carries the paper's statistic and the robust ones ([`crate::stats`]), how the
//! episodes ended (Hopper), and how the learned reward sat against the true one
//! ([`crate::rlhf::OffsetFit`], early and late stages).

use std::path::Path;

use polars::prelude::*;

use super::rlhf_runs::{RunMeta, loop_label};
use crate::stats::FINAL_EVALS;
use crate::store::{StoreError, num_column, read_parquet};
use crate::store::{col, file};

/// Updates (and stages) averaged as "late": the last 10 (20,480 timesteps); training lengths
/// are also averaged over the first 10.
pub const EARLY_UPDATES: usize = 10;

/// The stages whose r̂ fit is "early": the 11th to the 40th rollout (≈ 20k–82k timesteps),
/// after the episodes first shorten and before a collapse locks in. (The first stages are
/// noisy: the untrained model's slope is ≈ 0, so its `b / a` means nothing.)
pub const EARLY_STAGES: std::ops::Range<usize> = 10..40;

/// How a run's final policy ends its evaluation episodes (Hopper): the mean length of the last
/// [`FINAL_EVALS`] evaluations below 20 steps is a collapse (it falls at once), 1000 is the
/// full horizon.
pub fn ending(final_length: f64) -> &'static str {
    if final_length < 20.0 {
        "collapsed"
    } else if final_length >= 999.5 {
        "full"
    } else {
        "short"
    }
}

pub fn read_cols(dir: &Path, file: &str, cols: &[&str]) -> Result<Vec<Vec<f64>>, StoreError> {
    let path = dir.join(file);
    let (df, _) = read_parquet(&path)?;
    cols.iter()
        .map(|c| num_column(&df, c).map_err(|source| StoreError::Polars { path: path.clone(), source }))
        .collect()
}

pub fn mean(v: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = v.filter(|x| !x.is_nan()).collect();
    crate::stats::mean(&v)
}

/// One run's episode and offset diagnostics.
#[derive(Clone, Debug, PartialEq)]
pub struct RunDiagnostics {
    /// Mean training episode length over the first [`EARLY_UPDATES`] updates, and the last.
    pub train_length: (f64, f64),
    /// Mean evaluation episode length of the last [`FINAL_EVALS`] evaluations.
    pub final_eval_length: f64,
    /// Median live-step r̂ over the [`EARLY_STAGES`] and over the last [`EARLY_UPDATES`]
    /// stages (NaN for PPO runs).
    pub rhat_live: (f64, f64),
    /// Median terminal-step r̂, early and late.
    pub rhat_terminal: (f64, f64),
    /// Median offset `b / a`, early and late.
    pub rhat_offset: (f64, f64),
    /// Mean of the last [`FINAL_EVALS`] evaluation returns.
    pub final_return: f64,
}

/// Reads a run directory's diagnostics (`updates.parquet`, `evals.parquet`, and
/// `stages.parquet` when present).
pub fn run_diagnostics(dir: &Path) -> Result<RunDiagnostics, StoreError> {
    let [len] = <[Vec<f64>; 1]>::try_from(read_cols(dir, file::UPDATES, &[col::update::EPISODIC_LENGTH])?)
        .expect("one column");
    let [ev_len, ev_ret] = <[Vec<f64>; 2]>::try_from(read_cols(
        dir,
        file::EVALS,
        &[col::eval::MEAN_LENGTH, col::eval::MEAN_RETURN],
    )?)
    .expect("two columns");
    let k = EARLY_UPDATES;
    let ends = |v: &[f64]| {
        (mean(v.iter().take(k).copied()), mean(v.iter().skip(v.len().saturating_sub(k)).copied()))
    };
    let stage_ends = |v: &[f64]| {
        let early = v.get(EARLY_STAGES.start..EARLY_STAGES.end.min(v.len())).unwrap_or(&[]);
        (crate::stats::median(early), crate::stats::median(&v[v.len().saturating_sub(k)..]))
    };
    let nan = (f64::NAN, f64::NAN);
    let (mut live, mut term, mut off) = (nan, nan, nan);
    if dir.join(file::STAGES).exists() {
        let (df, _) = read_parquet(&dir.join(file::STAGES))?;
        if df.column(col::stage::LIVE_MEAN).is_ok() {
            let c = read_cols(
                dir,
                file::STAGES,
                &[col::stage::LIVE_MEAN, col::stage::TERMINAL_MEAN, col::stage::OFFSET],
            )?;
            (live, term, off) = (stage_ends(&c[0]), stage_ends(&c[1]), stage_ends(&c[2]));
        }
    }
    Ok(RunDiagnostics {
        train_length: ends(&len),
        final_eval_length: mean(ev_len.iter().skip(ev_len.len().saturating_sub(FINAL_EVALS)).copied()),
        rhat_live: live,
        rhat_terminal: term,
        rhat_offset: off,
        final_return: mean(ev_ret.iter().skip(ev_ret.len().saturating_sub(FINAL_EVALS)).copied()),
    })
}

pub fn method_name(r: &RunMeta) -> String {
    serde_json::to_value(r.config.reward_model.method)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// Rows of `df` in `set`, and (when `with` is given) rows of `with.0` on Hopper under the
/// authors' loop up to `with.1` timesteps, relabelled as `set`.
pub fn with_baseline(df: &DataFrame, set: &str, with: Option<(&str, f64)>) -> PolarsResult<DataFrame> {
    if df.height() == 0 {
        return Ok(df.clone());
    }
    let mut out = df.filter(&df.column("set")?.str()?.equal(set))?;
    if let Some((from, budget)) = with {
        let mask = df.column("set")?.str()?.equal(from)
            & df.column("env")?.str()?.equal("hopper")
            & df.column("loop")?.str()?.equal("authors")
            & df.column("timesteps")?.f64()?.lt_eq(budget);
        let mut extra = df.filter(&mask)?;
        extra.with_column(Column::new("set".into(), vec![set.to_string(); extra.height()]))?;
        extra.with_column(Column::new("budget".into(), vec![budget as u64; extra.height()]))?;
        out.vstack_mut_owned(extra)?;
    }
    Ok(out)
}

/// One Hopper run's curves for [`OffsetPlot`]: `(timesteps, b/a)` per stage, `(timesteps,
/// training episode length)` per update, its loop and whether it collapsed.
#[derive(Clone, Debug)]
pub struct OffsetCurves {
    /// Its loop ([`crate::analysis::loop_label`]).
    pub loop_name: String,
    /// Its method (`pref`, `ada-pref`, …).
    pub method: String,
    /// Its seed.
    pub seed: u64,
    /// The `authors` loop (drawn solid; others dashed).
    pub authors: bool,
    /// Its final policy falls at once ([`ending`] is `collapsed`).
    pub collapsed: bool,
    /// The r̂ offset per stage.
    pub offset: Vec<(f64, f64)>,
    /// The training episode length per update.
    pub length: Vec<(f64, f64)>,
}

/// The Hopper runs of `runs` as [`OffsetCurves`].
pub fn offset_curves(runs: &[RunMeta]) -> Result<Vec<OffsetCurves>, StoreError> {
    let mut out = vec![];
    for r in runs.iter().filter(|r| r.config.ppo.env == crate::envs::EnvName::Hopper) {
        let st = read_cols(&r.dir, file::STAGES, &[col::TIMESTEPS, col::stage::OFFSET])?;
        let up = read_cols(&r.dir, file::UPDATES, &[col::TIMESTEPS, col::update::EPISODIC_LENGTH])?;
        let d = run_diagnostics(&r.dir)?;
        let lp = loop_label(&r.config);
        out.push(OffsetCurves {
            authors: lp == "authors",
            method: method_name(r),
            seed: r.config.ppo.seed,
            loop_name: lp,
            collapsed: ending(d.final_eval_length) == "collapsed",
            offset: st[0].iter().copied().zip(st[1].iter().copied()).filter(|p| p.1.is_finite()).collect(),
            length: up[0].iter().copied().zip(up[1].iter().copied()).filter(|p| p.1.is_finite()).collect(),
        });
    }
    Ok(out)
}
