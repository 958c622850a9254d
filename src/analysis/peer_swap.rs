//! The swap that tells a simulator from a learner: the authors' unchanged code trained on our
//! robot instead of PyBullet's.
//!
//! Where our port and the authors' code differ ([`super::peer_authors`]), the difference lies in
//! the simulator (our rapier3d robot against PyBullet's) or in the learner and loop (our PPO,
//! reward model and RLHF loop against theirs). `benches/authors/run_authors.py --env adapref`
//! runs their `train_rlhf.py` unchanged with the Bullet env id bound to `adapref env-server`, so
//! its runs (`data/authors/rlhf-on-adapref/<budget>/<task>-<method>-s<seed>/`, the same frames as
//! their PyBullet runs) share the learner and loop with the authors' PyBullet runs and the
//! simulator with ours. Per task and method, with each difference of final returns (mean of the
//! last 5 evaluations within the budget) tested by label permutation
//! ([`crate::stats::compare_means`], 95% inverted interval, two-sided p):
//!
//! - **simulator** = (authors' code on our robot) − (authors' code on PyBullet);
//! - **learner and loop** = (ours) − (authors' code on our robot).
//!
//! A difference is `differs` (higher / lower) where p < 0.05, else `undecided at this n`: a
//! non-significant difference does not say the parts agree.
//!
//! On adaptive rows, also each stack's mean share of training pairs whose τ sits at τ0 over the
//! last quarter of the budget (per seed, the mean over its reward-model stages there; then the
//! mean over seeds): on HalfCheetah our Ada-Pref runs keep more pairs at τ0 than the authors'
//! code does on PyBullet, and the swap says whether their code does too on our robot.
//!
//! On adaptive rows, also the swap's own Ada-Pref − Pref (their code on our robot), tested as
//! the parts are: where our port reverses the paper's gain and their code on PyBullet does not
//! ([`super::peer_authors`]'s within-stack gaps), the reversal belongs to the simulator when
//! their code on our robot reverses too.
//!
//! And when τ leaves τ0. Early on, the reward model's margins are small and nearly every pair's
//! τ sits at τ0 (the minimiser of eq. 4 over τ shrinks with the margin); once the margins grow, the
//! stage's mean τ climbs past its starting value [`ESCAPE_TAU`] within a few stages. Per seed,
//! the step of the first stage past it (the budget for a seed that never gets there), per stack
//! the mean and how many seeds got there, and its simulator and learner-and-loop differences
//! tested as the finals are. This measure was chosen after the swap's first seed, which left τ0
//! at 535k against 178k–344k for the same code on PyBullet; the swap's later seeds test it.

use polars::prelude::*;

use super::peer_authors::{OURS_SET, Seeds, budgets};
use super::select;
use super::stage_windows::seed_window_means;
use crate::rlhf::Method;
use crate::stats::{ALPHA, Claim, Comparison, LEVEL, compare_means, mean, t_interval};
use crate::store::{NumColumns, num_column};

/// The folder of the authors' runs on our robot, under the authors' data folder.
pub const ON_ADAPREF: &str = "rlhf-on-adapref";

/// One stack's frames: curves (`set, env, method, seed, timesteps, mean_return, mean_length`)
/// and reward-model stages (`set, env, method, seed, timesteps, tau_mean, tau_at_min`), and its
/// set name.
#[derive(Clone, Copy)]
pub struct Stack<'a> {
    /// The evaluation curves.
    pub curves: &'a DataFrame,
    /// The reward-model stages.
    pub stages: &'a DataFrame,
    /// The set its runs are tagged with (a budget such as `1m` for the authors', [`OURS_SET`]).
    pub set: &'a str,
}

/// The numeric columns of [`swap_frame`], in order.
pub const SWAP_NUMERIC: [&str; 38] = [
    "budget",
    "pybullet_seeds",
    "swap_seeds",
    "ours_seeds",
    "pybullet_final",
    "pybullet_lo",
    "pybullet_hi",
    "swap_final",
    "swap_lo",
    "swap_hi",
    "ours_final",
    "ours_lo",
    "ours_hi",
    "sim_diff",
    "sim_lo",
    "sim_hi",
    "sim_p",
    "loop_diff",
    "loop_lo",
    "loop_hi",
    "loop_p",
    "pybullet_tau0",
    "swap_tau0",
    "ours_tau0",
    "pybullet_escape",
    "swap_escape",
    "ours_escape",
    "pybullet_escaped",
    "swap_escaped",
    "ours_escaped",
    "sim_escape_diff",
    "sim_escape_p",
    "loop_escape_diff",
    "loop_escape_p",
    "swap_gap_diff",
    "swap_gap_lo",
    "swap_gap_hi",
    "swap_gap_p",
];

/// The mean τ of a stage's training pairs above which a seed's reward model has left τ0: τ's
/// starting value, from which every minibatch's Newton solve begins (Table 5's τ init).
pub const ESCAPE_TAU: f64 = 1.0;

/// The label-permutation comparison of `x − y` (none when a side is empty).
pub(super) fn test(x: &[f64], y: &[f64], seed: u64) -> Comparison {
    if x.is_empty() || y.is_empty() {
        Comparison::NONE
    } else {
        compare_means(x, y, Claim::direction(true), false, seed)
    }
}

/// The verdict of one difference (module doc).
pub(super) fn verdict(d: &Comparison) -> String {
    if d.p.is_nan() {
        "–".into()
    } else if d.p < ALPHA {
        format!("differs ({})", if d.diff > 0.0 { "higher" } else { "lower" })
    } else {
        "undecided at this n".into()
    }
}

/// Per seed, the mean share of pairs at τ0 over stages in `(from, to]`; then the mean over seeds
/// (NaN when no seed has such a stage, and for Pref, whose τ is fixed).
fn tau0_share(
    stages: &DataFrame,
    set: &str,
    env: &str,
    method: &str,
    window: (f64, f64),
) -> PolarsResult<f64> {
    if method == Method::Pref.as_str() {
        return Ok(f64::NAN);
    }
    let per_seed = seed_window_means(stages, set, env, method, "tau_at_min", window)?;
    Ok(if per_seed.is_empty() { f64::NAN } else { mean(&per_seed) })
}

/// Per seed with reward-model stages within `budget`, the first stage's step at which the mean τ
/// of its training pairs exceeds [`ESCAPE_TAU`], or `budget` for a seed whose τ never does; and
/// how many seeds did (none for Pref, whose τ is fixed).
pub(super) fn escapes(
    stages: &DataFrame,
    set: &str,
    env: &str,
    method: &str,
    budget: f64,
) -> PolarsResult<(Vec<f64>, usize)> {
    let d = select(stages, set, env, method)?;
    if d.height() == 0 || method == Method::Pref.as_str() {
        return Ok((vec![], 0));
    }
    let (s, t, m) = (num_column(&d, "seed")?, num_column(&d, "timesteps")?, num_column(&d, "tau_mean")?);
    let mut first: std::collections::BTreeMap<u64, f64> = Default::default();
    for i in 0..d.height() {
        if t[i] <= budget && m[i].is_finite() {
            let at = first.entry(s[i] as u64).or_insert(f64::INFINITY);
            if m[i] > ESCAPE_TAU {
                *at = at.min(t[i]);
            }
        }
    }
    let escaped = first.values().filter(|t| t.is_finite()).count();
    Ok((first.into_values().map(|t| t.min(budget)).collect(), escaped))
}

/// The swap of budget `set` (`1m`): one row per task and method the swap's runs hold, with `env`,
/// `method`, `sim_verdict`, `loop_verdict`, `swap_gap_verdict` and [`SWAP_NUMERIC`] (module doc).
/// `swap` and `pybullet` are tagged with `set`; `ours` with [`OURS_SET`].
///
/// # Errors
/// A frame without the expected columns.
pub fn swap_frame(swap: Stack, pybullet: Stack, ours: Stack) -> PolarsResult<DataFrame> {
    let (mut env_c, mut method_c, mut sim_v, mut loop_v, mut gap_v) =
        (vec![], vec![], vec![], vec![], vec![]);
    let mut num = NumColumns::new(SWAP_NUMERIC.iter());
    let mine = select(swap.curves, swap.set, "", "")?;
    for env in super::env_order(super::distinct(&mine, "env")) {
        let (budget, ours_budget) = budgets(&mine, &env)?;
        let swap_pref = Seeds::read(&mine, "", &env, Method::Pref.as_str(), budget)?.finals();
        for method in [Method::Pref.as_str(), Method::AdaPref.as_str()] {
            let w = Seeds::read(&mine, "", &env, method, budget)?;
            if w.curves.is_empty() {
                continue;
            }
            let p = Seeds::read(pybullet.curves, pybullet.set, &env, method, budget)?;
            let o = Seeds::read(ours.curves, ours.set, &env, method, ours_budget)?;
            let (fw, fp, fo) = (w.finals(), p.finals(), o.finals());
            let (sim, lp) = (test(&fw, &fp, 51), test(&fo, &fw, 52));
            let (cp, cw, co) = (t_interval(&fp, LEVEL), t_interval(&fw, LEVEL), t_interval(&fo, LEVEL));
            let quarter = |s: Stack, b: f64| tau0_share(s.stages, s.set, &env, method, (0.75 * b, b));
            let (ep, np) = escapes(pybullet.stages, pybullet.set, &env, method, budget)?;
            let (ew, nw) = escapes(swap.stages, swap.set, &env, method, budget)?;
            let (eo, no) = escapes(ours.stages, ours.set, &env, method, ours_budget)?;
            let (sim_e, loop_e) = (test(&ew, &ep, 53), test(&eo, &ew, 54));
            // The reversal's question on our robot: their Ada-Pref − their Pref.
            let gap =
                if method == Method::Pref.as_str() { Comparison::NONE } else { test(&fw, &swap_pref, 55) };
            let at = |e: &[f64]| if e.is_empty() { f64::NAN } else { mean(e) };
            let count = |e: &[f64], n: usize| if e.is_empty() { f64::NAN } else { n as f64 };
            num.push([
                budget,
                fp.len() as f64,
                fw.len() as f64,
                fo.len() as f64,
                mean(&fp),
                cp.lo,
                cp.hi,
                mean(&fw),
                cw.lo,
                cw.hi,
                mean(&fo),
                co.lo,
                co.hi,
                sim.diff,
                sim.ci.lo,
                sim.ci.hi,
                sim.p,
                lp.diff,
                lp.ci.lo,
                lp.ci.hi,
                lp.p,
                quarter(pybullet, budget)?,
                quarter(swap, budget)?,
                quarter(ours, ours_budget)?,
                at(&ep),
                at(&ew),
                at(&eo),
                count(&ep, np),
                count(&ew, nw),
                count(&eo, no),
                sim_e.diff,
                sim_e.p,
                loop_e.diff,
                loop_e.p,
                gap.diff,
                gap.ci.lo,
                gap.ci.hi,
                gap.p,
            ]);
            env_c.push(env.clone());
            method_c.push(method.to_string());
            sim_v.push(verdict(&sim));
            loop_v.push(verdict(&lp));
            gap_v.push(verdict(&gap));
        }
    }
    let mut cols = vec![
        Column::new("env".into(), env_c),
        Column::new("method".into(), method_c),
        Column::new("sim_verdict".into(), sim_v),
        Column::new("loop_verdict".into(), loop_v),
        Column::new("swap_gap_verdict".into(), gap_v),
    ];
    cols.extend(num.into_columns());
    DataFrame::new_infer_height(cols)
}

/// Our side of the swap: the study's curves and stages, tagged [`OURS_SET`].
pub fn ours<'a>(curves: &'a DataFrame, stages: &'a DataFrame) -> Stack<'a> {
    Stack { curves, stages, set: OURS_SET }
}
