//! Where Ant's plateau comes from: the simulator or the learner (issue 31). PPO on Ant's true
//! reward, 1M timesteps, SB3's defaults, under one protocol fixed before the runs
//! (`benches/learning_parity.sh ant-placement`: 10 deterministic evaluation episodes every
//! 50k, 20 of the final policy at the end, 5 seeds a stack) on three stacks: adapref PPO on
//! adapref's Ant, SB3 on adapref's Ant, SB3 on PyBullet's.
//!
//! Two comparisons of mean final returns ([`super::finals_comparison`]: the exact
//! label-permutation test with its inverted 95% interval, and two one-sided tests):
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
use super::finals_comparison::{compare_finals, comparisons_frame, margin, stacks_frame};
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
    final_evals_frame(dir, "ant", &STACKS, "benches/learning_parity.sh ant-placement")
}

/// Per stack: `stack, seeds, mean, ci_lo, ci_hi` ([`stacks_frame`] over [`STACKS`]).
pub fn ant_stacks_frame(runs: &DataFrame) -> PolarsResult<DataFrame> {
    stacks_frame(runs, &STACKS)
}

/// The two comparisons: `comparison, diff, ci_lo, ci_hi, p, margin, verdict`
/// ([`compare_finals`]: simulator first, then learner).
pub fn ant_comparisons_frame(runs: &DataFrame) -> PolarsResult<DataFrame> {
    let [ours, sb3_ours, sb3_pybullet] = STACKS.map(|s| finals_of(runs, s));
    let (ours, sb3_ours, sb3_pybullet) = (ours?, sb3_ours?, sb3_pybullet?);
    let margin = margin(MARGIN, &sb3_pybullet);
    let rows = [
        (
            "simulator",
            compare_finals(
                &sb3_pybullet,
                &sb3_ours,
                margin,
                ["PyBullet's higher", "adapref's env higher"],
                61,
            ),
        ),
        ("learner", compare_finals(&sb3_ours, &ours, margin, ["SB3 higher", "adapref PPO higher"], 62)),
    ];
    comparisons_frame(&rows, margin)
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
