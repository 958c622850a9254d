//! What a comparison says about a claim, decided by a test.
//!
//! The rule, written in every table's caption ([`RULE`]):
//!
//! - **reproduced**: the permutation test's two-sided `p < α` and the difference lies in the
//!   claimed direction;
//! - **reversed**: `p < α` and it lies the other way;
//! - **not reproduced**: the `1 − α` interval (the inverted test: [`super::Permutation::interval`])
//!   excludes the claimed size, on the near side (for a claimed gain `g > 0`: `hi < g`);
//! - **inconclusive** otherwise.
//!
//! `α` is [`ALPHA`] per comparison; the tables give Holm-adjusted p-values beside the raw ones
//! ([`super::holm`]) so a reader can see which verdicts survive the whole family.

use super::{Interval, LEVEL, paired, two_sample};

/// The level of every test: 0.05 (the intervals are `1 − ALPHA` = 95%).
pub const ALPHA: f64 = 0.05;

/// The rule, for captions.
pub const RULE: &str = "reproduced / reversed where the permutation test's two-sided p < 0.05 with the \
     difference in / against the claimed direction; not reproduced where the 95% interval (the inverted \
     permutation test) excludes the claimed size; otherwise inconclusive";

/// A claim: a difference in one direction, of a published size when there is one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Claim {
    /// `true` when the claim is a rise (positive difference).
    pub positive: bool,
    /// The published difference, when the paper gives one.
    pub size: Option<f64>,
}

impl Claim {
    /// A published gain `g` (its sign is the direction).
    pub fn gain(g: f64) -> Self {
        Claim { positive: g >= 0.0, size: Some(g) }
    }

    /// A direction with no size.
    pub fn direction(positive: bool) -> Self {
        Claim { positive, size: None }
    }
}

/// What a comparison says about a claim.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// Significant, in the claimed direction.
    Reproduced,
    /// The interval excludes the claimed size (and the test does not reject in either direction).
    NotReproduced,
    /// Significant, against the claimed direction.
    Reversed,
    /// Neither.
    Inconclusive,
}

impl Verdict {
    /// The verdict on a difference `observed` with two-sided `p` and interval `ci` about `claim`
    /// (module doc).
    pub fn of(observed: f64, p: f64, ci: Interval, claim: Claim) -> Self {
        if p < ALPHA && observed != 0.0 {
            if (observed > 0.0) == claim.positive { Verdict::Reproduced } else { Verdict::Reversed }
        } else {
            match claim.size {
                Some(g) if (g >= 0.0 && ci.hi < g) || (g < 0.0 && ci.lo > g) => Verdict::NotReproduced,
                _ => Verdict::Inconclusive,
            }
        }
    }

    /// Its name in tables.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::NotReproduced => "not reproduced",
            Verdict::Reversed => "reversed",
            Verdict::Inconclusive => "inconclusive",
        }
    }
}

/// One between-method comparison, as every verdict table makes it: the difference
/// `S(X) − S(Y)` of the maxima of the seed-mean rows ([`super::permutation`]; the plain
/// difference of means for one-value rows), the two-sided p of the label-permutation test, the
/// 95% interval found by inverting it, the paired sign-flip p where the seeds pair, and the
/// verdict on `claim`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Comparison {
    /// `S(X) − S(Y)`.
    pub diff: f64,
    /// Two-sided label-permutation p.
    pub p: f64,
    /// Its Monte Carlo standard error (0 when every split was enumerated).
    pub p_se: f64,
    /// The inverted test's interval at [`LEVEL`].
    pub ci: Interval,
    /// The paired sign-flip p (NaN where the seeds do not pair).
    pub paired_p: f64,
    /// [`Verdict::of`] the above.
    pub verdict: Verdict,
}

impl Comparison {
    /// No comparison (a side without seeds): NaN everywhere, inconclusive.
    pub const NONE: Comparison = Comparison {
        diff: f64::NAN,
        p: f64::NAN,
        p_se: f64::NAN,
        ci: Interval { lo: f64::NAN, hi: f64::NAN },
        paired_p: f64::NAN,
        verdict: Verdict::Inconclusive,
    };
}

/// [`Comparison`] of rows `x` against `y` (one row per seed, equal lengths) about `claim`;
/// `pairs`: `x[i]` and `y[i]` share a start, so the paired test applies too. Monte Carlo parts,
/// if any, draw from `seed`.
pub fn compare(x: &[&[f64]], y: &[&[f64]], claim: Claim, pairs: bool, seed: u64) -> Comparison {
    if x.is_empty() || y.is_empty() {
        return Comparison::NONE;
    }
    let t = two_sample(x, y, seed);
    let ci = t.interval(LEVEL);
    let p = t.p();
    let paired_p = if pairs && x.len() == y.len() { paired(x, y, seed ^ 0x9A1D).p() } else { f64::NAN };
    Comparison {
        diff: t.observed,
        p,
        p_se: t.p_se(),
        ci,
        paired_p,
        verdict: Verdict::of(t.observed, p, ci, claim),
    }
}

/// [`compare`] on one value per seed (differences of means).
pub fn compare_means(x: &[f64], y: &[f64], claim: Claim, pairs: bool, seed: u64) -> Comparison {
    let (rx, ry): (Vec<&[f64]>, Vec<&[f64]>) =
        (x.iter().map(std::slice::from_ref).collect(), y.iter().map(std::slice::from_ref).collect());
    compare(&rx, &ry, claim, pairs, seed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdict_follows_the_test_then_the_interval() {
        let ci = |lo, hi| Interval { lo, hi };
        let g = Claim::gain(150.0);
        assert_eq!(Verdict::of(100.0, 0.01, ci(10.0, 300.0), g), Verdict::Reproduced);
        assert_eq!(Verdict::of(-100.0, 0.01, ci(-300.0, -10.0), g), Verdict::Reversed);
        // An interval that barely excludes 0 but a p at the level is not a verdict.
        assert_eq!(Verdict::of(-100.0, 0.06, ci(-300.0, -1.0), g), Verdict::NotReproduced);
        assert_eq!(Verdict::of(-100.0, 0.2, ci(-300.0, 100.0), g), Verdict::NotReproduced);
        assert_eq!(Verdict::of(0.0, 0.9, ci(-300.0, 200.0), g), Verdict::Inconclusive);
        // A claimed fall, with no size: only the test decides.
        let fall = Claim::direction(false);
        assert_eq!(Verdict::of(-0.1, 0.001, ci(-0.2, -0.05), fall), Verdict::Reproduced);
        assert_eq!(Verdict::of(-0.1, 0.2, ci(-0.2, 0.05), fall), Verdict::Inconclusive);
    }

    #[test]
    fn a_comparison_reports_its_monte_carlo_error_only_when_it_samples() {
        let x: Vec<f64> = (0..5).map(|i| 10.0 + f64::from(i)).collect();
        let y: Vec<f64> = (0..5).map(f64::from).collect();
        // 5 + 5: all 252 splits; every x above every y, so p = 2/252 and a gain is reproduced.
        let exact = compare_means(&x, &y, Claim::gain(3.0), true, 1);
        assert_eq!((exact.p_se, exact.verdict), (0.0, Verdict::Reproduced));
        assert!((exact.p - 2.0 / 252.0).abs() < 1e-12 && (exact.paired_p - 2.0 / 32.0).abs() < 1e-12);
        // 13 + 13: C(26, 13) = 10,400,600 splits, so 20,000 are drawn and the p has an error.
        let x: Vec<f64> = (0..13).map(|i| f64::from(i) + 0.5).collect();
        let y: Vec<f64> = (0..13).map(f64::from).collect();
        let mc = compare_means(&x, &y, Claim::gain(8.0), false, 1);
        assert!(mc.p_se > 0.0 && mc.p_se < 0.005 && mc.p > 0.5, "{mc:?}");
        assert!(mc.paired_p.is_nan(), "not paired");
        assert_eq!(mc.verdict, Verdict::NotReproduced, "the interval lies below the claimed +8");
    }
}
