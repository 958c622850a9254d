//! A candidate simulator model, tried with our loop at the authors' budget: is HalfCheetah's
//! reversal (Ada-Pref below Pref in our runs, above it in the authors' code on PyBullet) the
//! robot model's?
//!
//! The swap placed the reversal in our robot (`table_peer_swap_1m.md`). A candidate model —
//! here `cheetah-iterations-8`, the cheetah's joints solved with more iterations
//! ([`crate::envs::CHEETAH_SOLVER_ITERATIONS`]) — is tried by running our loop on it, Pref and
//! Ada-Pref with Table 5's settings, at the authors' budget (`benches/cheetah_model_probe.sh`,
//! runs under `data/model_probe/<sim>/<budget>/<run>/`). Three stacks are compared: the
//! authors' code on PyBullet, ours on the paper-scale model (set [`OURS_SET`], read up to the
//! same budget) and ours on the candidate. Per method, each stack's final return (mean of the
//! last 5 evaluations within the budget) with its t interval, candidate − authors and
//! candidate − old model with the inverted label-permutation interval and p; then each stack's
//! gap Ada-Pref − Pref with its interval and p, and the gap's change (candidate − authors,
//! candidate − old model) as a difference in differences with its Welch t interval. Verdicts:
//! `differs` (with the direction) where p < 0.05 or the interval excludes 0, otherwise
//! `undecided at this n`; a non-significant difference is not called agreement.
//!
//! Fixed before the candidate's runs were read: the budget (1M, the authors' runs), the seeds
//! (0–9), the quantity (final return, the peer tables' statistic) and the question — does the
//! candidate's gap differ from the old model's, and from the authors'?

use polars::prelude::*;

use super::peer_accuracy::did_verdict;
use super::peer_authors::{OURS_SET, Seeds, budgets};
use super::peer_swap::{test, verdict};
use super::select;
use crate::rlhf::Method;
use crate::stats::{Comparison, Interval, LEVEL, difference_in_differences_t, mean, t_interval};
use crate::store::NumColumns;

/// The numeric columns of [`model_probe_frame`], after `env`, `quantity` and the two verdicts.
pub const PROBE_NUMERIC: [&str; 24] = [
    "budget",
    "authors_n",
    "old_n",
    "new_n",
    "authors",
    "authors_lo",
    "authors_hi",
    "old",
    "old_lo",
    "old_hi",
    "new",
    "new_lo",
    "new_hi",
    "gap_p_authors",
    "gap_p_old",
    "gap_p_new",
    "vs_authors",
    "vs_authors_lo",
    "vs_authors_hi",
    "vs_authors_p",
    "vs_old",
    "vs_old_lo",
    "vs_old_hi",
    "vs_old_p",
];

/// The quantities, in the table's order.
pub const QUANTITIES: [&str; 3] = ["final return, Pref", "final return, Ada-Pref", "Ada-Pref − Pref"];

/// The three stacks' runs of one task.
struct Stacks {
    authors: [Vec<f64>; 2],
    old: [Vec<f64>; 2],
    new: [Vec<f64>; 2],
}

/// The comparison (module doc): one row per task the candidate's runs hold and quantity
/// ([`QUANTITIES`]), with `env`, `quantity`, `vs_authors_verdict`, `vs_old_verdict` and
/// [`PROBE_NUMERIC`]. `authors` holds the authors' runs on PyBullet of budget `set` (an
/// [`super::peer_authors::frames_under`] curves frame), `old` ours on the paper-scale model
/// (set [`OURS_SET`]), `new` ours on the candidate (set `set`); on the gap row the stack
/// columns are the gaps with the permutation interval, and `vs_*` the differences in
/// differences with their t interval (p NaN).
///
/// # Errors
/// A frame without the expected columns.
pub fn model_probe_frame(
    authors: &DataFrame,
    old: &DataFrame,
    new: &DataFrame,
    set: &str,
) -> PolarsResult<DataFrame> {
    let (mut env_c, mut quantity_c, mut vs_authors_c, mut vs_old_c) = (vec![], vec![], vec![], vec![]);
    let mut num = NumColumns::new(PROBE_NUMERIC.iter());
    let theirs = select(authors, set, "", "")?;
    let mine = select(new, set, "", "")?;
    for env in super::env_order(super::distinct(&mine, "env")) {
        if select(&theirs, "", &env, "")?.height() == 0 {
            continue;
        }
        let (budget, ours_budget) = budgets(&theirs, &env)?;
        let finals = |df: &DataFrame, s: &str, b: f64| -> PolarsResult<[Vec<f64>; 2]> {
            Ok([
                Seeds::read(df, s, &env, Method::Pref.as_str(), b)?.finals(),
                Seeds::read(df, s, &env, Method::AdaPref.as_str(), b)?.finals(),
            ])
        };
        let s = Stacks {
            authors: finals(&theirs, "", budget)?,
            old: finals(old, OURS_SET, ours_budget)?,
            new: finals(&mine, "", ours_budget)?,
        };
        for (k, quantity) in QUANTITIES.iter().enumerate() {
            let row = if k < 2 { level_row(&s, k, budget) } else { gap_row(&s, budget) };
            num.push(row.0);
            vs_authors_c.push(row.1);
            vs_old_c.push(row.2);
            env_c.push(env.clone());
            quantity_c.push(quantity.to_string());
        }
    }
    let mut cols = vec![
        Column::new("env".into(), env_c),
        Column::new("quantity".into(), quantity_c),
        Column::new("vs_authors_verdict".into(), vs_authors_c),
        Column::new("vs_old_verdict".into(), vs_old_c),
    ];
    cols.extend(num.into_columns());
    DataFrame::new_infer_height(cols)
}

/// One method's final returns (`k` 0 Pref, 1 Ada-Pref): levels, candidate − authors and
/// candidate − old model.
fn level_row(s: &Stacks, k: usize, budget: f64) -> ([f64; 24], String, String) {
    let (a, o, n) = (&s.authors[k], &s.old[k], &s.new[k]);
    let (va, vo) = (test(n, a, 91 + k as u64), test(n, o, 93 + k as u64));
    let level = |v: &[f64]| {
        let ci = t_interval(v, LEVEL);
        (if v.is_empty() { f64::NAN } else { mean(v) }, ci)
    };
    let ((ma, ca), (mo, co), (mn, cn)) = (level(a), level(o), level(n));
    let nan = f64::NAN;
    let row = [
        budget,
        a.len() as f64,
        o.len() as f64,
        n.len() as f64,
        ma,
        ca.lo,
        ca.hi,
        mo,
        co.lo,
        co.hi,
        mn,
        cn.lo,
        cn.hi,
        nan,
        nan,
        nan,
        va.diff,
        va.ci.lo,
        va.ci.hi,
        va.p,
        vo.diff,
        vo.ci.lo,
        vo.ci.hi,
        vo.p,
    ];
    (row, verdict(&va), verdict(&vo))
}

/// The gap Ada-Pref − Pref in each stack and its change.
fn gap_row(s: &Stacks, budget: f64) -> ([f64; 24], String, String) {
    let gap = |x: &[Vec<f64>; 2], seed| test(&x[1], &x[0], seed);
    let (ga, go, gn): (Comparison, Comparison, Comparison) =
        (gap(&s.authors, 97), gap(&s.old, 98), gap(&s.new, 99));
    let did = |y: &[Vec<f64>; 2]| -> (f64, Interval) {
        if [&s.new[0], &s.new[1], &y[0], &y[1]].iter().any(|v| v.len() < 2) {
            (f64::NAN, Interval { lo: f64::NAN, hi: f64::NAN })
        } else {
            difference_in_differences_t(&s.new[1], &s.new[0], &y[1], &y[0], LEVEL)
        }
    };
    let ((da, ia), (dold, iold)) = (did(&s.authors), did(&s.old));
    let n = |x: &[Vec<f64>; 2]| x[0].len().min(x[1].len()) as f64;
    let row = [
        budget,
        n(&s.authors),
        n(&s.old),
        n(&s.new),
        ga.diff,
        ga.ci.lo,
        ga.ci.hi,
        go.diff,
        go.ci.lo,
        go.ci.hi,
        gn.diff,
        gn.ci.lo,
        gn.ci.hi,
        ga.p,
        go.p,
        gn.p,
        da,
        ia.lo,
        ia.hi,
        f64::NAN,
        dold,
        iold.lo,
        iold.hi,
        f64::NAN,
    ];
    (row, did_verdict(ia), did_verdict(iold))
}
