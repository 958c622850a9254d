//! A candidate simulator model, tried with our loop at the authors' budget: is HalfCheetah's
//! reversal (Ada-Pref below Pref in our runs, above it in the authors' code on PyBullet) the
//! robot model's?
//!
//! The swap placed the reversal in our robot (`table_peer_swap_1m.md`). A candidate model —
//! here `cheetah-iterations-8`, the cheetah's joints solved with more iterations
//! ([`crate::envs::CHEETAH_SOLVER_ITERATIONS`]) — is tried by running our loop on it, Pref and
//! Ada-Pref with Table 5's settings, at the authors' budget (`benches/cheetah_model_probe.sh`,
//! runs under `data/model_probe/<sim>/<budget>/<run>/`). Three stacks are compared: the
//! authors' code on PyBullet, ours on the paper-scale model (set
//! [`super::peer_authors::OURS_SET`], read up to the same budget) and ours on the candidate.
//! Per method, each stack's final return (mean of the last 5 evaluations within the budget)
//! with its t interval, candidate − authors and candidate − old model with the inverted
//! label-permutation interval and p; then each stack's gap Ada-Pref − Pref with its interval
//! and p, and the gap's change (candidate − authors, candidate − old model) as a difference in
//! differences with its Welch t interval. Verdicts:
//! `differs` (with the direction) where p < 0.05 or the interval excludes 0, otherwise
//! `undecided at this n`; a non-significant difference is not called agreement.
//!
//! Fixed before the candidate's runs were read: the budget (1M, the authors' runs), the seeds
//! (0–9), the quantity (final return, the peer tables' statistic) and the question — does the
//! candidate's gap differ from the old model's, and from the authors'?
//!
//! Added after the finals were read (exploratory, 25 December 2026): the two measures by which
//! the swap saw the simulator act ([`super::peer_swap`], [`super::peer_accuracy`]), to ask
//! whether the candidate moves them. When τ leaves τ0 (Ada-Pref: the first stage whose mean τ
//! passes [`super::peer_swap::ESCAPE_TAU`], the budget for a seed that never does), as a level
//! row; and the early accuracy gap (Ada-Pref − Pref of each seed's mean test accuracy over
//! [`EARLY`]), as a gap row.

use polars::prelude::*;

use super::peer_accuracy::{EARLY, did_verdict};
use super::peer_authors::{Seeds, budgets};
use super::peer_swap::{Stack, escapes, test, verdict};
use super::select;
use super::stage_windows::seed_window_means;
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

/// The quantities, in the table's order: the question fixed before the runs (the first three),
/// then the two measures added after (module doc).
pub const QUANTITIES: [&str; 5] = [
    "final return, Pref",
    "final return, Ada-Pref",
    "Ada-Pref − Pref",
    "τ leaves τ0, Ada-Pref (step)",
    "early accuracy (100k–200k), Ada-Pref − Pref",
];

/// The decimals each quantity is shown with, in [`QUANTITIES`]' order.
pub const DIGITS: [usize; 5] = [0, 0, 0, 0, 3];

/// Per seed, one value of each of the three stacks (authors', old model, candidate).
struct Three {
    authors: Vec<f64>,
    old: Vec<f64>,
    new: Vec<f64>,
}

/// The same for both methods: `[Pref, Ada-Pref]`.
type Pair = [Three; 2];

/// The comparison (module doc): one row per task the candidate's runs hold and quantity
/// ([`QUANTITIES`]), with `env`, `quantity`, `vs_authors_verdict`, `vs_old_verdict` and
/// [`PROBE_NUMERIC`]. `authors` holds the authors' runs on PyBullet tagged with the budget
/// (`1m`), `old` ours on the paper-scale model (tagged with its set,
/// [`super::peer_authors::OURS_SET`]), `new` ours on the candidate (tagged with the budget);
/// their stages carry `tau_mean` and `test_accuracy`. On the gap rows the stack columns are the
/// gaps with the permutation interval, and `vs_*` the differences in differences with their t
/// interval (p NaN).
///
/// # Errors
/// A frame without the expected columns.
pub fn model_probe_frame(authors: Stack, old: Stack, new: Stack) -> PolarsResult<DataFrame> {
    let (mut env_c, mut quantity_c, mut vs_authors_c, mut vs_old_c) = (vec![], vec![], vec![], vec![]);
    let mut num = NumColumns::new(PROBE_NUMERIC.iter());
    let theirs = select(authors.curves, authors.set, "", "")?;
    let mine = select(new.curves, new.set, "", "")?;
    for env in super::env_order(super::distinct(&mine, "env")) {
        if select(&theirs, "", &env, "")?.height() == 0 {
            continue;
        }
        let (budget, ours_budget) = budgets(&theirs, &env)?;
        // Each stack's reading of one method, up to its budget (ours end at the first rollout
        // boundary past the authors').
        let each = |read: &dyn Fn(Stack, &str, f64) -> PolarsResult<Vec<f64>>| -> PolarsResult<Pair> {
            let three = |m: Method| -> PolarsResult<Three> {
                Ok(Three {
                    authors: read(authors, m.as_str(), budget)?,
                    old: read(old, m.as_str(), ours_budget)?,
                    new: read(new, m.as_str(), ours_budget)?,
                })
            };
            Ok([three(Method::Pref)?, three(Method::AdaPref)?])
        };
        let finals = each(&|s, m, b| Ok(Seeds::read(s.curves, s.set, &env, m, b)?.finals()))?;
        let escape = each(&|s, m, b| Ok(escapes(s.stages, s.set, &env, m, b)?.0))?;
        let early = each(&|s, m, _| seed_window_means(s.stages, s.set, &env, m, "test_accuracy", EARLY))?;
        let rows = [
            level_row(&finals[0], budget, (91, 93)),
            level_row(&finals[1], budget, (92, 94)),
            gap_row(&finals, budget, 0),
            level_row(&escape[1], budget, (95, 96)),
            gap_row(&early, budget, 1),
        ];
        for (row, quantity) in rows.into_iter().zip(QUANTITIES) {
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

/// One per-seed quantity's levels, candidate − authors and candidate − old model (`seeds`: the
/// two tests' permutation seeds).
fn level_row(x: &Three, budget: f64, seeds: (u64, u64)) -> ([f64; 24], String, String) {
    let (a, o, n) = (&x.authors, &x.old, &x.new);
    let (va, vo) = (test(n, a, seeds.0), test(n, o, seeds.1));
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

/// A quantity's gap Ada-Pref − Pref in each stack and its change (`k` numbers the row's
/// permutation seeds).
fn gap_row(x: &Pair, budget: f64, k: u64) -> ([f64; 24], String, String) {
    let [p, a] = x;
    let seed = 97 + 3 * k;
    let (ga, go, gn): (Comparison, Comparison, Comparison) =
        (test(&a.authors, &p.authors, seed), test(&a.old, &p.old, seed + 1), test(&a.new, &p.new, seed + 2));
    let did = |ya: &[f64], yp: &[f64]| -> (f64, Interval) {
        if [&a.new[..], &p.new[..], ya, yp].iter().any(|v| v.len() < 2) {
            (f64::NAN, Interval { lo: f64::NAN, hi: f64::NAN })
        } else {
            difference_in_differences_t(&a.new, &p.new, ya, yp, LEVEL)
        }
    };
    let ((da, ia), (dold, iold)) = (did(&a.authors, &p.authors), did(&a.old, &p.old));
    let n = |yp: &[f64], ya: &[f64]| yp.len().min(ya.len()) as f64;
    let row = [
        budget,
        n(&p.authors, &a.authors),
        n(&p.old, &a.old),
        n(&p.new, &a.new),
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
