//! One method's evaluation curves on one task, summarised over seeds ([`CurveSummary`]): the
//! paper's smoothed learning curve and band, each seed's final and best return, the paper's
//! headline; and each seed's final episode length.

use std::collections::BTreeMap;

use polars::prelude::*;

use super::select;
use crate::store::num_column;

/// EMA weight of the newest point in the paper's smoothed curves.
pub const EMA_ALPHA: f64 = 0.1;

/// Evaluations averaged into a run's final return.
pub const FINAL_EVALS: usize = crate::stats::FINAL_EVALS;

/// Exponential moving average: `s_0 = x_0`, `s_t = α x_t + (1 − α) s_{t−1}`.
pub fn ema(x: &[f64], alpha: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(x.len());
    for &v in x {
        let s = out.last().map_or(v, |&p: &f64| alpha * v + (1.0 - alpha) * p);
        out.push(s);
    }
    out
}

/// One method's curves on one task, summarised over seeds.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveSummary {
    /// `pref`, `ada-pref`, `ada-pref-quad`.
    pub method: String,
    /// `(timesteps, mean, population std)` over seeds of the EMA-smoothed returns, at the
    /// evaluation times every seed reached (the paper's learning curve and band).
    pub points: Vec<(f64, f64, f64)>,
    /// Each seed's final return (mean of its last [`FINAL_EVALS`] raw evaluations), sorted.
    pub finals: Vec<f64>,
    /// Each seed's best raw evaluation, sorted (the paper's percentile plot).
    pub bests: Vec<f64>,
    /// The paper's headline: the maximum of the seed-mean raw curve, ± std over seeds.
    pub paper: Option<crate::stats::PaperReturn>,
    /// Each seed's raw evaluations `(timesteps, mean return)`, by seed.
    pub curves: Vec<Vec<(f64, f64)>>,
    /// The seeds of [`CurveSummary::curves`], ascending.
    pub seeds: Vec<u64>,
}

/// Summarises the evaluation curves of `method` on `env` in `set` of a [`rlhf_curves_frame`]
/// (`None` when there is no run).
pub fn summarise_curves(
    df: &DataFrame,
    set: &str,
    env: &str,
    method: &str,
) -> PolarsResult<Option<CurveSummary>> {
    if df.height() == 0 {
        return Ok(None);
    }
    let d = select(df, set, env, method)?;
    let (seeds, t, r) =
        (num_column(&d, "seed")?, num_column(&d, "timesteps")?, num_column(&d, "mean_return")?);
    let mut per_seed: BTreeMap<u64, Vec<(f64, f64)>> = BTreeMap::new();
    for ((&s, &t), &r) in seeds.iter().zip(&t).zip(&r) {
        per_seed.entry(s as u64).or_default().push((t, r));
    }
    if per_seed.is_empty() {
        return Ok(None);
    }
    let mut smoothed = vec![];
    let mut finals = vec![];
    for pts in per_seed.values_mut() {
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let raw: Vec<f64> = pts.iter().map(|p| p.1).collect();
        finals.push(crate::stats::final_return(pts, FINAL_EVALS));
        smoothed.push(pts.iter().map(|p| p.0).zip(ema(&raw, EMA_ALPHA)).collect::<Vec<_>>());
    }
    finals.sort_by(f64::total_cmp);
    let raw: Vec<&[(f64, f64)]> = per_seed.values().map(Vec::as_slice).collect();
    let ema_curves: Vec<&[(f64, f64)]> = smoothed.iter().map(Vec::as_slice).collect();
    Ok(Some(CurveSummary {
        method: method.to_string(),
        points: crate::stats::seed_mean_curve(&ema_curves),
        finals,
        bests: crate::stats::best_per_seed(&raw),
        paper: crate::stats::paper_return(&raw),
        seeds: per_seed.keys().copied().collect(),
        curves: per_seed.into_values().collect(),
    }))
}

/// Each seed's final mean episode length (the mean over its last [`FINAL_EVALS`] evaluations
/// of their mean episode lengths) for `method` on `env` in `set`, by seed.
///
/// # Errors
/// A frame without the expected columns.
pub fn final_lengths(df: &DataFrame, set: &str, env: &str, method: &str) -> PolarsResult<BTreeMap<u64, f64>> {
    let d = select(df, set, env, method)?;
    if d.height() == 0 {
        return Ok(BTreeMap::new());
    }
    let (seeds, t, l) =
        (num_column(&d, "seed")?, num_column(&d, "timesteps")?, num_column(&d, "mean_length")?);
    let mut per_seed: BTreeMap<u64, Vec<(f64, f64)>> = BTreeMap::new();
    for ((&s, &t), &l) in seeds.iter().zip(&t).zip(&l) {
        per_seed.entry(s as u64).or_default().push((t, l));
    }
    Ok(per_seed
        .into_iter()
        .map(|(s, mut pts)| {
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            (s, crate::stats::final_return(&pts, FINAL_EVALS))
        })
        .collect())
}
