//! The paper's three claims about what τ learns (Section 5.1, Figure 4 on Ant), tested per seed
//! on the last reward-model stage's test pairs:
//!
//! 1. **τ shape**: about 60% of the τ sit at τmax and about 10% at τ0. We report each seed's
//!    share at each bound (within 0.1% of τmax − τ0), as a mean over seeds with its 95%
//!    Student-t interval cut to [0, 1].
//! 2. **τ vs strength**: τ rises with the preference strength, i.e. the true reward difference
//!    in 5 equal-count bins. Per seed we take the Spearman correlation `ρ_s` between the bin
//!    index and the bin's mean τ, then report its mean over seeds with its 95% t interval, the
//!    one-sample t-test of "mean ρ_s = 0" over seeds (a claim about one method, not a difference
//!    between two: with 5 seeds an exact sign-flip test could never reach p < 0.05, its smallest
//!    p being 2/32), and how many seeds are strictly increasing.
//! 3. **Gaps vs strength**: on ambiguous pairs Ada-Pref learns smaller reward gaps than Pref,
//!    and on clear pairs larger ones. The two reward models have their own scales, so each
//!    seed's bin gaps are divided by that seed's mean gap over all its pairs:
//!    `g̃_k = mean_{bin k} d / mean_all d`. We report `g̃_1` (weakest bin) and `g̃_5` (strongest),
//!    each as adaptive minus Pref with the two-sided p of the exact label-permutation test over
//!    seeds and the 95% interval found by inverting it ([`crate::stats::two_sample`]).
//!    The raw gaps, as the paper draws them, sit beside these.
//!
//! Verdicts:
//!
//! - τ vs strength: **flat** if τ hardly moves across the bins, whatever `ρ_s` says: each
//!   seed's spread, `max_k τ̄_k − min_k τ̄_k` over its bin means `τ̄_k` divided by the τ range
//!   (as for the shares), is below [`FLAT_TOLERANCE`] on average over seeds. Else the rule of
//!   [`crate::stats::Verdict`] on the t-test of `ρ_s` (claimed rise): reproduced where
//!   p < 0.05 and the mean `ρ_s` > 0, reversed where p < 0.05 and it is < 0, inconclusive
//!   otherwise.
//!   (Ranks ignore size: with τ pinned at τ0 and a handful of strong pairs a hair above it,
//!   `ρ_s` is 0.71 on every seed, an interval above 0 for a rise of a thousandth of the τ
//!   range.)
//! - Gaps: reproduced if the test of `Δg̃_1` is reproduced (p < 0.05, below 0) **and** that
//!   of `Δg̃_5` (p < 0.05, above 0), reversed if both are reversed, else inconclusive.
//!
//! The table's family for Holm's adjustment is every test in it (`ρ_s`, `Δg̃_1`, `Δg̃_5` of every
//! row); the adjusted p-values sit beside the raw ones.
//! - τ shape has no single number to pass or fail, so its shares are reported beside the
//!   paper's.
//!
//! Beside the claims, how far the run's τ solver (the paper's projected Newton, eq. 8–9, a fixed
//! number of steps from τ = 1) left each pair from the exact minimiser τ* of `ℓ(d, ·)` (eq. 4)
//! (`clip(|d| / c(ρ0), τ0, τmax)` for the linear form): a τ far from τ* would make the loss the
//! runs trained with differ from the loss the paper analyses.

use std::collections::BTreeMap;

use polars::prelude::*;

use super::{STRENGTH_BINS, select};
use crate::rlhf::{Method, PairRecord, strength_bins};

use crate::stats::{
    Claim, Interval, LEVEL, Verdict, holm, mean, one_sample_t_p, t_interval, two_sample_means,
};

use crate::store::{NumColumns, num_column};

/// The paper's shares of τ at τ0 and at τmax (Ant, Ada-Pref; read off Figure 4's histogram).
pub const PAPER_SHARES: (f64, f64) = (0.10, 0.60);

/// A pair's τ counts as off the exact τ* when they differ by more than this fraction of
/// `τmax − τ0`.
pub const SOLVER_TOLERANCE: f64 = 0.01;

/// τ counts as flat in strength when its bin means span less than this fraction of the τ
/// range (mean over seeds): the τ-vs-strength verdict is then `flat`.
pub const FLAT_TOLERANCE: f64 = 0.01;

/// One run's test pairs, the exact τ* of each, and its τ bounds.
struct SeedPairs {
    pairs: Vec<PairRecord>,
    tau_exact: Vec<f64>,
    tau0: f64,
    /// τmax; `None` for the quadratic form, which has no upper bound.
    tau_max: Option<f64>,
}

impl SeedPairs {
    /// The width of the τ this run could reach: `τmax − τ0`, or for the quadratic form the
    /// largest exact τ* less τ0.
    fn span(&self) -> f64 {
        self.tau_max.unwrap_or_else(|| self.tau_exact.iter().copied().fold(self.tau0, f64::max)) - self.tau0
    }

    /// The share of pairs whose τ lies within 0.1% of [`SeedPairs::span`] of `at`.
    fn share_at(&self, at: f64) -> f64 {
        let tol = 1e-3 * self.span();
        self.pairs.iter().filter(|p| (p.tau as f64 - at).abs() <= tol).count() as f64
            / self.pairs.len() as f64
    }

    /// The mean of `|τ − τ*|` over the pairs, and the share of pairs where it exceeds
    /// [`SOLVER_TOLERANCE`] of [`SeedPairs::span`].
    fn solver_gap(&self) -> (f64, f64) {
        let gaps: Vec<f64> =
            self.pairs.iter().zip(&self.tau_exact).map(|(p, &x)| (p.tau as f64 - x).abs()).collect();
        let tol = SOLVER_TOLERANCE * self.span();
        (mean(&gaps), gaps.iter().filter(|&&g| g > tol).count() as f64 / gaps.len() as f64)
    }
}

fn by_seed(pairs: &DataFrame, set: &str, env: &str, method: &str) -> PolarsResult<Vec<SeedPairs>> {
    let d = select(pairs, set, env, method)?;
    if d.height() == 0 {
        return Ok(vec![]);
    }
    let cols = ["seed", "true_diff", "learned_diff", "tau", "tau_exact", "tau0", "tau_max"];
    let [seed, t, l, tau, exact, t0, tm]: [Vec<f64>; 7] = cols
        .map(|c| num_column(&d, c))
        .into_iter()
        .collect::<PolarsResult<Vec<_>>>()?
        .try_into()
        .expect("seven");
    let mut out: BTreeMap<u64, SeedPairs> = BTreeMap::new();
    for i in 0..d.height() {
        let e = out.entry(seed[i] as u64).or_insert(SeedPairs {
            pairs: vec![],
            tau_exact: vec![],
            tau0: t0[i],
            tau_max: (method != Method::AdaPrefQuad.as_str()).then_some(tm[i]),
        });
        e.tau_exact.push(exact[i]);
        e.pairs.push(PairRecord { true_diff: t[i] as f32, learned_diff: l[i] as f32, tau: tau[i] as f32 });
    }
    Ok(out.into_values().collect())
}

/// Spearman's rank correlation of `1..n` with `v` (ties get their mean rank).
pub fn spearman_with_index(v: &[f64]) -> f64 {
    let n = v.len();
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
    let mut rank = vec![0.0; n];
    let mut i = 0;
    while i < n {
        let mut j = i;
        while j + 1 < n && v[idx[j + 1]] == v[idx[i]] {
            j += 1;
        }
        for k in i..=j {
            rank[idx[k]] = (i + j) as f64 / 2.0 + 1.0;
        }
        i = j + 1;
    }
    let x: Vec<f64> = (1..=n).map(|k| k as f64).collect();
    let (mx, my) = (mean(&x), mean(&rank));
    let cov: f64 = x.iter().zip(&rank).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum::<f64>().sqrt();
    let sy: f64 = rank.iter().map(|b| (b - my).powi(2)).sum::<f64>().sqrt();
    if sy == 0.0 { f64::NAN } else { cov / (sx * sy) }
}

/// The numeric columns of [`tau_claims_frame`], in order.
pub const TAU_CLAIMS_NUMERIC: [&str; 23] = [
    "seeds",
    "pairs_per_seed",
    "at_tau0",
    "at_tau0_lo",
    "at_tau0_hi",
    "at_tau_max",
    "at_tau_max_lo",
    "at_tau_max_hi",
    "paper_at_tau0",
    "paper_at_tau_max",
    "tau_weakest",
    "tau_strongest",
    "spearman",
    "spearman_lo",
    "spearman_hi",
    "increasing_seeds",
    "gap_weak_pref",
    "gap_weak_ada",
    "gap_strong_pref",
    "gap_strong_ada",
    "rel_gap_weak_diff",
    "rel_gap_weak_lo",
    "rel_gap_weak_hi",
];

/// The tests' columns of [`tau_claims_frame`], after the solver's: the raw two-sided p of
/// `ρ_s` (one-sample t), `Δg̃_1` and `Δg̃_5` (label permutation), then each Holm-adjusted.
pub const TAU_CLAIMS_TESTS: [&str; 6] = [
    "spearman_p",
    "rel_gap_weak_p",
    "rel_gap_strong_p",
    "spearman_holm",
    "rel_gap_weak_holm",
    "rel_gap_strong_holm",
];

/// Per task and adaptive method of `set` with Pref beside it in the pairs frame
/// ([`super::rlhf_pairs_frame`]): the three claims' statistics and verdicts (`env`,
/// `method`, `tau_verdict`, `gap_verdict`, [`TAU_CLAIMS_NUMERIC`], `rel_gap_strong_diff`
/// with `_lo` / `_hi`, then the solver's fit: `solver_gap`, the mean over seeds of each seed's
/// mean `|τ − τ*|`, and `solver_off` / `solver_off_max`, the mean and worst seed's share of pairs
/// off τ* by more than [`SOLVER_TOLERANCE`] of `τmax − τ0` (for the quadratic form, which has no
/// τmax and no share at it, of the largest τ* less τ0)), and `tau_spread`, the mean over seeds
/// of the spread of the bin means of τ as a fraction of the τ range (see the module's verdicts).
///
/// # Errors
/// A frame without the expected columns.
pub fn tau_claims_frame(pairs: &DataFrame, set: &str) -> PolarsResult<DataFrame> {
    let (mut env_c, mut method_c, mut tv, mut gv) = (vec![], vec![], vec![], vec![]);
    let names = TAU_CLAIMS_NUMERIC
        .iter()
        .copied()
        .chain([
            "rel_gap_strong_diff",
            "rel_gap_strong_lo",
            "rel_gap_strong_hi",
            "solver_gap",
            "solver_off",
            "solver_off_max",
            "tau_spread",
        ])
        .chain(TAU_CLAIMS_TESTS);
    let mut num = NumColumns::new(names);
    let envs = super::env_order(super::distinct(&select(pairs, set, "", "")?, "env"));
    for env in envs {
        let pref = by_seed(pairs, set, &env, Method::Pref.as_str())?;
        for adaptive in [Method::AdaPref.as_str(), Method::AdaPrefQuad.as_str()] {
            let ada = by_seed(pairs, set, &env, adaptive)?;
            if ada.is_empty() || pref.is_empty() {
                continue;
            }
            let at0: Vec<f64> = ada.iter().map(|s| s.share_at(s.tau0)).collect();
            let atm: Vec<f64> = ada.iter().map(|s| s.tau_max.map_or(f64::NAN, |m| s.share_at(m))).collect();
            // A t interval cut to the range the quantity lives in (a share in [0, 1], a
            // correlation in [−1, 1]): the true value is inside, so the cut loses no coverage.
            let ci = |v: &[f64], lo: f64, hi: f64| {
                let c = t_interval(v, LEVEL);
                Interval { lo: c.lo.clamp(lo, hi), hi: c.hi.clamp(lo, hi) }
            };
            let bins = |s: &SeedPairs| strength_bins(&s.pairs, STRENGTH_BINS);
            let ada_bins: Vec<_> = ada.iter().map(bins).collect();
            let taus: Vec<Vec<f64>> = ada_bins.iter().map(|b| b.iter().map(|x| x.1).collect()).collect();
            let rho: Vec<f64> = taus.iter().map(|t| spearman_with_index(t)).filter(|r| !r.is_nan()).collect();
            let increasing = taus.iter().filter(|t| t.windows(2).all(|w| w[1] > w[0])).count();
            let range = |t: &[f64]| {
                t.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                    - t.iter().copied().fold(f64::INFINITY, f64::min)
            };
            let spread = mean(&taus.iter().zip(&ada).map(|(t, s)| range(t) / s.span()).collect::<Vec<_>>());
            let rel = |s: &SeedPairs, k: usize| {
                let all = mean(&s.pairs.iter().map(|p| p.learned_diff as f64).collect::<Vec<_>>());
                bins(s).get(k).map_or(f64::NAN, |b| b.2 / all)
            };
            let raw = |v: &[SeedPairs], k: usize| {
                mean(&v.iter().map(|s| bins(s).get(k).map_or(f64::NAN, |b| b.2)).collect::<Vec<_>>())
            };
            let last = STRENGTH_BINS - 1;
            let rel_diff = |k: usize, seed| {
                let a: Vec<f64> = ada.iter().map(|s| rel(s, k)).collect();
                let b: Vec<f64> = pref.iter().map(|s| rel(s, k)).collect();
                let t = two_sample_means(&a, &b, seed);
                (t.observed, t.interval(LEVEL), t.p())
            };
            let (weak, wci, weak_p) = rel_diff(0, 21);
            let (strong, sci, strong_p) = rel_diff(last, 22);
            let (rho_m, rci, rho_p) = if rho.is_empty() {
                (f64::NAN, Interval { lo: f64::NAN, hi: f64::NAN }, f64::NAN)
            } else {
                (mean(&rho), ci(&rho, -1.0, 1.0), one_sample_t_p(&rho))
            };
            let paper = if env == "ant" && adaptive == Method::AdaPref.as_str() {
                PAPER_SHARES
            } else {
                (f64::NAN, f64::NAN)
            };
            let (c0, cm) = (ci(&at0, 0.0, 1.0), ci(&atm, 0.0, 1.0));
            let mean_bin = |k: usize| {
                mean(&taus.iter().map(|t| t.get(k).copied().unwrap_or(f64::NAN)).collect::<Vec<_>>())
            };
            let solver: Vec<(f64, f64)> = ada.iter().map(SeedPairs::solver_gap).collect();
            let cells = [
                ada.len() as f64,
                mean(&ada.iter().map(|s| s.pairs.len() as f64).collect::<Vec<_>>()),
                mean(&at0),
                c0.lo,
                c0.hi,
                mean(&atm),
                cm.lo,
                cm.hi,
                paper.0,
                paper.1,
                mean_bin(0),
                mean_bin(last),
                rho_m,
                rci.lo,
                rci.hi,
                increasing as f64,
                raw(&pref, 0),
                raw(&ada, 0),
                raw(&pref, last),
                raw(&ada, last),
                weak,
                wci.lo,
                wci.hi,
                strong,
                sci.lo,
                sci.hi,
                mean(&solver.iter().map(|g| g.0).collect::<Vec<_>>()),
                mean(&solver.iter().map(|g| g.1).collect::<Vec<_>>()),
                solver.iter().map(|g| g.1).fold(f64::NAN, f64::max),
                spread,
                rho_p,
                weak_p,
                strong_p,
                f64::NAN,
                f64::NAN,
                f64::NAN,
            ];
            tv.push(
                if spread < FLAT_TOLERANCE {
                    "flat"
                } else {
                    Verdict::of(rho_m, rho_p, rci, Claim::direction(true)).as_str()
                }
                .to_string(),
            );
            let w = Verdict::of(weak, weak_p, wci, Claim::direction(false));
            let st = Verdict::of(strong, strong_p, sci, Claim::direction(true));
            gv.push(
                match (w, st) {
                    (Verdict::Reproduced, Verdict::Reproduced) => "reproduced",
                    (Verdict::Reversed, Verdict::Reversed) => "reversed",
                    _ => "inconclusive",
                }
                .to_string(),
            );
            env_c.push(env.clone());
            method_c.push(adaptive.to_string());
            num.push(cells);
        }
    }
    // Holm over the table's family: the three tests of every row.
    let pairs: Vec<(&str, &str)> =
        TAU_CLAIMS_TESTS[..3].iter().copied().zip(TAU_CLAIMS_TESTS[3..].iter().copied()).collect();
    num.adjust_family(&pairs, holm);
    let mut cols = vec![
        Column::new("env".into(), env_c),
        Column::new("method".into(), method_c),
        Column::new("tau_verdict".into(), tv),
        Column::new("gap_verdict".into(), gv),
    ];
    cols.extend(num.into_columns());
    DataFrame::new_infer_height(cols)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spearman_is_one_for_increasing_minus_one_for_decreasing_and_handles_ties() {
        assert!((spearman_with_index(&[0.1, 0.2, 0.5, 0.9, 1.0]) - 1.0).abs() < 1e-12);
        assert!((spearman_with_index(&[5.0, 4.0, 3.0, 2.0, 1.0]) + 1.0).abs() < 1e-12);
        assert!(spearman_with_index(&[1.0; 5]).is_nan());
        // Ranks 1, 2.5, 2.5, 4, 5 against 1..5: ρ = 9.5 / √(10 · 9.5).
        let r = spearman_with_index(&[1.0, 2.0, 2.0, 3.0, 4.0]);
        assert!((r - 9.5 / (10.0f64 * 9.5).sqrt()).abs() < 1e-12, "{r}");
    }
}
