//! Robust statistics over seeds (Agarwal et al., 2021, "Deep RL at the edge of the statistical
//! precipice", the `rliable` library):
//!
//! - final return: the mean of a seed's last `k` evaluations (k = 5 here);
//! - interquartile mean (IQM): the mean of the middle 50% of the values, trimming
//!   `⌊n/4⌋` from each end (`scipy.stats.trim_mean(x, 0.25)`);
//! - stratified bootstrap: resample seeds with replacement within each task (stratum), pool,
//!   recompute the statistic; the percentile interval of the resampled statistics;
//! - probability of improvement `P(X > Y) = (1/nm) Σ_ij [x_i > y_j] + ½ [x_i = y_j]` per task,
//!   averaged over tasks (the Mann–Whitney U statistic over `nm`);
//! - the difference of a statistic between two methods, `S(X) − S(Y)`, with the percentile
//!   interval of a two-sample bootstrap (each method's seeds resampled on their own). No verdict
//!   rests on it any more: with 5–10 seeds it undercovers (`tests/verdict_coverage.rs` measures
//!   it), and the tables use the inverted permutation test instead ([`super::permutation`]).

use crate::rng::Rng;

/// A confidence interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// Mean (NaN when empty).
pub fn mean(v: &[f64]) -> f64 {
    if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 }
}

/// Median of the values that are not NaN (NaN when there are none): a seed or stage that
/// recorded nothing does not move it.
pub fn median(v: &[f64]) -> f64 {
    let mut v: Vec<f64> = v.iter().copied().filter(|x| !x.is_nan()).collect();
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => (v[n / 2 - 1] + v[n / 2]) / 2.0,
    }
}

/// Mean and standard error of the mean `sd / √n` with the `n − 1` variance (NaN, NaN when
/// empty; s.e. 0 for one value).
pub fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = mean(v);
    if v.len() < 2 {
        return (m, if v.is_empty() { f64::NAN } else { 0.0 });
    }
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0);
    (m, (var / n).sqrt())
}

/// The mean of the last `k` evaluations of a curve (all of them if fewer).
pub fn final_return(curve: &super::Curve, k: usize) -> f64 {
    let n = curve.len();
    mean(&curve[n - k.min(n)..].iter().map(|p| p.1).collect::<Vec<_>>())
}

/// The interquartile mean: sort, drop `⌊n/4⌋` values at each end, average the rest.
pub fn iqm(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let cut = s.len() / 4;
    mean(&s[cut..s.len() - cut])
}

fn resample(strata: &[Vec<f64>], rng: &mut Rng) -> Vec<f64> {
    let mut out = Vec::with_capacity(strata.iter().map(Vec::len).sum());
    for s in strata {
        for _ in 0..s.len() {
            out.push(s[rng.below(s.len())]);
        }
    }
    out
}

/// The `p`-quantile of sorted values, linear interpolation between order statistics (numpy's
/// default).
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let h = p * (sorted.len() - 1) as f64;
    let (i, f) = (h.floor() as usize, h - h.floor());
    if i + 1 < sorted.len() { sorted[i] + f * (sorted[i + 1] - sorted[i]) } else { sorted[i] }
}

fn percentile_interval(mut stats: Vec<f64>, level: f64) -> Interval {
    stats.sort_by(f64::total_cmp);
    let a = (1.0 - level) / 2.0;
    Interval { lo: quantile(&stats, a), hi: quantile(&stats, 1.0 - a) }
}

/// The `level` (e.g. 0.95) percentile interval of `stat` over `reps` stratified bootstrap
/// resamples of `strata` (one vector of per-seed values per task), from `seed`.
///
/// # Panics
/// If a stratum is empty or `reps` is 0.
pub fn bootstrap_ci(
    strata: &[Vec<f64>],
    stat: fn(&[f64]) -> f64,
    reps: usize,
    level: f64,
    seed: u64,
) -> Interval {
    assert!(reps > 0 && strata.iter().all(|s| !s.is_empty()), "bootstrap needs values in every stratum");
    let mut rng = Rng::new(seed);
    percentile_interval((0..reps).map(|_| stat(&resample(strata, &mut rng))).collect(), level)
}

fn poi_one(x: &[f64], y: &[f64]) -> f64 {
    let mut s = 0.0;
    for &a in x {
        for &b in y {
            s += if a > b {
                1.0
            } else if a == b {
                0.5
            } else {
                0.0
            };
        }
    }
    s / (x.len() * y.len()) as f64
}

/// `P(X > Y)` averaged over tasks: `x[k]`, `y[k]` are the per-seed values of the two methods on
/// task `k`.
pub fn probability_of_improvement(x: &[Vec<f64>], y: &[Vec<f64>]) -> f64 {
    mean(&x.iter().zip(y).map(|(a, b)| poi_one(a, b)).collect::<Vec<_>>())
}

/// The percentile interval of [`probability_of_improvement`] over `reps` resamples, each
/// method's seeds resampled within each task.
pub fn probability_of_improvement_ci(
    x: &[Vec<f64>],
    y: &[Vec<f64>],
    reps: usize,
    level: f64,
    seed: u64,
) -> Interval {
    let mut rng = Rng::new(seed);
    let stats = (0..reps)
        .map(|_| {
            let rx: Vec<Vec<f64>> = x.iter().map(|s| resample(std::slice::from_ref(s), &mut rng)).collect();
            let ry: Vec<Vec<f64>> = y.iter().map(|s| resample(std::slice::from_ref(s), &mut rng)).collect();
            probability_of_improvement(&rx, &ry)
        })
        .collect();
    percentile_interval(stats, level)
}

/// `stat(x) − stat(y)` and its `level` percentile interval over `reps` two-sample bootstrap
/// resamples from `seed`: each group's items (one per seed: a final return, or a whole curve)
/// drawn with replacement from that group alone.
///
/// # Panics
/// If a group is empty or `reps` is 0.
pub fn difference_ci<T: Clone>(
    x: &[T],
    y: &[T],
    stat: impl Fn(&[T]) -> f64,
    reps: usize,
    level: f64,
    seed: u64,
) -> (f64, Interval) {
    assert!(reps > 0 && !x.is_empty() && !y.is_empty(), "a difference needs items in both groups");
    let mut rng = Rng::new(seed);
    let mut draw = |v: &[T]| -> Vec<T> { (0..v.len()).map(|_| v[rng.below(v.len())].clone()).collect() };
    let stats = (0..reps).map(|_| stat(&draw(x)) - stat(&draw(y))).collect();
    (stat(x) - stat(y), percentile_interval(stats, level))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn difference_interval_covers_the_shift_and_is_degenerate_for_constants() {
        let (d, c) = difference_ci(&[3.0; 4], &[1.0; 6], mean, 200, 0.95, 1);
        assert_eq!((d, c.lo, c.hi), (2.0, 2.0, 2.0));
        // Two samples of 0..49 shifted by 10: the difference is 10 with half-width
        // ≈ 1.96 · √2 · 14.43 / √50 ≈ 5.66.
        let y: Vec<f64> = (0..50).map(f64::from).collect();
        let x: Vec<f64> = y.iter().map(|v| v + 10.0).collect();
        let (d, c) = difference_ci(&x, &y, mean, 4000, 0.95, 3);
        assert_eq!(d, 10.0);
        assert!(c.lo < 10.0 && c.hi > 10.0 && c.lo > 0.0, "{c:?}");
        assert!(((c.hi - c.lo) / 2.0 - 5.66).abs() < 0.8, "{c:?}");
        // Any statistic of whole items: the maximum of each group.
        let (d, _) = difference_ci(&x, &y, |v| v.iter().copied().fold(f64::MIN, f64::max), 10, 0.95, 3);
        assert_eq!(d, 10.0);
    }

    #[test]
    fn iqm_trims_a_quarter_from_each_end() {
        assert_eq!(iqm(&[8.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]), 4.5);
        assert_eq!(iqm(&[1.0, 2.0, 3.0, 100.0]), 2.5);
        // Fewer than four values: nothing trimmed.
        assert_eq!(iqm(&[1.0, 2.0, 6.0]), 3.0);
    }

    #[test]
    fn final_return_averages_the_last_k_evaluations() {
        let c = [(1.0, 10.0), (2.0, 0.0), (3.0, 2.0), (4.0, 4.0)];
        assert_eq!(final_return(&c, 3), 2.0);
        assert_eq!(final_return(&c, 9), 4.0);
    }

    #[test]
    fn probability_of_improvement_counts_ties_as_half() {
        // (2>1) + (2<3) + (3>1) + (3=3)/2 = 2.5 of 4 pairs.
        assert_eq!(probability_of_improvement(&[vec![2.0, 3.0]], &[vec![1.0, 3.0]]), 0.625);
        // Two tasks are averaged: 1 and 0.
        assert_eq!(probability_of_improvement(&[vec![5.0], vec![0.0]], &[vec![1.0], vec![1.0]]), 0.5);
    }

    #[test]
    fn bootstrap_interval_is_degenerate_for_constants_and_near_the_normal_one_for_many_seeds() {
        let c = bootstrap_ci(&[vec![3.0; 5]], mean, 500, 0.95, 1);
        assert_eq!((c.lo, c.hi), (3.0, 3.0));
        // 0..99: mean 49.5, s.e. ≈ 28.87 / 10; the 95% interval ≈ ± 1.96 s.e. ≈ ± 5.66.
        let v: Vec<f64> = (0..100).map(f64::from).collect();
        let c = bootstrap_ci(std::slice::from_ref(&v), mean, 4000, 0.95, 7);
        assert!(c.lo < 49.5 && c.hi > 49.5);
        let half = (c.hi - c.lo) / 2.0;
        assert!((half - 5.66).abs() < 0.6, "half-width {half}");
        // Same seed, same interval.
        assert_eq!(c, bootstrap_ci(&[v], mean, 4000, 0.95, 7));
    }

    #[test]
    fn quantile_interpolates_like_numpy() {
        assert_eq!(quantile(&[0.0, 10.0, 20.0], 0.25), 5.0);
        assert_eq!(quantile(&[0.0, 10.0, 20.0], 1.0), 20.0);
    }
}
