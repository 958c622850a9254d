//! Where Ant's plateau comes from: the simulator or the learner (issue 31). PPO on Ant's true
//! reward, 1M timesteps, SB3's defaults, under one protocol fixed before the runs
//! (`benches/ant_placement.sh`: 10 deterministic evaluation episodes every 50k, 20 of the final
//! policy at the end, 5 seeds a stack) on three stacks: adapref PPO on adapref's Ant, SB3 on
//! adapref's Ant, SB3 on PyBullet's.
//!
//! Two comparisons of mean final returns, each by the exact label-permutation test with its
//! inverted 95% interval ([`crate::stats::compare_means`]):
//! - **simulator**: SB3 on PyBullet − SB3 on adapref (one learner, two simulators);
//! - **learner**: SB3 on adapref − adapref PPO (one simulator, two learners).
//!
//! Each is `differs` at p < 0.05, `equivalent within ±m` where both one-sided tests reject at 5%
//! (the 90% interval inside ±m, m = [`MARGIN`] × SB3-on-PyBullet's mean, fixed before the SB3
//! runs), else `undecided at this n`. The plateau is placed in the simulator or the learner when
//! that comparison differs, in neither when both are equivalent, and not placed otherwise.

use std::path::Path;

use polars::prelude::*;

use super::final_evals::{final_evals_frame, finals_of};
use crate::stats::{ALPHA, Claim, compare_means, mean, t_interval, two_sample_means};
use crate::store::StoreError;

/// The stacks, in table order.
pub const STACKS: [&str; 3] = ["adapref", "sb3-adapref", "sb3-pybullet"];

/// The equivalence margin as a share of SB3-on-PyBullet's mean final return.
pub const MARGIN: f64 = 0.10;

/// One row per finished run under `dir` ([`final_evals_frame`] on Ant).
///
/// # Errors
/// An unreadable or malformed run file.
pub fn ant_placement_frame(dir: &Path) -> Result<DataFrame, StoreError> {
    final_evals_frame(dir, "ant", &STACKS, "benches/ant_placement.sh")
}

/// Per stack: `stack, seeds, mean, ci_lo, ci_hi` (the Student-t 95% interval over seeds).
pub fn ant_stacks_frame(runs: &DataFrame) -> PolarsResult<DataFrame> {
    let finals: Vec<Vec<f64>> = STACKS.iter().map(|s| finals_of(runs, s)).collect::<PolarsResult<_>>()?;
    let ci: Vec<_> = finals.iter().map(|v| t_interval(v, 0.95)).collect();
    df!(
        "stack" => STACKS.to_vec(),
        "seeds" => finals.iter().map(|v| v.len() as u64).collect::<Vec<_>>(),
        "mean" => finals.iter().map(|v| if v.is_empty() { f64::NAN } else { mean(v) }).collect::<Vec<_>>(),
        "ci_lo" => ci.iter().map(|c| c.lo).collect::<Vec<_>>(),
        "ci_hi" => ci.iter().map(|c| c.hi).collect::<Vec<_>>(),
    )
}

/// The two comparisons: `comparison, diff, ci_lo, ci_hi, p, margin, verdict`.
pub fn ant_comparisons_frame(runs: &DataFrame) -> PolarsResult<DataFrame> {
    let [ours, sb3_ours, sb3_pybullet] = STACKS.map(|s| finals_of(runs, s));
    let (ours, sb3_ours, sb3_pybullet) = (ours?, sb3_ours?, sb3_pybullet?);
    let margin = if sb3_pybullet.is_empty() { f64::NAN } else { MARGIN * mean(&sb3_pybullet).abs() };
    let mut rows = vec![];
    let comparisons = [
        ("simulator", &sb3_pybullet, &sb3_ours, ["PyBullet's higher", "adapref's env higher"], 61),
        ("learner", &sb3_ours, &ours, ["SB3 higher", "adapref PPO higher"], 62),
    ];
    for (name, x, y, which, seed) in comparisons {
        if x.is_empty() || y.is_empty() {
            rows.push((name, f64::NAN, f64::NAN, f64::NAN, f64::NAN, "no runs yet".to_string()));
            continue;
        }
        let d = compare_means(x, y, Claim::direction(true), false, seed);
        let tost = two_sample_means(x, y, seed + 10).interval(1.0 - 2.0 * ALPHA);
        let verdict = if d.p < ALPHA {
            format!("differs ({})", which[usize::from(d.diff < 0.0)])
        } else if margin.is_finite() && -margin < tost.lo && tost.hi < margin {
            format!("equivalent within ±{margin:.0}")
        } else {
            "undecided at this n".to_string()
        };
        rows.push((name, d.diff, d.ci.lo, d.ci.hi, d.p, verdict));
    }
    df!(
        "comparison" => rows.iter().map(|r| r.0).collect::<Vec<_>>(),
        "diff" => rows.iter().map(|r| r.1).collect::<Vec<_>>(),
        "ci_lo" => rows.iter().map(|r| r.2).collect::<Vec<_>>(),
        "ci_hi" => rows.iter().map(|r| r.3).collect::<Vec<_>>(),
        "p" => rows.iter().map(|r| r.4).collect::<Vec<_>>(),
        "margin" => vec![margin; rows.len()],
        "verdict" => rows.iter().map(|r| r.5.clone()).collect::<Vec<_>>(),
    )
}

/// Where the comparisons place the plateau: `"the simulator"`, `"the learner"`, both,
/// `"neither"` (both equivalent), or `"not placed at this n"`.
pub fn placement(comparisons: &DataFrame) -> PolarsResult<String> {
    let v = crate::store::str_column(comparisons, "verdict")?;
    let (sim, learner) = (v[0].as_str(), v[1].as_str());
    Ok(match (sim.starts_with("differs"), learner.starts_with("differs")) {
        (true, true) => "both the simulator and the learner".into(),
        (true, false) => "the simulator".into(),
        (false, true) => "the learner".into(),
        _ if sim.starts_with("equivalent") && learner.starts_with("equivalent") => "neither".into(),
        _ => "not placed at this n".into(),
    })
}
