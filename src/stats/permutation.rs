//! Permutation tests of a difference between two methods, and the confidence interval found by
//! inverting them.
//!
//! Each seed of a method is one item: a row of values at common evaluation times (a whole
//! curve), or a single value (a final return, an accuracy). The statistic of a group of items
//! is the **maximum over columns of the group's column means**,
//!
//! `S(G) = max_t (1/|G|) Σ_{i∈G} v_i(t)`,
//!
//! which is the paper's headline `max_t mean_s R_s(t)` for curves and the plain mean for one
//! column. The tested difference is `Δ = S(X) − S(Y)`.
//!
//! - **Label permutation** ([`two_sample`]): under the null that the two methods' seeds are
//!   exchangeable, every split of the pooled `n + m` items into groups of `n` and `m` is as
//!   likely as the observed one. The two-sided p is the share of splits whose `|Δ_π|` reaches
//!   `|Δ|`. All `C(n+m, n)` splits are enumerated when there are at most [`EXACT_LIMIT`] of
//!   them (10 + 10 seeds: 184,756); otherwise [`MONTE_CARLO_SPLITS`] random splits are drawn and
//!   `p = (1 + #{|Δ_π| ≥ |Δ|}) / (1 + B)`, with its Monte Carlo standard error
//!   `√(p(1 − p)/B)` reported.
//! - **Paired sign flip** ([`paired`]): where seed `i` of both methods shares its start (same
//!   seed, same initial policy and first rollout), the null swaps the two items of each pair
//!   independently: `2^n` assignments.
//! - **Interval by test inversion** ([`Permutation::interval`]): under the location-shift
//!   model `X = Y + δ` (every value of every item of `X` moved by `δ`), the `level` interval is
//!   `{δ : p(δ) > 1 − level}`, `p(δ)` the test of `X − δ` against `Y`. Because a shift of
//!   every value moves each column mean of a group by `δ` times its share of `X` items, and so
//!   its maximum too, a split's statistic is linear in `δ`: `Δ_π(δ) = D_π − δ c_π` with
//!   `c_π = k_π/n − (n − k_π)/m` (`k_π` the `X` items in the first group). One enumeration
//!   serves every `δ`. With exact enumeration the interval covers a true shift with
//!   probability at least `level` for any distribution and any number of seeds, the
//!   non-smooth maximum included. A percentile bootstrap has no such promise: at 5–10 seeds it
//!   runs narrow even for a plain mean, with no t correction and a spread shrunk by
//!   `√((n−1)/n)` (`tests/verdict_coverage.rs` measures both).
//!
//! Reference: Good, *Permutation, Parametric, and Bootstrap Tests of Hypotheses* (2005),
//! §3.3 (two-sample), §3.6 (confidence intervals by inversion).

use crate::rng::Rng;

/// Splits (or sign assignments) enumerated exactly up to this many; Monte Carlo beyond.
pub const EXACT_LIMIT: u64 = 200_000;

/// Random splits drawn when enumeration would exceed [`EXACT_LIMIT`].
pub const MONTE_CARLO_SPLITS: usize = 20_000;

/// How the splits of a [`Permutation`] were taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Splits {
    /// Every split (or sign assignment), the observed one included.
    Exact,
    /// Random splits besides the observed one.
    MonteCarlo,
}

/// The outcome of a permutation test: the observed difference and, for every split, the
/// coefficients of its statistic as a function of a shift.
#[derive(Clone, Debug)]
pub struct Permutation {
    /// The observed `Δ = S(X) − S(Y)`.
    pub observed: f64,
    /// How the splits were taken.
    pub splits: Splits,
    /// `D_π` per split.
    d: Vec<f64>,
    /// `c_π` per split.
    c: Vec<f64>,
    /// Tolerance under which `|Δ_π|` counts as reaching `|Δ|` (floating-point ties).
    tie: f64,
}

impl Permutation {
    /// How many splits the p-value is taken over.
    pub fn len(&self) -> usize {
        self.d.len()
    }

    /// Whether there are no splits (never, for a built test).
    pub fn is_empty(&self) -> bool {
        self.d.is_empty()
    }

    /// The two-sided p of the null "no difference".
    pub fn p(&self) -> f64 {
        self.p_at(0.0)
    }

    /// The two-sided p of the null "`X` is `Y` shifted by `delta`".
    pub fn p_at(&self, delta: f64) -> f64 {
        let obs = (self.observed - delta).abs() - self.tie;
        let hits = self.d.iter().zip(&self.c).filter(|(d, c)| (*d - delta * *c).abs() >= obs).count();
        match self.splits {
            Splits::Exact => hits as f64 / self.d.len() as f64,
            Splits::MonteCarlo => (1 + hits) as f64 / (1 + self.d.len()) as f64,
        }
    }

    /// The Monte Carlo standard error of [`Permutation::p`] (0 for exact enumeration).
    pub fn p_se(&self) -> f64 {
        match self.splits {
            Splits::Exact => 0.0,
            Splits::MonteCarlo => {
                let p = self.p();
                (p * (1.0 - p) / self.d.len() as f64).sqrt()
            }
        }
    }

    /// The smallest p any data could give: for `N` exact splits, `2/N` when both groups have the
    /// same size (the observed split and its mirror) and `1/N` otherwise; at or above `1 − level`,
    /// no difference can be declared at that level.
    pub fn min_p(&self) -> f64 {
        match self.splits {
            Splits::Exact => {
                let sym = self.c.iter().filter(|c| (c.abs() - 1.0).abs() < 1e-12).count().max(1);
                sym as f64 / self.d.len() as f64
            }
            Splits::MonteCarlo => 1.0 / (1 + self.d.len()) as f64,
        }
    }

    /// The `level` interval for the shift `δ`: the shifts the test does not reject,
    /// `{δ : p(δ) ≥ 1 − level}` (a test rejects where `p < 1 − level`, as
    /// [`super::Verdict::of`] reads it), its ends found by stepping out from `Δ` (doubling) until
    /// the test rejects, then bisecting. Each split reaches `|Δ − δ|` on a closed range of `δ`
    /// around `Δ`, so `p(δ)` never rises away from `Δ` and the bisection finds the true ends.
    /// Infinite on a side where no shift is rejected (too few splits for the level: see
    /// [`Permutation::min_p`]).
    pub fn interval(&self, level: f64) -> super::Interval {
        // `1 − level` in floating point is 0.05000000000000004 for 0.95: a p of exactly 0.05
        // (6 of 120 splits) must not be rejected here while the verdict keeps it.
        let alpha = 1.0 - level - 1e-12;
        let kept = |delta: f64| self.p_at(delta) >= alpha;
        let scale = self.d.iter().map(|d| d.abs()).fold(self.observed.abs(), f64::max).max(1e-12);
        let end = |dir: f64| -> f64 {
            if self.min_p() >= alpha {
                return dir * f64::INFINITY;
            }
            let (mut inside, mut step) = (self.observed, scale);
            let mut outside = self.observed + dir * step;
            let mut tries = 0;
            while kept(outside) {
                inside = outside;
                step *= 2.0;
                outside = self.observed + dir * step;
                tries += 1;
                if tries > 60 {
                    return dir * f64::INFINITY;
                }
            }
            for _ in 0..60 {
                let mid = 0.5 * (inside + outside);
                if kept(mid) {
                    inside = mid;
                } else {
                    outside = mid;
                }
            }
            inside
        };
        super::Interval { lo: end(-1.0), hi: end(1.0) }
    }
}

/// Rows of equal length, one per seed.
fn check(rows: &[&[f64]]) -> usize {
    assert!(!rows.is_empty(), "a permutation test needs items");
    let t = rows[0].len();
    assert!(t > 0 && rows.iter().all(|r| r.len() == t), "every item needs the same number of columns");
    t
}

/// `max_t sum[t] / n`.
fn max_mean(sum: &[f64], n: usize) -> f64 {
    sum.iter().fold(f64::NEG_INFINITY, |a, &s| a.max(s)) / n as f64
}

/// `C(n, k)`, saturating.
pub fn binomial(n: u64, k: u64) -> u64 {
    let k = k.min(n - k);
    (0..k).fold(1u64, |acc, i| acc.saturating_mul(n - i) / (i + 1))
}

/// `S(X) − S(Y)`: the difference of the maxima over columns of the two groups' column means.
pub fn max_mean_difference(x: &[&[f64]], y: &[&[f64]]) -> f64 {
    let t = check(x).max(check(y));
    let sum = |g: &[&[f64]]| (0..t).map(|j| g.iter().map(|r| r[j]).sum::<f64>()).collect::<Vec<f64>>();
    max_mean(&sum(x), x.len()) - max_mean(&sum(y), y.len())
}

/// The two-sample label-permutation test of `S(X) − S(Y)` (module doc), exact up to
/// [`EXACT_LIMIT`] splits and Monte Carlo from `seed` beyond.
///
/// # Panics
/// If a group is empty or the items differ in length.
pub fn two_sample(x: &[&[f64]], y: &[&[f64]], seed: u64) -> Permutation {
    let (tx, ty) = (check(x), check(y));
    assert_eq!(tx, ty, "both groups need the same columns");
    let (n, m) = (x.len(), y.len());
    let pooled: Vec<&[f64]> = x.iter().chain(y).copied().collect();
    let total: Vec<f64> = (0..tx).map(|j| pooled.iter().map(|r| r[j]).sum()).collect();
    let observed = max_mean_difference(x, y);
    let (mut d, mut c) = (vec![], vec![]);
    let mut push = |sum1: &[f64], k: usize| {
        let sum2: Vec<f64> = total.iter().zip(sum1).map(|(a, b)| a - b).collect();
        d.push(max_mean(sum1, n) - max_mean(&sum2, m));
        c.push(k as f64 / n as f64 - (n - k) as f64 / m as f64);
    };
    let count = binomial((n + m) as u64, n as u64);
    let splits = if count <= EXACT_LIMIT {
        // Depth first over the first group's members in index order, carrying partial sums.
        let mut stack: Vec<Vec<f64>> = vec![vec![0.0; tx]; n + 1];
        let mut chosen: Vec<usize> = Vec::with_capacity(n);
        fn walk(
            start: usize,
            pooled: &[&[f64]],
            n: usize,
            nx: usize,
            stack: &mut Vec<Vec<f64>>,
            chosen: &mut Vec<usize>,
            push: &mut dyn FnMut(&[f64], usize),
        ) {
            let depth = chosen.len();
            if depth == n {
                let k = chosen.iter().filter(|&&i| i < nx).count();
                push(&stack[depth], k);
                return;
            }
            // Leave room for the members still to choose.
            for i in start..=pooled.len() - (n - depth) {
                let (lo, hi) = stack.split_at_mut(depth + 1);
                for ((s, p), v) in hi[0].iter_mut().zip(&lo[depth]).zip(pooled[i]) {
                    *s = p + v;
                }
                chosen.push(i);
                walk(i + 1, pooled, n, nx, stack, chosen, push);
                chosen.pop();
            }
        }
        walk(0, &pooled, n, n, &mut stack, &mut chosen, &mut push);
        Splits::Exact
    } else {
        let mut rng = Rng::new(seed);
        let mut idx: Vec<usize> = (0..n + m).collect();
        let mut sum1 = vec![0.0; tx];
        for _ in 0..MONTE_CARLO_SPLITS {
            // A partial Fisher–Yates shuffle draws the first group.
            for i in 0..n {
                let j = i + rng.below(n + m - i);
                idx.swap(i, j);
            }
            sum1.iter_mut().for_each(|s| *s = 0.0);
            for &i in &idx[..n] {
                for (s, v) in sum1.iter_mut().zip(pooled[i]) {
                    *s += v;
                }
            }
            let k = idx[..n].iter().filter(|&&i| i < n).count();
            push(&sum1, k);
        }
        Splits::MonteCarlo
    };
    Permutation { observed, splits, d, c, tie: tie(&pooled) }
}

/// A tolerance for floating-point ties at the scale of the values.
fn tie(items: &[&[f64]]) -> f64 {
    1e-9 * items.iter().flat_map(|r| r.iter()).fold(1e-300_f64, |a, v| a.max(v.abs()))
}

/// The paired sign-flip test of `S(X) − S(Y)` where `x[i]` and `y[i]` share a start (module
/// doc): every one of the `2^n` swaps of items within pairs, exact up to [`EXACT_LIMIT`] and
/// Monte Carlo from `seed` beyond.
///
/// # Panics
/// If the groups differ in size, are empty, or the items differ in length.
pub fn paired(x: &[&[f64]], y: &[&[f64]], seed: u64) -> Permutation {
    let t = check(x);
    assert!(x.len() == y.len() && check(y) == t, "a paired test needs pairs of equal items");
    let n = x.len();
    let observed = max_mean_difference(x, y);
    let (mut d, mut c) = (vec![], vec![]);
    let (mut s1, mut s2) = (vec![0.0; t], vec![0.0; t]);
    let mut eval = |keep: &dyn Fn(usize) -> bool| {
        s1.iter_mut().chain(s2.iter_mut()).for_each(|s| *s = 0.0);
        let mut k = 0;
        for i in 0..n {
            let (a, b) = if keep(i) {
                k += 1;
                (x[i], y[i])
            } else {
                (y[i], x[i])
            };
            for j in 0..t {
                s1[j] += a[j];
                s2[j] += b[j];
            }
        }
        d.push(max_mean(&s1, n) - max_mean(&s2, n));
        c.push((2 * k) as f64 / n as f64 - 1.0);
    };
    let splits = if n < 63 && (1u64 << n) <= EXACT_LIMIT {
        for mask in 0..(1u64 << n) {
            eval(&|i| mask >> i & 1 == 0);
        }
        Splits::Exact
    } else {
        let mut rng = Rng::new(seed);
        for _ in 0..MONTE_CARLO_SPLITS {
            let flips: Vec<bool> = (0..n).map(|_| rng.next_u64() >> 63 == 0).collect();
            eval(&|i| flips[i]);
        }
        Splits::MonteCarlo
    };
    let items: Vec<&[f64]> = x.iter().chain(y).copied().collect();
    Permutation { observed, splits, d, c, tie: tie(&items) }
}

/// [`two_sample`] on one value per seed (the difference of means).
pub fn two_sample_means(x: &[f64], y: &[f64], seed: u64) -> Permutation {
    let (rx, ry): (Vec<&[f64]>, Vec<&[f64]>) =
        (x.iter().map(std::slice::from_ref).collect(), y.iter().map(std::slice::from_ref).collect());
    two_sample(&rx, &ry, seed)
}

/// [`paired`] on one value per seed: the sign-flip test of the mean of `x[i] − y[i]`.
pub fn paired_means(x: &[f64], y: &[f64], seed: u64) -> Permutation {
    let (rx, ry): (Vec<&[f64]>, Vec<&[f64]>) =
        (x.iter().map(std::slice::from_ref).collect(), y.iter().map(std::slice::from_ref).collect());
    paired(&rx, &ry, seed)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(v: &[Vec<f64>]) -> Vec<&[f64]> {
        v.iter().map(Vec::as_slice).collect()
    }

    #[test]
    fn exact_two_sample_p_counts_splits_by_hand() {
        // x = {3, 4}, y = {1, 2}: Δ = 2. Of the C(4,2) = 6 splits, {3,4}|{1,2} and {1,2}|{3,4}
        // reach |Δ| = 2; the other four give |Δ_π| ∈ {0, 1}. p = 2/6.
        let t = two_sample_means(&[3.0, 4.0], &[1.0, 2.0], 0);
        assert_eq!((t.observed, t.len(), t.splits), (2.0, 6, Splits::Exact));
        assert!((t.p() - 2.0 / 6.0).abs() < 1e-15);
        assert!((t.min_p() - 2.0 / 6.0).abs() < 1e-15);
        // Under the shift δ = 2 the groups coincide: p = 1.
        assert_eq!(t.p_at(2.0), 1.0);
    }

    #[test]
    fn the_statistic_is_the_maximum_of_the_mean_curve() {
        // Seed means per time: x (1.5, 4), y (2, 2): S(x) − S(y) = 4 − 2.
        let x = [vec![1.0, 5.0], vec![2.0, 3.0]];
        let y = [vec![1.0, 0.0], vec![3.0, 4.0]];
        assert_eq!(max_mean_difference(&rows(&x), &rows(&y)), 2.0);
        // Shifting every value of x by δ moves the statistic by δ, as every split's D − δc.
        let t = two_sample(&rows(&x), &rows(&y), 0);
        let xs: Vec<Vec<f64>> = x.iter().map(|r| r.iter().map(|v| v - 0.7).collect()).collect();
        let shifted = two_sample(&rows(&xs), &rows(&y), 0);
        assert!((t.p_at(0.7) - shifted.p()).abs() < 1e-12);
    }

    #[test]
    fn shift_p_matches_testing_the_shifted_data_for_curves() {
        let mut rng = Rng::new(5);
        let x: Vec<Vec<f64>> = (0..4).map(|_| (0..6).map(|_| rng.normal() + 1.0).collect()).collect();
        let y: Vec<Vec<f64>> = (0..5).map(|_| (0..6).map(|_| rng.normal()).collect()).collect();
        let t = two_sample(&rows(&x), &rows(&y), 0);
        for delta in [-1.0, 0.3, 0.9, 2.5] {
            let xs: Vec<Vec<f64>> = x.iter().map(|r| r.iter().map(|v| v - delta).collect()).collect();
            let direct = two_sample(&rows(&xs), &rows(&y), 0);
            assert!((t.p_at(delta) - direct.p()).abs() < 1e-12, "δ = {delta}");
        }
    }

    #[test]
    fn monte_carlo_p_is_close_to_the_exact_one_and_reports_its_error() {
        let mut rng = Rng::new(9);
        let x: Vec<f64> = (0..12).map(|_| rng.normal() + 0.8).collect();
        let y: Vec<f64> = (0..12).map(|_| rng.normal()).collect();
        // C(24, 12) = 2,704,156 > EXACT_LIMIT: Monte Carlo.
        let mc = two_sample_means(&x, &y, 3);
        assert_eq!(mc.splits, Splits::MonteCarlo);
        // The exact p, by enumeration over the first 11 of each (C(22, 11) = 705,432 > limit),
        // is not available here; compare with Welch instead, which agrees for normal data.
        let w = super::super::welch_t_test(&x, &y).p;
        assert!((mc.p() - w).abs() < 0.03 + 4.0 * mc.p_se(), "MC {} ± {} vs Welch {w}", mc.p(), mc.p_se());
        assert!(mc.p_se() > 0.0 && mc.p_se() < 0.01);
        // Same seed, same p.
        assert_eq!(mc.p(), two_sample_means(&x, &y, 3).p());
    }

    #[test]
    fn paired_sign_flip_enumerates_two_to_the_n_swaps() {
        // Differences +1, +2, +3: Δ = 2; of the 8 sign patterns only all-plus and all-minus reach
        // |mean| = 2. p = 2/8.
        let t = paired_means(&[2.0, 4.0, 6.0], &[1.0, 2.0, 3.0], 0);
        assert_eq!((t.observed, t.len()), (2.0, 8));
        assert!((t.p() - 0.25).abs() < 1e-15);
        // Five pairs can never reach p < 0.05: 2/32.
        let five = paired_means(&[1.0, 2.0, 3.0, 4.0, 5.0], &[0.0; 5], 0);
        assert!((five.min_p() - 0.0625).abs() < 1e-15 && (five.p() - 0.0625).abs() < 1e-15);
        let ci = five.interval(0.95);
        assert!(ci.lo == f64::NEG_INFINITY && ci.hi == f64::INFINITY, "{ci:?}");
    }

    #[test]
    fn inverted_interval_brackets_the_observed_shift_and_its_ends_are_at_the_level() {
        let mut rng = Rng::new(11);
        let x: Vec<f64> = (0..8).map(|_| rng.normal() * 2.0 + 3.0).collect();
        let y: Vec<f64> = (0..8).map(|_| rng.normal() * 2.0).collect();
        let t = two_sample_means(&x, &y, 0);
        let ci = t.interval(0.95);
        assert!(ci.lo < t.observed && t.observed < ci.hi, "{ci:?}");
        assert!(t.p_at(ci.lo) > 0.05 && t.p_at(ci.hi) > 0.05);
        assert!(t.p_at(ci.lo - 1e-6) <= 0.05 && t.p_at(ci.hi + 1e-6) <= 0.05);
        // About as wide as the Welch t interval for normal data (half-width ≈ 2.14 · s.e.).
        let w = super::super::welch_interval(&x, &y, 0.95);
        let (a, b) = (ci.hi - ci.lo, w.hi - w.lo);
        assert!((a / b - 1.0).abs() < 0.2, "permutation {ci:?} vs Welch {w:?}");
    }

    #[test]
    fn zero_leaves_the_interval_exactly_when_the_test_rejects_it() {
        // 3 vs 7 seeds of small integers: ties put p on multiples of 1/120, 6/120 = 0.05 among
        // them, which is not a rejection (p < 0.05) and must stay inside the interval.
        let mut rng = Rng::new(21);
        let (mut at_level, mut rejected) = (0, 0);
        for _ in 0..300 {
            let x: Vec<f64> = (0..3).map(|_| (rng.below(5) + 2) as f64).collect();
            let y: Vec<f64> = (0..7).map(|_| rng.below(5) as f64).collect();
            let t = two_sample_means(&x, &y, 0);
            assert!((t.min_p() - 1.0 / 120.0).abs() < 1e-15, "unequal groups: the observed split alone");
            let (p, ci) = (t.p(), t.interval(0.95));
            assert_eq!(p < 0.05, !(ci.lo <= 0.0 && 0.0 <= ci.hi), "p {p}, {ci:?}, x {x:?}, y {y:?}");
            at_level += usize::from((p - 0.05).abs() < 1e-12);
            rejected += usize::from(p < 0.05);
        }
        assert!(
            at_level > 0 && rejected > 0,
            "the draws reach the level ({at_level}) and reject ({rejected})"
        );
    }

    #[test]
    fn binomial_coefficients() {
        assert_eq!(binomial(20, 10), 184_756);
        assert_eq!(binomial(10, 5), 252);
        assert_eq!(binomial(5, 0), 1);
    }
}
