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

use std::path::Path;

use polars::prelude::*;

use super::peer_authors::{OURS_SET, Seeds, curves_under, tau_at_min_under};
use super::select;
use crate::rlhf::Method;
use crate::stats::{ALPHA, Claim, Comparison, LEVEL, compare_means, mean, t_interval};
use crate::store::{NumColumns, StoreError, num_column};

/// The folder of the authors' runs on our robot, under the authors' data folder.
pub const ON_ADAPREF: &str = "rlhf-on-adapref";

/// One stack's frames: curves (`set, env, method, seed, timesteps, mean_return, mean_length`)
/// and reward-model stages (`set, env, method, seed, timesteps, tau_at_min`), and its set name.
#[derive(Clone, Copy)]
pub struct Stack<'a> {
    /// The evaluation curves.
    pub curves: &'a DataFrame,
    /// The reward-model stages.
    pub stages: &'a DataFrame,
    /// The set its runs are tagged with (a budget such as `1m` for the authors', [`OURS_SET`]).
    pub set: &'a str,
}

/// The authors' runs on our robot under `<authors_dir>/`[`ON_ADAPREF`]: their curves and stages
/// frames (both empty when there is none).
///
/// # Errors
/// A run that cannot be read.
pub fn swap_frames(authors_dir: &Path) -> Result<(DataFrame, DataFrame), StoreError> {
    let root = authors_dir.join(ON_ADAPREF);
    Ok((curves_under(&root)?, tau_at_min_under(&root)?))
}

/// The authors' runs on PyBullet under `<authors_dir>/rlhf/`: curves and stages, as
/// [`swap_frames`].
///
/// # Errors
/// A run that cannot be read.
pub fn pybullet_frames(authors_dir: &Path) -> Result<(DataFrame, DataFrame), StoreError> {
    let root = authors_dir.join(super::peer_authors::ON_PYBULLET);
    Ok((curves_under(&root)?, tau_at_min_under(&root)?))
}

/// The numeric columns of [`swap_frame`], in order.
pub const SWAP_NUMERIC: [&str; 23] = [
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
];

/// The verdict of one difference (module doc).
fn verdict(d: &Comparison) -> String {
    if d.p.is_nan() {
        "–".into()
    } else if d.p < ALPHA {
        format!("differs ({})", if d.diff > 0.0 { "higher" } else { "lower" })
    } else {
        "undecided at this n".into()
    }
}

/// Per seed, the mean share of pairs at τ0 over stages in `(from, to]`; then the mean over seeds
/// (NaN when no seed has such a stage, as for Pref).
fn tau0_share(
    stages: &DataFrame,
    set: &str,
    env: &str,
    method: &str,
    from: f64,
    to: f64,
) -> PolarsResult<f64> {
    let d = select(stages, set, env, method)?;
    if d.height() == 0 {
        return Ok(f64::NAN);
    }
    let (s, t, z) = (num_column(&d, "seed")?, num_column(&d, "timesteps")?, num_column(&d, "tau_at_min")?);
    let mut by: std::collections::BTreeMap<u64, Vec<f64>> = Default::default();
    for i in 0..d.height() {
        if t[i] > from && t[i] <= to && z[i].is_finite() {
            by.entry(s[i] as u64).or_default().push(z[i]);
        }
    }
    let per_seed: Vec<f64> = by.values().map(|v| mean(v)).collect();
    Ok(if per_seed.is_empty() { f64::NAN } else { mean(&per_seed) })
}

/// The swap of budget `set` (`1m`): one row per task and method the swap's runs hold, with `env`,
/// `method`, `sim_verdict`, `loop_verdict`, [`SWAP_NUMERIC`] and then `ours_tau0` (module doc).
/// `swap` and `pybullet` are tagged with `set`; `ours` with [`OURS_SET`].
///
/// # Errors
/// A frame without the expected columns.
pub fn swap_frame(swap: Stack, pybullet: Stack, ours: Stack) -> PolarsResult<DataFrame> {
    let (mut env_c, mut method_c, mut sim_v, mut loop_v) = (vec![], vec![], vec![], vec![]);
    let mut num = NumColumns::new(SWAP_NUMERIC.iter().chain(&["ours_tau0"]));
    let mine = select(swap.curves, swap.set, "", "")?;
    for env in super::env_order(super::distinct(&mine, "env")) {
        let budget = num_column(&select(&mine, "", &env, "")?, "budget")?.into_iter().fold(0.0, f64::max);
        // Our evaluation at the budget falls on the first rollout boundary past it.
        let ours_budget = (budget / 2048.0).ceil() * 2048.0;
        for method in [Method::Pref.as_str(), Method::AdaPref.as_str()] {
            let w = Seeds::read(&mine, "", &env, method, budget)?;
            if w.curves.is_empty() {
                continue;
            }
            let p = Seeds::read(pybullet.curves, pybullet.set, &env, method, budget)?;
            let o = Seeds::read(ours.curves, ours.set, &env, method, ours_budget)?;
            let (fw, fp, fo) = (w.finals(), p.finals(), o.finals());
            let test = |x: &[f64], y: &[f64], seed| {
                if x.is_empty() || y.is_empty() {
                    Comparison::NONE
                } else {
                    compare_means(x, y, Claim::direction(true), false, seed)
                }
            };
            let (sim, lp) = (test(&fw, &fp, 51), test(&fo, &fw, 52));
            let (cp, cw, co) = (t_interval(&fp, LEVEL), t_interval(&fw, LEVEL), t_interval(&fo, LEVEL));
            let quarter = |s: Stack, b: f64| tau0_share(s.stages, s.set, &env, method, 0.75 * b, b);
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
            ]);
            env_c.push(env.clone());
            method_c.push(method.to_string());
            sim_v.push(verdict(&sim));
            loop_v.push(verdict(&lp));
        }
    }
    let mut cols = vec![
        Column::new("env".into(), env_c),
        Column::new("method".into(), method_c),
        Column::new("sim_verdict".into(), sim_v),
        Column::new("loop_verdict".into(), loop_v),
    ];
    cols.extend(num.into_columns());
    DataFrame::new_infer_height(cols)
}

/// Our side of the swap: the study's curves and stages, tagged [`OURS_SET`].
pub fn ours<'a>(curves: &'a DataFrame, stages: &'a DataFrame) -> Stack<'a> {
    Stack { curves, stages, set: OURS_SET }
}
