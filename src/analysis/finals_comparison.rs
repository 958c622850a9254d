//! Two stacks' final returns compared under a learning-parity protocol (the Ant placement, the
//! HalfCheetah learner comparison): per stack its seeds, mean and Student-t 95% interval; between
//! two stacks the difference of means by the exact label-permutation test with its inverted 95%
//! interval ([`crate::stats::compare_means`]) and a three-way verdict:
//!
//! - `differs (<which is higher>)` at p < [`ALPHA`];
//! - `equivalent within ±m` where both one-sided tests reject at [`ALPHA`] (two one-sided tests:
//!   the permutation test's 90% interval lies inside ±m), m fixed before the runs;
//! - `undecided at this n` otherwise. A non-significant difference is not called agreement.

use polars::prelude::*;

use super::final_evals::finals_of;
use crate::stats::{ALPHA, Claim, compare_means, mean, t_interval, two_sample_means};

/// Per stack of `stacks`: `stack, seeds, mean, ci_lo, ci_hi` (the Student-t 95% interval over
/// seeds; NaN where it does not exist).
pub fn stacks_frame(runs: &DataFrame, stacks: &[&str]) -> PolarsResult<DataFrame> {
    let finals: Vec<Vec<f64>> = stacks.iter().map(|s| finals_of(runs, s)).collect::<PolarsResult<_>>()?;
    let ci: Vec<_> = finals.iter().map(|v| t_interval(v, 0.95)).collect();
    df!(
        "stack" => stacks.to_vec(),
        "seeds" => finals.iter().map(|v| v.len() as u64).collect::<Vec<_>>(),
        "mean" => finals.iter().map(|v| if v.is_empty() { f64::NAN } else { mean(v) }).collect::<Vec<_>>(),
        "ci_lo" => ci.iter().map(|c| c.lo).collect::<Vec<_>>(),
        "ci_hi" => ci.iter().map(|c| c.hi).collect::<Vec<_>>(),
    )
}

/// One comparison `x − y` of final returns.
#[derive(Debug, Clone, PartialEq)]
pub struct FinalsComparison {
    /// `mean(x) − mean(y)`.
    pub diff: f64,
    /// The permutation test's inverted 95% interval.
    pub ci_lo: f64,
    /// Its upper end.
    pub ci_hi: f64,
    /// Two-sided exact (or Monte Carlo) permutation p.
    pub p: f64,
    /// `differs (…)`, `equivalent within ±m`, `undecided at this n`, or `no runs yet`.
    pub verdict: String,
}

/// Compares `x − y` with equivalence margin `margin` (NaN: no equivalence verdict);
/// `higher` names the higher stack for `[x higher, y higher]`; `seed` drives the permutation
/// draws when the splits are too many to enumerate.
pub fn compare_finals(x: &[f64], y: &[f64], margin: f64, higher: [&str; 2], seed: u64) -> FinalsComparison {
    if x.is_empty() || y.is_empty() {
        let nan = f64::NAN;
        return FinalsComparison { diff: nan, ci_lo: nan, ci_hi: nan, p: nan, verdict: "no runs yet".into() };
    }
    let d = compare_means(x, y, Claim::direction(true), false, seed);
    let tost = two_sample_means(x, y, seed + 10).interval(1.0 - 2.0 * ALPHA);
    let verdict = if d.p < ALPHA {
        format!("differs ({})", higher[usize::from(d.diff < 0.0)])
    } else if margin.is_finite() && -margin < tost.lo && tost.hi < margin {
        format!("equivalent within ±{margin:.0}")
    } else {
        "undecided at this n".to_string()
    };
    FinalsComparison { diff: d.diff, ci_lo: d.ci.lo, ci_hi: d.ci.hi, p: d.p, verdict }
}

/// The equivalence margin `share × |mean(reference)|` (NaN without reference runs: then no
/// comparison can be called equivalent).
pub fn margin(share: f64, reference: &[f64]) -> f64 {
    if reference.is_empty() { f64::NAN } else { share * mean(reference).abs() }
}

/// Named comparisons as a frame: `comparison, diff, ci_lo, ci_hi, p, margin, verdict`.
pub fn comparisons_frame(rows: &[(&str, FinalsComparison)], margin: f64) -> PolarsResult<DataFrame> {
    df!(
        "comparison" => rows.iter().map(|r| r.0).collect::<Vec<_>>(),
        "diff" => rows.iter().map(|r| r.1.diff).collect::<Vec<_>>(),
        "ci_lo" => rows.iter().map(|r| r.1.ci_lo).collect::<Vec<_>>(),
        "ci_hi" => rows.iter().map(|r| r.1.ci_hi).collect::<Vec<_>>(),
        "p" => rows.iter().map(|r| r.1.p).collect::<Vec<_>>(),
        "margin" => vec![margin; rows.len()],
        "verdict" => rows.iter().map(|r| r.1.verdict.clone()).collect::<Vec<_>>(),
    )
}
