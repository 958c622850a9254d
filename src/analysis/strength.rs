//! τ and the learned reward difference per bin of preference strength (Figures 4 and 7).

use polars::prelude::*;

use super::select;
use crate::store::num_column;

/// Bins of the preference-strength panels.
pub const STRENGTH_BINS: usize = 5;

/// One strength bin: `(mean true difference, mean τ, mean learned difference)`.
pub type StrengthBin = (f64, f64, f64);

/// Mean τ and mean learned difference per equal-count bin of the preference strength, from
/// rows of a [`rlhf_pairs_frame`]: `(mean true diff, mean τ, mean learned diff)`, weakest first.
pub fn pair_bins(
    df: &DataFrame,
    set: &str,
    env: &str,
    method: &str,
    bins: usize,
) -> PolarsResult<Vec<(f64, f64, f64)>> {
    let d = select(df, set, env, method)?;
    let (t, l, tau) = (num_column(&d, "true_diff")?, num_column(&d, "learned_diff")?, num_column(&d, "tau")?);
    let pairs: Vec<crate::rlhf::PairRecord> = t
        .iter()
        .zip(&l)
        .zip(&tau)
        .map(|((&t, &l), &tau)| crate::rlhf::PairRecord {
            true_diff: t as f32,
            learned_diff: l as f32,
            tau: tau as f32,
        })
        .collect();
    Ok(crate::rlhf::strength_bins(&pairs, bins))
}
