//! The paper's statistics, as the authors' `eval_utils.py` computes them.
//!
//! - Headline return (`load_data`): at every evaluation time, the mean over seeds of the raw
//!   evaluation means; the headline is the **maximum over time** of that seed-mean curve, and
//!   its spread the standard deviation over seeds (population, `np.std`) at that time. A
//!   maximum over ~300 noisy means is biased upward: it is not a final return.
//! - Percentile plot (`load_percentile_data`): each seed's **best** evaluation, sorted.
//! - Selection: each method's reported setting is the best of its grid by that headline
//!   (criterion 1). [`best_of_k`] estimates what picking the best of `k` settings adds when the
//!   settings are exchangeable (the null of no real difference between them): `E[max_{j≤k} R̂_j]`,
//!   each `R̂_j` the headline of `n` seeds drawn with replacement from the observed ones.

use std::collections::BTreeMap;

use super::Curve;

/// The paper's headline return of a method.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PaperReturn {
    /// `max_t mean_seeds R_s(t)`.
    pub best: f64,
    /// The evaluation time of that maximum (the first, on ties).
    pub at: f64,
    /// Population standard deviation over seeds at that time.
    pub std: f64,
}

/// The seed-mean curve `(t, mean_s R_s(t), population std_s R_s(t))` at the evaluation times
/// every seed reached.
pub fn seed_mean_curve(curves: &[&Curve]) -> Vec<(f64, f64, f64)> {
    let mut by_t: BTreeMap<u64, Vec<f64>> = BTreeMap::new();
    for c in curves {
        for &(t, r) in c.iter() {
            by_t.entry(t.to_bits()).or_default().push(r);
        }
    }
    let mut out: Vec<(f64, f64, f64)> = by_t
        .into_iter()
        .filter(|(_, v)| v.len() == curves.len())
        .map(|(t, v)| {
            let n = v.len() as f64;
            let m = v.iter().sum::<f64>() / n;
            (f64::from_bits(t), m, (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n).sqrt())
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// Each curve's values at the evaluation times every curve reached, in time order: the rows
/// the permutation tests and the held-out estimate take ([`super::permutation`],
/// [`super::held_out`]). The maximum over columns of these rows' mean is [`paper_return`].
pub fn aligned_rows(curves: &[&Curve]) -> Vec<Vec<f64>> {
    let mut count: BTreeMap<u64, usize> = BTreeMap::new();
    for c in curves {
        for &(t, _) in c.iter() {
            *count.entry(t.to_bits()).or_default() += 1;
        }
    }
    let mut times: Vec<f64> =
        count.into_iter().filter(|(_, k)| *k == curves.len()).map(|(t, _)| f64::from_bits(t)).collect();
    times.sort_by(f64::total_cmp);
    curves
        .iter()
        .map(|c| {
            let at: BTreeMap<u64, f64> = c.iter().map(|&(t, r)| (t.to_bits(), r)).collect();
            times.iter().map(|t| at[&t.to_bits()]).collect()
        })
        .collect()
}

/// The headline return of `curves` (one per seed); `None` without a common evaluation time.
pub fn paper_return(curves: &[&Curve]) -> Option<PaperReturn> {
    let mut best: Option<PaperReturn> = None;
    for (t, m, s) in seed_mean_curve(curves) {
        if best.is_none_or(|b| m > b.best) {
            best = Some(PaperReturn { best: m, at: t, std: s });
        }
    }
    best
}

/// Each seed's best evaluation (the points of the paper's percentile plot, sorted ascending).
pub fn best_per_seed(curves: &[&Curve]) -> Vec<f64> {
    let mut v: Vec<f64> =
        curves.iter().map(|c| c.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max)).collect();
    v.sort_by(f64::total_cmp);
    v
}

/// The expected headline of the best of `k` exchangeable settings, each the headline of
/// `curves.len()` seeds drawn with replacement from `curves`: the mean over `reps` draws from
/// `seed`. `k = 1` estimates the headline itself (with the bootstrap's own bias).
///
/// # Panics
/// If `curves` is empty, or `k` or `reps` is 0.
pub fn best_of_k(curves: &[&Curve], k: usize, reps: usize, seed: u64) -> f64 {
    assert!(!curves.is_empty() && k > 0 && reps > 0, "best_of_k needs curves, k ≥ 1 and reps ≥ 1");
    let mut rng = crate::rng::Rng::new(seed);
    let n = curves.len();
    let mut total = 0.0;
    for _ in 0..reps {
        let mut best = f64::NEG_INFINITY;
        for _ in 0..k {
            let draw: Vec<&Curve> = (0..n).map(|_| curves[rng.below(n)]).collect();
            best = best.max(paper_return(&draw).map_or(f64::NAN, |p| p.best));
        }
        total += best;
    }
    total / reps as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn best_of_k_adds_nothing_without_spread_and_grows_with_k_with_it() {
        let a = [(10.0, 1.0), (20.0, 2.0)];
        assert_eq!(best_of_k(&[&a, &a, &a], 50, 20, 1), 2.0);
        // Two seeds peaking at 0 and 10: a draw's headline is 0, 5 or 10 with chances ¼, ½, ¼.
        let (lo, hi) = ([(10.0, 0.0)], [(10.0, 10.0)]);
        let c: [&Curve; 2] = [&lo, &hi];
        let one = best_of_k(&c, 1, 4000, 2);
        assert!((one - 5.0).abs() < 0.3, "{one}");
        // Best of 2: P(max = 10) = 1 − ¾² = 7/16, P(max = 0) = 1/16, else 5: E = 5·8/16 + 10·7/16 = 6.875.
        let two = best_of_k(&c, 2, 4000, 2);
        assert!((two - 6.875).abs() < 0.3, "{two}");
        assert!(best_of_k(&c, 12, 400, 2) > two);
    }

    #[test]
    fn headline_is_the_maximum_of_the_seed_mean_curve_with_its_population_std() {
        let a = [(10.0, 1.0), (20.0, 5.0), (30.0, 3.0)];
        let b = [(10.0, 3.0), (20.0, 1.0), (30.0, 5.0)];
        // Seed means 2, 3, 4: the best is at 30 with values 3 and 5 (std 1), not either
        // seed's own best (5 at 20, 5 at 30).
        let p = paper_return(&[&a, &b]).unwrap();
        assert_eq!((p.best, p.at, p.std), (4.0, 30.0, 1.0));
        assert_eq!(best_per_seed(&[&a, &b]), vec![5.0, 5.0]);
    }

    #[test]
    fn only_times_every_seed_reached_count() {
        let a = [(10.0, 1.0), (20.0, 100.0)];
        let b = [(10.0, 3.0)];
        let p = paper_return(&[&a, &b]).unwrap();
        assert_eq!((p.best, p.at), (2.0, 10.0));
        assert!(paper_return(&[&a[1..], &b]).is_none());
        // The aligned rows keep the common time only, and their max-of-mean is the headline.
        assert_eq!(aligned_rows(&[&a, &b]), vec![vec![1.0], vec![3.0]]);
    }
}
