//! Whether Ada-Pref's reward model learns faster than Pref's on each simulator: the reward
//! model's test accuracy early and late in training, for the swap's three stacks
//! ([`super::peer_swap`]: the authors' code on PyBullet, their code on our robot, ours).
//!
//! The test accuracy of a stage is the share of the stage's held-out pairs whose better
//! transition (by the true reward) the reward model scores at least as high; the pairs are all
//! pairs within minibatches of the current rollout's test steps, in both codes. It is a property
//! of the reward model and of the rollout it is tested on: a simulator whose rollouts spread the
//! true reward more makes pairs easier.
//!
//! Per seed, the mean accuracy over its stages in a window of timesteps; the windows are
//! [`EARLY`], where the reward model is learning fastest, and [`late`], the last half of the
//! budget. They were fixed on 24 December 2026, after a look at the stacks' first seeds (on
//! PyBullet 0–5, the swap's Ada-Pref 0–3 and Pref 0–2, ours 0–9): on PyBullet Ada-Pref led over
//! 100k–200k and on our robot it hardly did. The seeds committed after that date (on PyBullet
//! 6–9, the swap's Ada-Pref 4 and Pref 3–4) test it.
//!
//! Per stack and window, each method's mean over seeds and Ada-Pref − Pref with the 95% interval
//! of the inverted label-permutation test and its two-sided p ([`compare_means`]). Then how the
//! gap moves:
//!
//! - **simulator** = (the gap of the authors' code on our robot) − (its gap on PyBullet);
//! - **learner and loop** = (our gap) − (the gap of the authors' code on our robot);
//!
//! each a difference in differences with its Welch–Satterthwaite 95% t interval
//! ([`difference_in_differences_t`]). A difference is `differs` (higher / lower) where p < 0.05,
//! or for a difference in differences where its interval excludes 0; else `undecided at this n`,
//! which does not say the parts agree. Last, each method's accuracy, simulator part (on our robot
//! − on PyBullet) with its permutation p: the level the simulator's rollouts allow.

use polars::prelude::*;

use super::peer_authors::budgets;
use super::peer_swap::{Stack, test, verdict};
use super::select;
use super::stage_windows::seed_window_means;
use crate::rlhf::Method;
use crate::stats::{Interval, LEVEL, difference_in_differences_t, mean};
use crate::store::NumColumns;

/// The early window of timesteps, `(100k, 200k]`: on HalfCheetah the reward model's test
/// accuracy climbs from about 0.80 to 0.86 there (module doc: fixed after the first seeds).
pub const EARLY: (f64, f64) = (100_000.0, 200_000.0);

/// The late window for a budget: its last half, `(budget / 2, budget]`.
pub fn late(budget: f64) -> (f64, f64) {
    (budget / 2.0, budget)
}

/// The numeric columns of [`accuracy_frame`], in order (`pybullet`: the authors' code on
/// PyBullet, `swap`: their code on our robot, `ours`: our port; `pref`, `ada`: the methods).
pub const ACCURACY_NUMERIC: [&str; 38] = [
    "budget",
    "from",
    "to",
    "pybullet_pref_seeds",
    "pybullet_ada_seeds",
    "swap_pref_seeds",
    "swap_ada_seeds",
    "ours_pref_seeds",
    "ours_ada_seeds",
    "pybullet_pref",
    "pybullet_ada",
    "swap_pref",
    "swap_ada",
    "ours_pref",
    "ours_ada",
    "pybullet_gap",
    "pybullet_gap_lo",
    "pybullet_gap_hi",
    "pybullet_gap_p",
    "swap_gap",
    "swap_gap_lo",
    "swap_gap_hi",
    "swap_gap_p",
    "ours_gap",
    "ours_gap_lo",
    "ours_gap_hi",
    "ours_gap_p",
    "sim_did",
    "sim_did_lo",
    "sim_did_hi",
    "loop_did",
    "loop_did_lo",
    "loop_did_hi",
    "sim_pref_diff",
    "sim_pref_p",
    "sim_ada_diff",
    "sim_ada_p",
    "ours_budget",
];

/// The verdict of a difference in differences: `differs` where its interval excludes 0.
pub(super) fn did_verdict(ci: Interval) -> String {
    if !(ci.lo.is_finite() && ci.hi.is_finite()) {
        "–".into()
    } else if ci.lo > 0.0 {
        "differs (higher)".into()
    } else if ci.hi < 0.0 {
        "differs (lower)".into()
    } else {
        "undecided at this n".into()
    }
}

/// The accuracy comparison of budget `set` (`1m`): per task the swap's runs hold, one row per
/// window ([`EARLY`], then [`late`]), with `env`, `window` (`early`, `late`), the verdicts
/// `pybullet_gap_verdict`, `swap_gap_verdict`, `ours_gap_verdict`, `sim_did_verdict`,
/// `loop_did_verdict`, and [`ACCURACY_NUMERIC`] (module doc). The stacks' stages carry
/// `test_accuracy`; `swap` and `pybullet` are tagged with `set`, `ours` with its own set, and
/// our windows end at our budget (the first rollout boundary past theirs).
///
/// # Errors
/// A frame without the expected columns.
pub fn accuracy_frame(swap: Stack, pybullet: Stack, ours: Stack) -> PolarsResult<DataFrame> {
    let (mut env_c, mut window_c) = (vec![], vec![]);
    let mut verdicts: [Vec<String>; 5] = Default::default();
    let mut num = NumColumns::new(ACCURACY_NUMERIC.iter());
    let mine = select(swap.curves, swap.set, "", "")?;
    for env in super::env_order(super::distinct(&mine, "env")) {
        let (budget, ours_budget) = budgets(&mine, &env)?;
        for (name, window) in [("early", EARLY), ("late", late(budget))] {
            // Ours is read up to our budget where the window ends at theirs.
            let ours_window = (window.0, if window.1 == budget { ours_budget } else { window.1 });
            let per = |s: Stack, method: Method, w| {
                seed_window_means(s.stages, s.set, &env, method.as_str(), "test_accuracy", w)
            };
            let (pp, pa) = (per(pybullet, Method::Pref, window)?, per(pybullet, Method::AdaPref, window)?);
            let (wp, wa) = (per(swap, Method::Pref, window)?, per(swap, Method::AdaPref, window)?);
            let (op, oa) = (per(ours, Method::Pref, ours_window)?, per(ours, Method::AdaPref, ours_window)?);
            let (gp, gw, go) = (test(&pa, &pp, 61), test(&wa, &wp, 62), test(&oa, &op, 63));
            let (sim, sim_ci) = difference_in_differences_t(&wa, &wp, &pa, &pp, LEVEL);
            let (lp, lp_ci) = difference_in_differences_t(&oa, &op, &wa, &wp, LEVEL);
            let (sim_pref, sim_ada) = (test(&wp, &pp, 64), test(&wa, &pa, 65));
            let at = |v: &[f64]| if v.is_empty() { f64::NAN } else { mean(v) };
            let n = |v: &[f64]| v.len() as f64;
            num.push([
                budget,
                window.0,
                window.1,
                n(&pp),
                n(&pa),
                n(&wp),
                n(&wa),
                n(&op),
                n(&oa),
                at(&pp),
                at(&pa),
                at(&wp),
                at(&wa),
                at(&op),
                at(&oa),
                gp.diff,
                gp.ci.lo,
                gp.ci.hi,
                gp.p,
                gw.diff,
                gw.ci.lo,
                gw.ci.hi,
                gw.p,
                go.diff,
                go.ci.lo,
                go.ci.hi,
                go.p,
                sim,
                sim_ci.lo,
                sim_ci.hi,
                lp,
                lp_ci.lo,
                lp_ci.hi,
                sim_pref.diff,
                sim_pref.p,
                sim_ada.diff,
                sim_ada.p,
                ours_budget,
            ]);
            env_c.push(env.clone());
            window_c.push(name.to_string());
            for (v, s) in verdicts.iter_mut().zip([
                verdict(&gp),
                verdict(&gw),
                verdict(&go),
                did_verdict(sim_ci),
                did_verdict(lp_ci),
            ]) {
                v.push(s);
            }
        }
    }
    let mut cols = vec![Column::new("env".into(), env_c), Column::new("window".into(), window_c)];
    let names = [
        "pybullet_gap_verdict",
        "swap_gap_verdict",
        "ours_gap_verdict",
        "sim_did_verdict",
        "loop_did_verdict",
    ];
    for (name, v) in names.into_iter().zip(verdicts) {
        cols.push(Column::new(name.into(), v));
    }
    cols.extend(num.into_columns());
    DataFrame::new_infer_height(cols)
}
