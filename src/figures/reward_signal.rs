//! What PPO receives from each reward model, late in a run: a diagnostic of a return gap between
//! two losses that the return tables cannot explain (beyond the paper).
//!
//! Per run, over its **late window** (the evaluations, stages and updates with timesteps after
//! [`LATE_FROM`] of the run's budget):
//!
//! - the **scale** of r̂ against the true reward: the slope `a` of the least-squares line
//!   `r̂ ≈ a·r + b` over a rollout's live steps ([`crate::rlhf::OffsetFit`]), the median over the
//!   window's stages (a rollout whose true rewards barely vary gives a slope without meaning),
//!   measured on r̂ as the model predicts it, before any [`crate::rlhf::RewardTransform`]. Ada-Pref's
//!   r̂ is `d` where its loss sees `d/τ`, so with τ up to τmax its scale can exceed Pref's by up to
//!   τmax;
//! - the reward model's **test accuracy**, averaged over the window's stages;
//! - PPO's **value loss** and **explained variance** `1 − Var(R − V)/Var(R)`, averaged over the
//!   window's updates: how well the critic predicts returns of that r̂. PPO normalises
//!   advantages per minibatch, so r̂'s scale reaches the policy only through the critic and
//!   through the joint gradient clipping (`max_grad_norm` 0.5 over actor and critic);
//! - the **final return** (the mean of the last [`crate::stats::FINAL_EVALS`] evaluations).
//!
//! Over seeds, the slope and the value loss are medians (a seed whose robot stands still has a
//! meaningless slope in the thousands), the rest means. An adaptive row sets each of these
//! against the Pref row of the same set and task: the ratio of median slopes and of median value
//! losses, and adaptive − Pref for accuracy, explained variance and final return with the 95% interval of the inverted
//! label-permutation test over seeds ([`crate::stats::compare_means`]). These are associations across two groups of seeds, not
//! causes; the `matched` and `standardize` sets of the paper-scale plan test the causes.

use std::collections::BTreeMap;

use polars::prelude::*;

use super::cells::{FrameRow, fixed};
use super::rlhf::{distinct, env_order, select};
use super::style::method_label;
use super::table::{Align, Table, TableDoc};
use crate::rlhf::Method;
use crate::stats::{Claim, FINAL_EVALS, Interval, compare_means, mean, median};
use crate::store::num_column;

/// The late window starts at this fraction of a run's budget (the last third).
pub const LATE_FROM: f64 = 2.0 / 3.0;

/// One seed's late-window means.
#[derive(Clone, Copy, Debug, Default)]
struct SeedSignal {
    slope: f64,
    accuracy: f64,
    value_loss: f64,
    explained_variance: f64,
    final_return: f64,
}

/// Per seed, the values of `value` on the rows of `d` whose timesteps are at least `LATE_FROM`
/// of the seed's budget, reduced by `reduce`.
fn late(d: &DataFrame, value: &str, reduce: fn(&[f64]) -> f64) -> PolarsResult<BTreeMap<u64, f64>> {
    let (seed, t, budget, v) = (
        num_column(d, "seed")?,
        num_column(d, "timesteps")?,
        num_column(d, "budget")?,
        num_column(d, value)?,
    );
    let mut per: BTreeMap<u64, Vec<f64>> = BTreeMap::new();
    for i in 0..d.height() {
        if t[i] >= LATE_FROM * budget[i] && v[i].is_finite() {
            per.entry(seed[i] as u64).or_default().push(v[i]);
        }
    }
    Ok(per.into_iter().map(|(s, v)| (s, reduce(&v))).collect())
}

/// Each seed's final return: the mean of its last [`FINAL_EVALS`] evaluations.
fn final_returns(d: &DataFrame) -> PolarsResult<BTreeMap<u64, f64>> {
    let (seed, t, r) = (num_column(d, "seed")?, num_column(d, "timesteps")?, num_column(d, "mean_return")?);
    let mut per: BTreeMap<u64, Vec<(f64, f64)>> = BTreeMap::new();
    for i in 0..d.height() {
        per.entry(seed[i] as u64).or_default().push((t[i], r[i]));
    }
    Ok(per
        .into_iter()
        .map(|(s, mut pts)| {
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            (s, crate::stats::final_return(&pts, FINAL_EVALS))
        })
        .collect())
}

/// The seeds of `method` on `env` in `set` present in all three frames, with their signals.
fn seeds(
    curves: &DataFrame,
    stages: &DataFrame,
    updates: &DataFrame,
    set: &str,
    env: &str,
    method: &str,
) -> PolarsResult<Vec<SeedSignal>> {
    let (c, s, u) = (
        select(curves, set, env, method)?,
        select(stages, set, env, method)?,
        select(updates, set, env, method)?,
    );
    if c.height() == 0 || s.height() == 0 || u.height() == 0 {
        return Ok(vec![]);
    }
    let (slope, acc) = (late(&s, "rhat_slope", median)?, late(&s, "test_accuracy", mean)?);
    let (vl, ev) = (late(&u, "value_loss", mean)?, late(&u, "explained_variance", mean)?);
    let finals = final_returns(&c)?;
    Ok(finals
        .iter()
        .filter_map(|(seed, &final_return)| {
            Some(SeedSignal {
                slope: *slope.get(seed).unwrap_or(&f64::NAN),
                accuracy: *acc.get(seed)?,
                value_loss: *vl.get(seed)?,
                explained_variance: *ev.get(seed)?,
                final_return,
            })
        })
        .collect())
}

/// One row's [`REWARD_SIGNAL_NUMERIC`] cells: `rows`' means and, when `pref` has seeds, the
/// comparisons with it (NaN otherwise).
fn signal_cells(rows: &[SeedSignal], pref: &[SeedSignal]) -> [f64; 20] {
    let col = |v: &[SeedSignal], f: fn(&SeedSignal) -> f64| -> Vec<f64> { v.iter().map(f).collect() };
    let avg = |v: &[SeedSignal], f: fn(&SeedSignal) -> f64| mean(&col(v, f));
    let compare = !pref.is_empty();
    let diff = |f: fn(&SeedSignal) -> f64, seed| {
        if compare {
            let c = compare_means(&col(rows, f), &col(pref, f), Claim::direction(true), false, seed);
            (c.diff, c.ci, c.p)
        } else {
            (f64::NAN, Interval { lo: f64::NAN, hi: f64::NAN }, f64::NAN)
        }
    };
    let med = |v: &[SeedSignal], f: fn(&SeedSignal) -> f64| median(&col(v, f));
    let ratio = |f: fn(&SeedSignal) -> f64| if compare { med(rows, f) / med(pref, f) } else { f64::NAN };
    let (acc, acc_ci, acc_p) = diff(|s| s.accuracy, 31);
    let (ev, ev_ci, ev_p) = diff(|s| s.explained_variance, 32);
    let (fin, fin_ci, fin_p) = diff(|s| s.final_return, 33);
    [
        rows.len() as f64,
        med(rows, |s| s.slope),
        avg(rows, |s| s.accuracy),
        med(rows, |s| s.value_loss),
        avg(rows, |s| s.explained_variance),
        avg(rows, |s| s.final_return),
        ratio(|s| s.slope),
        ratio(|s| s.value_loss),
        acc,
        acc_ci.lo,
        acc_ci.hi,
        ev,
        ev_ci.lo,
        ev_ci.hi,
        fin,
        fin_ci.lo,
        fin_ci.hi,
        acc_p,
        ev_p,
        fin_p,
    ]
}

/// The numeric columns of [`reward_signal_frame`], in order.
pub const REWARD_SIGNAL_NUMERIC: [&str; 20] = [
    "seeds",
    "slope",
    "accuracy",
    "value_loss",
    "explained_variance",
    "final_return",
    "slope_ratio",
    "value_loss_ratio",
    "accuracy_diff",
    "accuracy_lo",
    "accuracy_hi",
    "ev_diff",
    "ev_lo",
    "ev_hi",
    "final_diff",
    "final_lo",
    "final_hi",
    "accuracy_p",
    "ev_p",
    "final_p",
];

/// Per task and method of `set` with rows in the curves, stages ([`super::rlhf::rlhf_stages_frame`])
/// and updates ([`super::rlhf::rlhf_updates_frame`]) frames: the late-window means over seeds
/// and, for an adaptive method with Pref beside it, the comparisons of the module doc (`env`,
/// `loop`, `method`, [`REWARD_SIGNAL_NUMERIC`]; NaN where a row has no Pref to compare with),
/// one row per task, loop ([`super::rlhf::loop_label`]) and method.
///
/// # Errors
/// A frame without the expected columns.
pub fn reward_signal_frame(
    curves: &DataFrame,
    stages: &DataFrame,
    updates: &DataFrame,
    set: &str,
) -> PolarsResult<DataFrame> {
    Ok(reward_signal_rows(curves, stages, updates, set)?.0)
}

/// The [`reward_signal_frame`] and, per row, the final return of each of its seeds, in seed order.
///
/// # Errors
/// A frame without the expected columns.
pub(super) fn reward_signal_rows(
    curves: &DataFrame,
    stages: &DataFrame,
    updates: &DataFrame,
    set: &str,
) -> PolarsResult<(DataFrame, Vec<Vec<f64>>)> {
    let (mut env_c, mut loop_c, mut method_c) = (vec![], vec![], vec![]);
    let mut seed_finals = vec![];
    let mut num: Vec<Vec<f64>> = vec![vec![]; REWARD_SIGNAL_NUMERIC.len()];
    let empty = [curves, stages, updates].iter().any(|d| d.height() == 0);
    let mut loops = if empty { vec![] } else { distinct(&select(updates, set, "", "")?, "loop") };
    loops.sort_by_key(|l| (l != "authors", l != "port", l.clone()));
    for lp in &loops {
        let by_loop = |d: &DataFrame| -> PolarsResult<DataFrame> {
            let mask = d.column("loop")?.str()?.equal(lp.as_str());
            d.filter(&mask)
        };
        let (curves, stages, updates) = (by_loop(curves)?, by_loop(stages)?, by_loop(updates)?);
        let (curves, stages, updates) = (&curves, &stages, &updates);
        for env in env_order(distinct(&select(updates, set, "", "")?, "env")) {
            let pref = seeds(curves, stages, updates, set, &env, Method::Pref.as_str())?;
            for m in [Method::Pref, Method::AdaPref, Method::AdaPrefQuad] {
                let rows = seeds(curves, stages, updates, set, &env, m.as_str())?;
                if rows.is_empty() {
                    continue;
                }
                let cells = signal_cells(&rows, if m == Method::Pref { &[] } else { &pref });
                env_c.push(env.clone());
                loop_c.push(lp.clone());
                method_c.push(m.as_str().to_string());
                seed_finals.push(rows.iter().map(|s| s.final_return).collect());
                for (c, x) in num.iter_mut().zip(cells) {
                    c.push(x);
                }
            }
        }
    }
    let tags = vec![
        Column::new("env".into(), env_c),
        Column::new("loop".into(), loop_c),
        Column::new("method".into(), method_c),
    ];
    Ok((with_signal_columns(tags, num)?, seed_finals))
}

/// `tags` followed by the [`REWARD_SIGNAL_NUMERIC`] columns, one vector each, as a frame.
pub(super) fn with_signal_columns(mut tags: Vec<Column>, num: Vec<Vec<f64>>) -> PolarsResult<DataFrame> {
    tags.extend(REWARD_SIGNAL_NUMERIC.iter().zip(num).map(|(n, v)| Column::new((*n).into(), v)));
    DataFrame::new_infer_height(tags)
}

/// A [`reward_signal_frame`] as a [`Table`].
///
/// # Errors
/// A frame without the expected columns.
pub fn reward_signal_table(f: &DataFrame) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let mut out = Table::new(&[
        ("task", L),
        ("loop", L),
        ("method", L),
        ("seeds", R),
        ("r̂ slope on r", R),
        ("slope ÷ Pref's", R),
        ("test accuracy", R),
        ("Δ accuracy [95% CI]", R),
        ("PPO value loss", R),
        ("value loss ÷ Pref's", R),
        ("explained variance", R),
        ("Δ explained variance [95% CI]", R),
        ("final return", R),
        ("Δ final [95% CI]", R),
    ]);
    let s = |c: &str| crate::store::str_column(f, c);
    let (env, lp, method) = (s("env")?, s("loop")?, s("method")?);
    for i in 0..f.height() {
        let r = FrameRow { frame: f, i };
        let acc = r.get("accuracy")?;
        out.row(vec![
            env[i].clone(),
            lp[i].clone(),
            method_label(&method[i]).to_string(),
            format!("{}", r.get("seeds")?),
            fixed(r.get("slope")?, 2),
            fixed(r.get("slope_ratio")?, 2),
            if acc.is_nan() { "–".into() } else { format!("{:.2}%", 100.0 * acc) },
            r.ci_p("accuracy_diff", "accuracy_lo", "accuracy_hi", "accuracy_p", 100.0, 2)?,
            fixed(r.get("value_loss")?, 0),
            fixed(r.get("value_loss_ratio")?, 2),
            fixed(r.get("explained_variance")?, 3),
            r.ci_p("ev_diff", "ev_lo", "ev_hi", "ev_p", 1.0, 3)?,
            fixed(r.get("final_return")?, 0),
            r.ci_p("final_diff", "final_lo", "final_hi", "final_p", 1.0, 0)?,
        ]);
    }
    Ok(out)
}

/// The caption of the reward-signal table for `set` under `data_dir`.
pub fn reward_signal_caption(set: &str, data_dir: &std::path::Path) -> String {
    format!(
        "What PPO receives from each reward model (beyond the paper), runs of `{}/rlhf/{set}/`, over each \
         run's last third of timesteps. r̂ slope on r: the least-squares slope of the predicted on the true \
         reward over a rollout's live steps, before any transform (`standardize`), median over the window's \
         stages (the reward model's own scale). Test \
         accuracy: mean over the window's stages. PPO value loss and explained variance (1 − Var(R − V) / \
         Var(R)): mean over the window's updates. Final return: the mean of the last {FINAL_EVALS} \
         evaluations. Over seeds: the median for slope and value loss (a seed that stands still has a \
         meaningless slope), else the mean; ratios are of the medians; Δ = adaptive − Pref with \
         the 95% interval of the inverted label-permutation test over seeds and that test's two-sided p (exact: every \
         split of the pooled seeds). Associations across seeds, not causes: see \
         `figures::reward_signal`.",
        data_dir.display()
    )
}

/// The whole document.
///
/// # Errors
/// A frame without the expected columns.
pub fn reward_signal_doc(f: &DataFrame, set: &str, data_dir: &std::path::Path) -> PolarsResult<TableDoc> {
    Ok(TableDoc::captioned(reward_signal_caption(set, data_dir), reward_signal_table(f)?))
}

/// The reward-signal tables of `sets` rebuilt from the run directories under
/// `<data_dir>/rlhf/`, as one document (for a notebook cell; nothing is written); a set
/// without runs says so.
///
/// # Errors
/// A run that cannot be read.
pub fn reward_signal_doc_all(
    data_dir: &std::path::Path,
    sets: &[&str],
) -> Result<super::table::TableDoc, super::FigureError> {
    let runs = super::rlhf::rlhf_runs(&data_dir.join("rlhf"))?;
    let curves = super::rlhf::rlhf_curves_frame(&runs)?;
    let stages = super::rlhf::rlhf_stages_frame(&runs)?;
    let updates = super::rlhf::rlhf_updates_frame(&runs)?;
    let mut blocks = vec![];
    for set in sets {
        let f = reward_signal_frame(&curves, &stages, &updates, set)?;
        if f.height() == 0 {
            blocks.push(super::table::Block::Text(format!(
                "No runs under {}/rlhf/{set} yet.",
                data_dir.display()
            )));
        } else {
            blocks.extend(reward_signal_doc(&f, set, data_dir)?.0);
        }
    }
    Ok(super::table::TableDoc(blocks))
}

/// [`reward_signal_doc_all`] as markdown.
///
/// # Errors
/// As [`reward_signal_doc_all`].
pub fn reward_signal_markdown(
    data_dir: &std::path::Path,
    sets: &[&str],
) -> Result<String, super::FigureError> {
    Ok(reward_signal_doc_all(data_dir, sets)?.markdown())
}
