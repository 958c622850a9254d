//! The authors' own code beside ours under one protocol: can "the method does not do what the
//! paper says" be told from "this port differs from the paper's stack"?
//!
//! The authors' runs are their unchanged `robotic_control/` code on PyBullet 3.2.7
//! (`benches/authors/run_authors.py`), converted to `data/authors/rlhf/<budget>/<task>-<method>-s<seed>/`
//! `evals.parquet` (the same columns as ours). Ours are the paper-scale study's `seg1` runs
//! (Table 5's settings, the authors' loop), read up to the same budget: a run's first `B`
//! timesteps do not depend on its total (checked: a 300k Hopper run's evaluations equal the first
//! 300k of its 3M run). Both evaluate 20 deterministic episodes every 10k timesteps (theirs at
//! multiples of 10,000 steps, ours at the first rollout boundary past each multiple of 10,240).
//!
//! Per task and method, each stack's final return (mean of the last 5 evaluations within the
//! budget) with its t interval, the paper's statistic within the budget, and on
//! [`super::paper_tables::BIMODAL_TASKS`] the seeds that learn with their exact interval. Then
//! ours − theirs:
//!
//! - the difference of final returns with the 95% interval of the inverted label-permutation
//!   test and its two-sided p ([`crate::stats::compare_means`]);
//! - **verdict**: `differs` (ours higher / lower) where p < 0.05; `equivalent within ±m` where
//!   the two one-sided tests at 5% both reject, i.e. the 90% inverted interval lies inside
//!   `±m`, with `m` = [`EQUIVALENCE_MARGIN`] × the authors' Pref mean final return on that task,
//!   fixed before the runs; otherwise `undecided at this n`, with the largest difference the 95%
//!   interval rules out. A non-significant difference is never called agreement.
//!
//! On adaptive rows, each stack's own gap Ada-Pref − Pref (final returns), with its interval and
//! p, so the paper's claim can be read within the authors' stack itself.

use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::paper_tables::{BIMODAL_TASKS, SUCCESS_LENGTH};
use super::select;
use super::stack::{Tagged, stack};
use crate::rlhf::Method;

use crate::stats::{
    Claim, Count, LEVEL, clopper_pearson, compare_means, final_return, mean, paper_return, t_interval,
    two_sample_means,
};

use crate::store::{NumColumns, StoreError, file, num_column};

/// The equivalence margin, as a share of the authors' Pref mean final return on the task.
pub const EQUIVALENCE_MARGIN: f64 = 0.10;

/// Our set the authors' runs are compared with (Table 5's settings, the authors' loop).
pub const OURS_SET: &str = "seg1";

/// The folder of the authors' runs on PyBullet, under the authors' data folder.
pub const ON_PYBULLET: &str = "rlhf";

/// One converted run of the authors' code.
struct AuthorsRun {
    dir: PathBuf,
    set: String,
    env: String,
    method: String,
    seed: u64,
    budget: u64,
}

impl Tagged for AuthorsRun {
    fn dir(&self) -> &Path {
        &self.dir
    }
    fn tags(&self, rows: usize) -> Vec<Column> {
        vec![
            Column::new("set".into(), vec![self.set.as_str(); rows]),
            Column::new("env".into(), vec![self.env.as_str(); rows]),
            Column::new("method".into(), vec![self.method.as_str(); rows]),
            Column::new("seed".into(), vec![self.seed; rows]),
            Column::new("budget".into(), vec![self.budget; rows]),
        ]
    }
}

/// The runs under `<root>/<budget>/<task>-<method>-s<seed>/` that hold `evals.parquet`,
/// their tags read from the frame's provenance (`task`, `method`, `seed`, `settings.rl_steps`).
fn authors_runs(root: &Path) -> Result<Vec<AuthorsRun>, StoreError> {
    let mut out = vec![];
    if !root.is_dir() {
        return Ok(out);
    }
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |source| StoreError::Io { path: p.clone(), source }
    };
    let mut sets: Vec<PathBuf> = std::fs::read_dir(root)
        .map_err(io(root))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    sets.sort();
    for set in sets {
        let mut runs: Vec<PathBuf> = std::fs::read_dir(&set)
            .map_err(io(&set))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.join(file::EVALS).exists())
            .collect();
        runs.sort();
        for dir in runs {
            let path = dir.join(file::EVALS);
            let p = crate::store::read_provenance(&path)?;
            let bad = |what: &str| StoreError::Invalid {
                path: path.clone(),
                message: format!("provenance lacks {what}"),
            };
            let text = |k: &str| p[k].as_str().map(str::to_string).ok_or_else(|| bad(k));
            out.push(AuthorsRun {
                set: set.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
                env: text("task")?,
                method: text("method")?,
                seed: p["seed"].as_u64().ok_or_else(|| bad("seed"))?,
                budget: p["settings"]["rl_steps"].as_u64().ok_or_else(|| bad("settings.rl_steps"))?,
                dir,
            });
        }
    }
    Ok(out)
}

/// `set, env, method, seed, budget, timesteps, mean_return, mean_length` of every authors' run
/// under `<dir>/rlhf/` (empty when there is none).
///
/// # Errors
/// A run that cannot be read.
pub fn authors_curves_frame(dir: &Path) -> Result<DataFrame, StoreError> {
    curves_under(&dir.join(ON_PYBULLET))
}

/// The authors' runs under `<authors_dir>/<folder>/` ([`ON_PYBULLET`], or the swap's
/// [`super::peer_swap::ON_ADAPREF`]): their curves ([`authors_curves_frame`]'s columns) and
/// reward-model stages (`set, env, method, seed, budget, timesteps, test_accuracy, tau_mean,
/// tau_at_min`: per stage, the reward model's accuracy on the run's test pairs, the mean τ of its
/// training pairs and the share of them whose τ sits at τ0, NaN for Pref), both empty when there
/// is none.
///
/// # Errors
/// A run that cannot be read.
pub fn frames_under(authors_dir: &Path, folder: &str) -> Result<(DataFrame, DataFrame), StoreError> {
    let root = authors_dir.join(folder);
    Ok((curves_under(&root)?, stages_under(&root)?))
}

/// The budget of `env`'s runs in `mine` (the largest any was given), and ours: our evaluation
/// at the budget falls on the first rollout boundary past it.
pub(super) fn budgets(mine: &DataFrame, env: &str) -> PolarsResult<(f64, f64)> {
    let budget = num_column(&select(mine, "", env, "")?, "budget")?.into_iter().fold(0.0, f64::max);
    Ok((budget, (budget / 2048.0).ceil() * 2048.0))
}

/// [`authors_curves_frame`] of the runs under `root` (`<root>/<budget>/<run>/`).
fn curves_under(root: &Path) -> Result<DataFrame, StoreError> {
    stack(&authors_runs(root)?, file::EVALS, |_, df| {
        use crate::store::col;
        DataFrame::new_infer_height(vec![
            df.column(col::TIMESTEPS)?.cast(&DataType::Float64)?.with_name("timesteps".into()),
            df.column(col::eval::MEAN_RETURN)?.clone().with_name("mean_return".into()),
            df.column(col::eval::MEAN_LENGTH)?.cast(&DataType::Float64)?.with_name("mean_length".into()),
        ])
    })
}

/// `set, env, method, seed, budget, timesteps, test_accuracy, tau_mean, tau_at_min` of every run
/// under `root`: per reward-model stage, its test accuracy, the mean τ of the stage's training
/// pairs and the share of them whose τ sits at τ0 (NaN for Pref).
fn stages_under(root: &Path) -> Result<DataFrame, StoreError> {
    stack(&authors_runs(root)?, file::STAGES, |_, df| {
        DataFrame::new_infer_height(vec![
            df.column(crate::store::col::TIMESTEPS)?.cast(&DataType::Float64)?.with_name("timesteps".into()),
            df.column("rm_accuracy")?.clone().with_name("test_accuracy".into()),
            df.column("tau_mean")?.clone().with_name("tau_mean".into()),
            df.column("tau_at_min")?.clone().with_name("tau_at_min".into()),
        ])
    })
}

/// One stack's seeds on a task and method up to `budget` timesteps: per seed, the curve and
/// the final mean episode length.
pub(super) struct Seeds {
    pub(super) curves: Vec<Vec<(f64, f64)>>,
    lengths: Vec<f64>,
}

impl Seeds {
    pub(super) fn read(
        df: &DataFrame,
        set: &str,
        env: &str,
        method: &str,
        budget: f64,
    ) -> PolarsResult<Self> {
        let d = select(df, set, env, method)?;
        let mut by: std::collections::BTreeMap<u64, Vec<(f64, f64, f64)>> = Default::default();
        if d.height() > 0 {
            let (s, t, r, l) = (
                num_column(&d, "seed")?,
                num_column(&d, "timesteps")?,
                num_column(&d, "mean_return")?,
                num_column(&d, "mean_length")?,
            );
            for i in 0..d.height() {
                if t[i] <= budget {
                    by.entry(s[i] as u64).or_default().push((t[i], r[i], l[i]));
                }
            }
        }
        let mut out = Seeds { curves: vec![], lengths: vec![] };
        for mut pts in by.into_values() {
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            out.curves.push(pts.iter().map(|p| (p.0, p.1)).collect());
            let l: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, p.2)).collect();
            out.lengths.push(final_return(&l, crate::stats::FINAL_EVALS));
        }
        Ok(out)
    }

    pub(super) fn finals(&self) -> Vec<f64> {
        self.curves.iter().map(|c| final_return(c, crate::stats::FINAL_EVALS)).collect()
    }

    fn paper(&self) -> f64 {
        let c: Vec<&[(f64, f64)]> = self.curves.iter().map(Vec::as_slice).collect();
        paper_return(&c).map_or(f64::NAN, |p| p.best)
    }
}

/// The numeric columns of [`peer_frame`], in order.
pub const PEER_NUMERIC: [&str; 24] = [
    "budget",
    "authors_seeds",
    "ours_seeds",
    "authors_final",
    "authors_lo",
    "authors_hi",
    "ours_final",
    "ours_lo",
    "ours_hi",
    "authors_paper",
    "ours_paper",
    "authors_learn",
    "ours_learn",
    "diff",
    "diff_lo",
    "diff_hi",
    "diff_p",
    "margin",
    "ruled_out",
    "authors_gap",
    "authors_gap_lo",
    "authors_gap_hi",
    "authors_gap_p",
    "ours_gap",
];

/// The comparison of the authors' runs of budget `set` (`1m`, `300k`) with ours
/// ([`OURS_SET`] in `ours`, an [`super::rlhf_curves_frame`] with `mean_length`): one row
/// per task and method the authors' runs hold, with `env`, `method`, `verdict` and
/// [`PEER_NUMERIC`] (module doc), then `ours_gap_lo`, `ours_gap_hi`, `ours_gap_p` and the
/// learners' intervals `authors_learn_lo/hi`, `ours_learn_lo/hi`.
///
/// # Errors
/// A frame without the expected columns.
pub fn peer_frame(authors: &DataFrame, ours: &DataFrame, set: &str) -> PolarsResult<DataFrame> {
    let (mut env_c, mut method_c, mut verdict_c) = (vec![], vec![], vec![]);
    let extra = [
        "ours_gap_lo",
        "ours_gap_hi",
        "ours_gap_p",
        "authors_learn_lo",
        "authors_learn_hi",
        "ours_learn_lo",
        "ours_learn_hi",
    ];
    let mut num = NumColumns::new(PEER_NUMERIC.iter().chain(&extra));
    let nan = f64::NAN;
    let mine = select(authors, set, "", "")?;
    let envs = super::env_order(super::distinct(&mine, "env"));
    for env in envs {
        let (budget, ours_budget) = budgets(&mine, &env)?;
        let pref_a = Seeds::read(&mine, "", &env, Method::Pref.as_str(), budget)?;
        let pref_o = Seeds::read(ours, OURS_SET, &env, Method::Pref.as_str(), ours_budget)?;
        let margin = EQUIVALENCE_MARGIN * mean(&pref_a.finals()).abs();
        for method in [Method::Pref.as_str(), Method::AdaPref.as_str()] {
            let a = Seeds::read(&mine, "", &env, method, budget)?;
            if a.curves.is_empty() {
                continue;
            }
            let o = Seeds::read(ours, OURS_SET, &env, method, ours_budget)?;
            let (fa, fo) = (a.finals(), o.finals());
            let (ca, co) = (t_interval(&fa, LEVEL), t_interval(&fo, LEVEL));
            let bimodal = BIMODAL_TASKS.contains(&env.as_str());
            let learn = |s: &Seeds| Count::reaching(&s.lengths, SUCCESS_LENGTH);
            let learn_ci = |s: &Seeds| {
                if bimodal && !s.lengths.is_empty() {
                    clopper_pearson(learn(s), LEVEL)
                } else {
                    crate::stats::Interval { lo: nan, hi: nan }
                }
            };
            let (d, verdict, ruled) = if fo.is_empty() {
                (crate::stats::Comparison::NONE, "no runs of ours".to_string(), nan)
            } else {
                let d = compare_means(&fo, &fa, Claim::direction(true), false, 41);
                let tost = two_sample_means(&fo, &fa, 42).interval(1.0 - 2.0 * crate::stats::ALPHA);
                let ruled = d.ci.lo.abs().max(d.ci.hi.abs());
                let v = if d.p < crate::stats::ALPHA {
                    format!("differs (ours {})", if d.diff > 0.0 { "higher" } else { "lower" })
                } else if -margin < tost.lo && tost.hi < margin {
                    format!("equivalent within ±{margin:.0}")
                } else {
                    "undecided at this n".to_string()
                };
                (d, v, ruled)
            };
            let adaptive = method != Method::Pref.as_str();
            let gap = |x: &Seeds, y: &Seeds| {
                if adaptive && !x.curves.is_empty() && !y.curves.is_empty() {
                    compare_means(&x.finals(), &y.finals(), Claim::direction(true), false, 43)
                } else {
                    crate::stats::Comparison::NONE
                }
            };
            let (ga, go) = (gap(&a, &pref_a), gap(&o, &pref_o));
            let count = |s: &Seeds| if bimodal && !s.lengths.is_empty() { learn(s).k as f64 } else { nan };
            let (la, lo) = (learn_ci(&a), learn_ci(&o));
            let cells = [
                budget,
                fa.len() as f64,
                fo.len() as f64,
                mean(&fa),
                ca.lo,
                ca.hi,
                mean(&fo),
                co.lo,
                co.hi,
                a.paper(),
                if o.curves.is_empty() { nan } else { o.paper() },
                count(&a),
                count(&o),
                d.diff,
                d.ci.lo,
                d.ci.hi,
                d.p,
                margin,
                ruled,
                ga.diff,
                ga.ci.lo,
                ga.ci.hi,
                ga.p,
                go.diff,
                go.ci.lo,
                go.ci.hi,
                go.p,
                la.lo,
                la.hi,
                lo.lo,
                lo.hi,
            ];
            num.push(cells);
            env_c.push(env.clone());
            method_c.push(method.to_string());
            verdict_c.push(verdict);
        }
    }
    let mut cols = vec![
        Column::new("env".into(), env_c),
        Column::new("method".into(), method_c),
        Column::new("verdict".into(), verdict_c),
    ];
    cols.extend(num.into_columns());
    DataFrame::new_infer_height(cols)
}
