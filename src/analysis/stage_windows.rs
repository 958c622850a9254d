//! A reward-model statistic averaged over a window of training, seed by seed.

use std::collections::BTreeMap;

use polars::prelude::*;

use super::select;
use crate::stats::mean;
use crate::store::num_column;

/// Per seed of `method` on `env` in `set` (in seed order), the mean of `column` over its stages
/// at timesteps in `(from, to]`, non-finite values skipped; a seed with no such stage is left
/// out.
///
/// # Errors
/// A frame without `seed`, `timesteps` or `column`.
pub fn seed_window_means(
    stages: &DataFrame,
    set: &str,
    env: &str,
    method: &str,
    column: &str,
    (from, to): (f64, f64),
) -> PolarsResult<Vec<f64>> {
    let d = select(stages, set, env, method)?;
    if d.height() == 0 {
        return Ok(vec![]);
    }
    let (s, t, x) = (num_column(&d, "seed")?, num_column(&d, "timesteps")?, num_column(&d, column)?);
    let mut by: BTreeMap<u64, Vec<f64>> = BTreeMap::new();
    for i in 0..d.height() {
        if t[i] > from && t[i] <= to && x[i].is_finite() {
            by.entry(s[i] as u64).or_default().push(x[i]);
        }
    }
    Ok(by.values().map(|v| mean(v)).collect())
}
