//! HalfCheetah's learner comparison (issue 31): does adapref's PPO reach SB3's level on
//! HalfCheetah's true reward on the same env? Unlike Hopper, HalfCheetah's seeds do not split
//! into clusters, so the quantity is the mean final return.
//!
//! The protocol was fixed before the runs (`benches/learning_parity.sh cheetah`): PPO with SB3's
//! defaults, 300k timesteps; 10 deterministic evaluation episodes every 50k and 20 of the final
//! policy at the end (a seed's final is their mean); 16 adapref seeds, 8 of SB3 2.3.2 through
//! `adapref env-server`. The comparison SB3 − adapref PPO is [`compare_finals`]: `differs` by the
//! exact permutation test, `equivalent within ±m` by two one-sided tests with m = [`MARGIN`] ×
//! SB3's mean, else `undecided at this n`.

use std::path::Path;

use polars::prelude::*;

use super::final_evals::{final_evals_frame, finals_of};
use super::finals_comparison::{compare_finals, comparisons_frame, margin, stacks_frame};
use crate::store::StoreError;

/// The stacks, in table order.
pub const STACKS: [&str; 2] = ["adapref", "sb3-adapref"];

/// The equivalence margin as a share of SB3's mean final return.
pub const MARGIN: f64 = 0.10;

/// One row per finished run under `dir` ([`final_evals_frame`] on HalfCheetah).
///
/// # Errors
/// An unreadable or malformed run file.
pub fn cheetah_learning_frame(dir: &Path) -> Result<DataFrame, StoreError> {
    final_evals_frame(dir, "half-cheetah", &STACKS, "benches/learning_parity.sh cheetah")
}

/// Per stack: `stack, seeds, mean, ci_lo, ci_hi` ([`stacks_frame`] over [`STACKS`]).
pub fn cheetah_stacks_frame(runs: &DataFrame) -> PolarsResult<DataFrame> {
    stacks_frame(runs, &STACKS)
}

/// The one comparison, SB3 − adapref PPO: `comparison, diff, ci_lo, ci_hi, p, margin, verdict`.
pub fn cheetah_comparison_frame(runs: &DataFrame) -> PolarsResult<DataFrame> {
    let [ours, sb3] = STACKS.map(|s| finals_of(runs, s));
    let (ours, sb3) = (ours?, sb3?);
    let margin = margin(MARGIN, &sb3);
    let c = compare_finals(&sb3, &ours, margin, ["SB3 higher", "adapref PPO higher"], 63);
    comparisons_frame(&[("learner", c)], margin)
}
