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

use super::{distinct, env_order, select};
use crate::rlhf::Method;
use crate::stats::{Claim, FINAL_EVALS, Interval, compare_means, mean, median};
use crate::store::{NumColumns, num_column};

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

/// Per task and method of `set` with rows in the curves, stages ([`super::rlhf_stages_frame`])
/// and updates ([`super::rlhf_updates_frame`]) frames: the late-window means over seeds
/// and, for an adaptive method with Pref beside it, the comparisons of the module doc (`env`,
/// `loop`, `method`, [`REWARD_SIGNAL_NUMERIC`]; NaN where a row has no Pref to compare with),
/// one row per task, loop ([`super::loop_label`]) and method.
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
pub fn reward_signal_rows(
    curves: &DataFrame,
    stages: &DataFrame,
    updates: &DataFrame,
    set: &str,
) -> PolarsResult<(DataFrame, Vec<Vec<f64>>)> {
    let (mut env_c, mut loop_c, mut method_c) = (vec![], vec![], vec![]);
    let mut seed_finals = vec![];
    let mut num = NumColumns::new(REWARD_SIGNAL_NUMERIC);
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
                num.push(cells);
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

/// `tags` followed by the [`REWARD_SIGNAL_NUMERIC`] columns, as a frame.
pub fn with_signal_columns(mut tags: Vec<Column>, num: NumColumns) -> PolarsResult<DataFrame> {
    tags.extend(num.into_columns());
    DataFrame::new_infer_height(tags)
}
