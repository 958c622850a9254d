//! One task's adaptive-vs-Pref comparison across the study's sets, side by side (beyond the
//! paper): does a return gap seen at the paper's settings survive a change of settings, and does
//! the change that removes it also remove the reward-model difference that came with it?
//!
//! Each row is an adaptive method's [`super::reward_signal`] row in one set (its late-window
//! ratios and differences against the Pref of the same set, loop and task), with Pref's own final
//! return and seed count beside it. Sets come in the plan's order ([`ExperimentSet::ALL`]), then
//! any other set by name; a set without Pref on the task has nothing to compare and is left out.
//! Different sets are different seeds' runs: a row's interval is about its own set only.
//!
//! Whether a set's change moved the gap is its own statistic: the row's Δ final minus the Δ final
//! of the method's first row with the same budget (for the study's 3M sets, `seg1`, the paper's
//! settings; for its 1M sets, `seg25`), a difference in differences with its Welch–Satterthwaite
//! t interval over the four groups ([`difference_in_differences_t`]). Final returns at other budgets are not compared.

use polars::prelude::*;

use super::reward_signal::{REWARD_SIGNAL_NUMERIC, reward_signal_rows, with_signal_columns};
use super::{distinct, select};
use crate::experiments::ExperimentSet;
use crate::rlhf::Method;
use crate::stats::{Interval, LEVEL, difference_in_differences_t};
use crate::store::{NumColumns, num_column, str_column};

/// What a set changes against Table 1's runs (`seg1`), in a few words.
pub fn set_change(set: &str) -> &'static str {
    match crate::ident::parse::<ExperimentSet>(set) {
        Ok(ExperimentSet::Seg1) => "none: the paper's Table 5 settings",
        Ok(ExperimentSet::Seg1Accuracy) => "the paper's Table 6 settings",
        Ok(ExperimentSet::Rho0) => "other ρ0",
        Ok(ExperimentSet::Seg25) => "segments of 25 steps",
        Ok(ExperimentSet::Seg25Accuracy) => "segments of 25 steps, Table 6 settings",
        Ok(ExperimentSet::Seg25Episode) => "segments of 25 steps cut inside episodes",
        Ok(ExperimentSet::Remedy) => "r̂ shifted non-negative on live steps",
        Ok(ExperimentSet::Noisy) => "a noisy teacher (β = 1, mistakes 0.1)",
        Ok(ExperimentSet::NoisyRho0) => "a noisy teacher, Ada-Pref at ρ0 0.1",
        Ok(ExperimentSet::Matched) => "Ada-Pref with Pref's epochs and learning rate",
        Ok(ExperimentSet::Standardize) => "r̂ standardised per rollout, both losses",
        Err(_) => "see the runs' config.toml",
    }
}

/// The sets of `df`'s `set` column in the plan's order, then the others by name.
fn plan_order(df: &DataFrame) -> Vec<String> {
    let present = distinct(df, "set");
    let mut sets: Vec<String> =
        ExperimentSet::ALL.iter().map(|s| s.as_str().to_string()).filter(|s| present.contains(s)).collect();
    sets.extend(present.into_iter().filter(|s| crate::ident::parse::<ExperimentSet>(s).is_err()));
    sets
}

/// Per set of the plan with Pref and an adaptive method on `env`: `set`, `loop`, `method`, the
/// set's `budget` (timesteps), `pref_seeds`, `pref_final_return`, the adaptive row's
/// [`REWARD_SIGNAL_NUMERIC`] columns, and `baseline_set` with `did`, `did_lo`, `did_hi`: the row's
/// `final_diff` minus that of the method's first row with the same budget, and its interval (NaN
/// on that first row).
///
/// # Errors
/// A frame without the expected columns.
pub fn signal_across_sets_frame(
    curves: &DataFrame,
    stages: &DataFrame,
    updates: &DataFrame,
    env: &str,
) -> PolarsResult<DataFrame> {
    let (mut set_c, mut loop_c, mut method_c) = (vec![], vec![], vec![]);
    let (mut budget_c, mut pref_seeds, mut pref_final) = (vec![], vec![], vec![]);
    let mut num = NumColumns::new(REWARD_SIGNAL_NUMERIC);
    let empty = [curves, stages, updates].iter().any(|d| d.height() == 0);
    // Per row, each seed's final return: (adaptive, Pref).
    let mut seed_finals: Vec<(Vec<f64>, Vec<f64>)> = vec![];
    for set in if empty { vec![] } else { plan_order(&select(updates, "", env, "")?) } {
        let (f, finals_all) = reward_signal_rows(curves, stages, updates, &set)?;
        let mask = f.column("env")?.str()?.equal(env);
        // Each kept row's seed finals, in the filtered frame's order.
        let finals_env: Vec<&Vec<f64>> = finals_all
            .iter()
            .zip(mask.iter())
            .filter(|(_, keep)| *keep == Some(true))
            .map(|(v, _)| v)
            .collect();
        let f = f.filter(&mask)?;
        let (lp, method) = (str_column(&f, "loop")?, str_column(&f, "method")?);
        let (seeds, finals) = (num_column(&f, "seeds")?, num_column(&f, "final_return")?);
        let numeric: Vec<Vec<f64>> =
            REWARD_SIGNAL_NUMERIC.iter().map(|n| num_column(&f, n)).collect::<PolarsResult<_>>()?;
        let budget =
            num_column(&select(curves, &set, env, "")?, "budget")?.into_iter().fold(f64::NAN, f64::max);
        for i in 0..f.height() {
            let pref = (0..f.height()).find(|&j| lp[j] == lp[i] && method[j] == Method::Pref.as_str());
            let Some(j) = pref.filter(|_| method[i] != Method::Pref.as_str()) else { continue };
            seed_finals.push((finals_env[i].clone(), finals_env[j].clone()));
            set_c.push(set.clone());
            loop_c.push(lp[i].clone());
            method_c.push(method[i].clone());
            budget_c.push(budget);
            pref_seeds.push(seeds[j]);
            pref_final.push(finals[j]);
            num.push(numeric.iter().map(|values| values[i]));
        }
    }
    let (mut baseline_c, mut did) = (vec![], [vec![], vec![], vec![]]);
    for i in 0..set_c.len() {
        let first = (0..i).find(|&j| method_c[j] == method_c[i] && budget_c[j] == budget_c[i]);
        baseline_c.push(set_c[first.unwrap_or(i)].clone());
        let (d, ci) = match first {
            Some(j) => {
                let ((x2, y2), (x1, y1)) = (&seed_finals[i], &seed_finals[j]);
                difference_in_differences_t(x2, y2, x1, y1, LEVEL)
            }
            None => (f64::NAN, Interval { lo: f64::NAN, hi: f64::NAN }),
        };
        for (c, x) in did.iter_mut().zip([d, ci.lo, ci.hi]) {
            c.push(x);
        }
    }
    let tags = vec![
        Column::new("set".into(), set_c),
        Column::new("loop".into(), loop_c),
        Column::new("method".into(), method_c),
        Column::new("budget".into(), budget_c),
        Column::new("pref_seeds".into(), pref_seeds),
        Column::new("pref_final_return".into(), pref_final),
    ];
    let f = with_signal_columns(tags, num)?;
    let [d, lo, hi] = did;
    f.hstack(&[
        Column::new("baseline_set".into(), baseline_c),
        Column::new("did".into(), d),
        Column::new("did_lo".into(), lo),
        Column::new("did_hi".into(), hi),
    ])
}
