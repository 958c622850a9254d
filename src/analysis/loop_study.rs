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

use std::collections::BTreeMap;
use std::path::Path;

use polars::prelude::*;

use super::rlhf_runs::{RunMeta, loop_label};
use crate::stats::{Curve, FINAL_EVALS, Summary, summarise};
use crate::store::{NumColumns, StoreError, finished_runs, num_column, read_parquet};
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

fn read_cols(dir: &Path, file: &str, cols: &[&str]) -> Result<Vec<Vec<f64>>, StoreError> {
    let path = dir.join(file);
    let (df, _) = read_parquet(&path)?;
    cols.iter()
        .map(|c| num_column(&df, c).map_err(|source| StoreError::Polars { path: path.clone(), source }))
        .collect()
}

fn mean(v: impl Iterator<Item = f64>) -> f64 {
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

fn method_name(r: &RunMeta) -> String {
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

/// One RLHF run's [`RunDiagnostics`], with what identifies it.
#[derive(Clone, Debug)]
pub struct Diagnostics {
    /// Task.
    pub env: String,
    /// Its loop ([`loop_label`]).
    pub loop_name: String,
    /// Its method.
    pub method: String,
    /// Its seed.
    pub seed: u64,
    /// How its Hopper episodes end ([`ending`]; `–` on the other tasks).
    pub ending: &'static str,
    /// What the run did.
    pub diagnostics: RunDiagnostics,
}

/// Every run's [`Diagnostics`], sorted by task, loop, method and seed. Per run, not per group:
/// seeds of one group can go opposite ways.
///
/// # Errors
/// A run whose frames cannot be read.
pub fn diagnostics(runs: &[RunMeta]) -> Result<Vec<Diagnostics>, StoreError> {
    let mut rows = vec![];
    for r in runs {
        let d = run_diagnostics(&r.dir)?;
        let env = r.config.ppo.env.as_str().to_string();
        let ending = if env == "hopper" { ending(d.final_eval_length) } else { "–" };
        rows.push(Diagnostics {
            env,
            loop_name: loop_label(&r.config),
            method: method_name(r),
            seed: r.config.ppo.seed,
            ending,
            diagnostics: d,
        });
    }
    rows.sort_by(|a, b| {
        (&a.env, &a.loop_name, &a.method, a.seed).cmp(&(&b.env, &b.loop_name, &b.method, b.seed))
    });
    Ok(rows)
}

/// The numeric columns of [`diagnostics_frame`], in order.
pub const DIAGNOSTICS_NUMERIC: [&str; 10] = [
    "final_eval_length",
    "final_return",
    "rhat_live_early",
    "rhat_live_late",
    "rhat_offset_early",
    "rhat_offset_late",
    "rhat_terminal_early",
    "rhat_terminal_late",
    "train_length_early",
    "train_length_late",
];

/// [`diagnostics`] as a frame: `env, loop, method, seed, ending`, then
/// [`DIAGNOSTICS_NUMERIC`].
///
/// # Errors
/// Never for rows [`diagnostics`] made (columns of equal length).
pub fn diagnostics_frame(rows: &[Diagnostics]) -> PolarsResult<DataFrame> {
    let mut num = NumColumns::new(DIAGNOSTICS_NUMERIC);
    for r in rows {
        let d = &r.diagnostics;
        num.push([
            d.final_eval_length,
            d.final_return,
            d.rhat_live.0,
            d.rhat_live.1,
            d.rhat_offset.0,
            d.rhat_offset.1,
            d.rhat_terminal.0,
            d.rhat_terminal.1,
            d.train_length.0,
            d.train_length.1,
        ]);
    }
    let mut columns = vec![
        Column::new("env".into(), rows.iter().map(|r| r.env.clone()).collect::<Vec<_>>()),
        Column::new("loop".into(), rows.iter().map(|r| r.loop_name.clone()).collect::<Vec<_>>()),
        Column::new("method".into(), rows.iter().map(|r| r.method.clone()).collect::<Vec<_>>()),
        Column::new("seed".into(), rows.iter().map(|r| r.seed).collect::<Vec<_>>()),
        Column::new("ending".into(), rows.iter().map(|r| r.ending.to_string()).collect::<Vec<_>>()),
    ];
    columns.extend(num.into_columns());
    DataFrame::new_infer_height(columns)
}

/// One reward offset `c` of the loop study's PPO runs (`offset/`): its seeds' return statistics
/// against `c = 0`, and how their episodes went.
#[derive(Clone, Debug)]
pub struct OffsetRow {
    /// The constant subtracted from every step's reward.
    pub c: f64,
    /// Runs.
    pub seeds: usize,
    /// Both kinds of return statistics, against the `c = 0` runs (none for those).
    pub summary: Summary,
    /// Mean training episode length over the first and the last 20k steps.
    pub train_length: (f64, f64),
    /// Mean final evaluation episode length.
    pub final_eval_length: f64,
}

/// The PPO runs under `root` (`offset/`) by their reward offset, ascending.
///
/// # Errors
/// A run whose config or frames cannot be read.
pub fn offset_rows(root: &Path) -> Result<Vec<OffsetRow>, StoreError> {
    // Per offset: each run's evaluation curve (timesteps, return) and its diagnostics.
    type Runs = Vec<(Vec<(f64, f64)>, RunDiagnostics)>;
    let mut by_c: BTreeMap<u64, Runs> = BTreeMap::new();
    for dir in finished_runs(root)? {
        let path = dir.join(file::CONFIG);
        let text =
            std::fs::read_to_string(&path).map_err(|source| StoreError::Io { path: path.clone(), source })?;
        let config: crate::ppo::PpoConfig = toml::from_str(&text)
            .map_err(|e| StoreError::Invalid { path: path.clone(), message: e.to_string() })?;
        let c = read_cols(&dir, file::EVALS, &[col::TIMESTEPS, col::eval::MEAN_RETURN])?;
        let curve: Vec<(f64, f64)> = c[0].iter().copied().zip(c[1].iter().copied()).collect();
        by_c.entry(config.reward_offset.to_bits()).or_default().push((curve, run_diagnostics(&dir)?));
    }
    let mut keys: Vec<u64> = by_c.keys().copied().collect();
    keys.sort_by(|a, b| f64::from_bits(*a).total_cmp(&f64::from_bits(*b)));
    let zero: Option<Vec<Vec<(f64, f64)>>> =
        by_c.get(&0f64.to_bits()).map(|v| v.iter().map(|(c, _)| c.clone()).collect());
    let mut out = vec![];
    for k in keys {
        let runs = &by_c[&k];
        let c = f64::from_bits(k);
        let curves: Vec<&Curve> = runs.iter().map(|(c, _)| c.as_slice()).collect();
        let base: Option<Vec<&Curve>> =
            zero.as_ref().filter(|_| c != 0.0).map(|z| z.iter().map(Vec::as_slice).collect());
        let d = |f: fn(&RunDiagnostics) -> f64| mean(runs.iter().map(|(_, d)| f(d)));
        out.push(OffsetRow {
            c,
            seeds: runs.len(),
            summary: summarise(&curves, base.as_deref()),
            train_length: (d(|d| d.train_length.0), d(|d| d.train_length.1)),
            final_eval_length: d(|d| d.final_eval_length),
        });
    }
    Ok(out)
}

/// [`offset_rows`] as a frame: `c, seeds, paper_return, final_return, final_ci_lo,
/// final_ci_hi, train_length_early, train_length_late, final_eval_length`.
///
/// # Errors
/// Never for rows [`offset_rows`] made.
pub fn offset_frame(rows: &[OffsetRow]) -> PolarsResult<DataFrame> {
    let mut num = NumColumns::new([
        "paper_return",
        "final_return",
        "final_ci_lo",
        "final_ci_hi",
        "train_length_early",
        "train_length_late",
        "final_eval_length",
    ]);
    for r in rows {
        let [paper, _, _, fin, lo, hi, _] = r.summary.values();
        num.push([paper, fin, lo, hi, r.train_length.0, r.train_length.1, r.final_eval_length]);
    }
    let mut columns = vec![
        Column::new("c".into(), rows.iter().map(|r| r.c).collect::<Vec<_>>()),
        Column::new("seeds".into(), rows.iter().map(|r| r.seeds as u32).collect::<Vec<_>>()),
    ];
    columns.extend(num.into_columns());
    DataFrame::new_infer_height(columns)
}
