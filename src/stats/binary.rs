//! Success counts: for a task whose seeds split into two clusters (Hopper: seeds that learn to
//! hop, seeds that collapse to a few steps), what differs between methods is the share of seeds
//! that learn, and a mean of the two clusters says little. Per method: the count `k` of `n`
//! seeds above a threshold fixed in advance, with the exact (Clopper–Pearson) interval of the
//! rate; between methods: Fisher's exact test of the 2×2 table.
//!
//! - Clopper–Pearson (1934): `[B(α/2; k, n − k + 1), B(1 − α/2; k + 1, n − k)]`, `B(q; a, b)`
//!   the `q`-quantile of the beta distribution (0 when `k = 0`, 1 when `k = n`). Coverage is at
//!   least `1 − α` for every rate.
//! - Fisher's exact test, two-sided: with the margins fixed, the first method's count is
//!   hypergeometric; `p = Σ P(j)` over the counts `j` no more probable than the observed one
//!   (R's `fisher.test`, `scipy.stats.fisher_exact`), with a relative tolerance of `1e-7` for
//!   ties.

use statrs::distribution::{Beta, ContinuousCDF};
use statrs::function::factorial::ln_binomial;

use super::Interval;

/// Seeds above a threshold, of all seeds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Count {
    /// Seeds that succeeded.
    pub k: u64,
    /// Seeds.
    pub n: u64,
}

impl Count {
    /// How many of `values` reach `threshold` (`≥`).
    pub fn reaching(values: &[f64], threshold: f64) -> Self {
        Count { k: values.iter().filter(|v| **v >= threshold).count() as u64, n: values.len() as u64 }
    }

    /// `k / n`.
    pub fn rate(self) -> f64 {
        self.k as f64 / self.n as f64
    }
}

/// The `level` Clopper–Pearson interval of the rate behind `c`.
///
/// # Panics
/// If `c.n` is 0 or `c.k > c.n`.
pub fn clopper_pearson(c: Count, level: f64) -> Interval {
    assert!(c.n > 0 && c.k <= c.n, "a rate needs 0 ≤ k ≤ n, n ≥ 1: got {} of {}", c.k, c.n);
    let a = (1.0 - level) / 2.0;
    let (k, n) = (c.k as f64, c.n as f64);
    let lo = if c.k == 0 { 0.0 } else { Beta::new(k, n - k + 1.0).expect("shapes > 0").inverse_cdf(a) };
    let hi =
        if c.k == c.n { 1.0 } else { Beta::new(k + 1.0, n - k).expect("shapes > 0").inverse_cdf(1.0 - a) };
    Interval { lo, hi }
}

/// Fisher's exact two-sided p for `x` against `y`.
pub fn fisher_exact(x: Count, y: Count) -> f64 {
    let (n1, n2, k) = (x.n, y.n, x.k + y.k);
    let lo = k.saturating_sub(n2);
    let hi = k.min(n1);
    let ln_p = |j: u64| ln_binomial(n1, j) + ln_binomial(n2, k - j) - ln_binomial(n1 + n2, k);
    let observed = ln_p(x.k);
    let p: f64 = (lo..=hi).map(ln_p).filter(|l| *l <= observed + 1e-7_f64.ln_1p()).map(f64::exp).sum();
    p.min(1.0)
}

/// `P(K = k)` for `K ~ Bin(n, p)`.
fn binomial_pmf(k: u64, n: u64, p: f64) -> f64 {
    if p <= 0.0 {
        return f64::from(u8::from(k == 0));
    }
    if p >= 1.0 {
        return f64::from(u8::from(k == n));
    }
    (ln_binomial(n, k) + k as f64 * p.ln() + (n - k) as f64 * (1.0 - p).ln()).exp()
}

/// The power of [`fisher_exact`] at level `alpha` for `n1` seeds at rate `p1` against `n2` at
/// `p2`: `Σ_{k1, k2} Bin(k1; n1, p1) Bin(k2; n2, p2) [p(k1, k2) < alpha]`, every outcome
/// enumerated. At `p1 = p2` it is the test's size, at most `alpha`.
pub fn fisher_power(n1: u64, p1: f64, n2: u64, p2: f64, alpha: f64) -> f64 {
    let mut power = 0.0;
    for k1 in 0..=n1 {
        for k2 in 0..=n2 {
            if fisher_exact(Count { k: k1, n: n1 }, Count { k: k2, n: n2 }) < alpha {
                power += binomial_pmf(k1, n1, p1) * binomial_pmf(k2, n2, p2);
            }
        }
    }
    power
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clopper_pearson_matches_scipy() {
        // scipy.stats.binomtest(3, 10).proportion_ci(method='exact')
        //   = (0.06673951117773447, 0.6524528500599973)
        let c = clopper_pearson(Count { k: 3, n: 10 }, 0.95);
        assert!((c.lo - 0.066_739_511_177_734_47).abs() < 1e-9, "{c:?}");
        assert!((c.hi - 0.652_452_850_059_997_3).abs() < 1e-9, "{c:?}");
        // The ends: 0 of 10 is [0, 1 − 0.025^(1/10)].
        let z = clopper_pearson(Count { k: 0, n: 10 }, 0.95);
        assert_eq!(z.lo, 0.0);
        assert!((z.hi - (1.0 - 0.025f64.powf(0.1))).abs() < 1e-9);
        assert_eq!(clopper_pearson(Count { k: 10, n: 10 }, 0.95).hi, 1.0);
    }

    #[test]
    fn fisher_exact_matches_scipy() {
        // scipy.stats.fisher_exact([[8, 2], [3, 7]]).pvalue = 0.06977851869492305
        let p = fisher_exact(Count { k: 8, n: 10 }, Count { k: 3, n: 10 });
        assert!((p - 0.069_778_518_694_923_05).abs() < 1e-9, "{p}");
        // scipy.stats.fisher_exact([[10, 0], [3, 7]]).pvalue = 0.0030959752321981426
        let p = fisher_exact(Count { k: 10, n: 10 }, Count { k: 3, n: 10 });
        assert!((p - 0.003_095_975_232_198_142_6).abs() < 1e-9, "{p}");
        // Equal counts: p = 1.
        assert!((fisher_exact(Count { k: 4, n: 10 }, Count { k: 4, n: 10 }) - 1.0).abs() < 1e-12);
        assert_eq!(Count::reaching(&[1.0, 5.0, 5.0, 9.0], 5.0), Count { k: 3, n: 4 });
    }

    /// Against an independent enumeration in exact rational binomials (pure Python, `math.comb`)
    /// of the same definition: the "about 0.02" quoted for 8 against 4 seeds at 50% and 85%.
    #[test]
    fn fisher_power_enumerates_every_outcome() {
        let cases = [
            ((8, 0.5, 4, 0.85), 0.019_853_759_765_624_996),
            ((64, 0.5, 24, 0.85), 0.865_154_946_294_549_1),
            ((64, 0.25, 24, 0.75), 0.991_150_859_721_319_2),
            ((10, 0.5, 10, 0.5), 0.012_779_235_839_843_75),
        ];
        for ((n1, p1, n2, p2), want) in cases {
            let got = fisher_power(n1, p1, n2, p2, 0.05);
            assert!((got - want).abs() < 1e-9, "{n1} at {p1} vs {n2} at {p2}: {got} ≠ {want}");
        }
        // Certain rates: every outcome is the one table; equal certain rates never reject.
        assert_eq!(fisher_power(10, 1.0, 10, 0.0, 0.05), 1.0);
        assert_eq!(fisher_power(10, 1.0, 10, 1.0, 0.05), 0.0);
    }
}
