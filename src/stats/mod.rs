//! Statistics of evaluation curves over seeds, and the tests that decide verdicts.
//!
//! - [`paper`]: the paper's own statistics (the maximum of the seed-mean curve, ± std over
//!   seeds, each seed's best evaluation), and [`held_out`]: that maximum scored on seeds that
//!   did not choose its time, so its optimism can be read off.
//! - [`permutation`]: label-permutation and paired sign-flip tests of any difference between
//!   two methods (the paper's statistic, final returns, accuracies), exact where enumeration is
//!   affordable, and the interval found by inverting them — the tests every verdict rests on.
//! - [`student`]: Student-t intervals of means (the per-method intervals) and Welch's test.
//! - [`binary`]: success counts for tasks whose seeds split into clusters (Clopper–Pearson,
//!   Fisher's exact test); [`multiplicity`]: Holm's adjustment over a table's family.
//! - [`verdict`]: the rule that turns a test and an interval into reproduced / reversed / not
//!   reproduced / inconclusive.
//! - [`robust`]: final return, interquartile mean, probability of improvement (the `rliable`
//!   methodology of Agarwal et al., 2021) and percentile-bootstrap intervals (kept for the
//!   probability of improvement; `tests/verdict_coverage.rs` shows why no verdict rests on
//!   them).
//!
//! A curve is one seed's evaluations as `(timesteps, mean return over its episodes)`, in time
//! order.

pub mod binary;
pub mod held_out;
pub mod multiplicity;
pub mod paper;
pub mod permutation;
pub mod robust;
pub mod student;
pub mod verdict;

pub use binary::{Count, clopper_pearson, fisher_exact, fisher_power};
pub use held_out::held_out_max_mean;
pub use multiplicity::holm;
pub use paper::{PaperReturn, aligned_rows, best_of_k, best_per_seed, paper_return, seed_mean_curve};
pub use permutation::{
    Permutation, Splits, max_mean_difference, paired, paired_means, two_sample, two_sample_means,
};
pub use robust::{
    Interval, bootstrap_ci, difference_ci, final_return, iqm, mean, mean_se, median,
    probability_of_improvement, probability_of_improvement_ci,
};
pub use student::{
    Welch, difference_in_differences_t, one_sample_t_p, student_t_quantile, student_t_two_sided, t_interval,
    welch_interval, welch_t_test,
};
pub use verdict::{ALPHA, Claim, Comparison, RULE, Verdict, compare, compare_means};

/// One seed's evaluations: `(timesteps, mean return)`.
pub type Curve = [(f64, f64)];

/// Evaluations averaged into a seed's final return.
pub const FINAL_EVALS: usize = 5;
/// Bootstrap resamples behind the interval of the probability of improvement.
pub const BOOTSTRAP_REPS: usize = 10_000;
/// Confidence level of every interval.
pub const LEVEL: f64 = 0.95;

/// Both kinds of statistics of one method's seeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Seeds.
    pub seeds: usize,
    /// The paper's headline (max of the seed-mean curve ± std).
    pub paper: Option<PaperReturn>,
    /// Mean over seeds of the final return (mean of the last [`FINAL_EVALS`] evaluations).
    pub final_mean: f64,
    /// Its 95% Student-t interval over seeds ([`t_interval`]).
    pub final_ci: Interval,
    /// Interquartile mean of the seeds' final returns.
    pub final_iqm: f64,
    /// Against a baseline's seeds (final returns), when given.
    pub versus: Option<Versus>,
}

/// The columns a [`Summary`] fills in a table frame, in the order of [`Summary::values`].
pub const SUMMARY_COLUMNS: [&str; 7] = [
    "paper_return",
    "paper_return_std",
    "paper_return_at",
    "final_return",
    "final_ci_lo",
    "final_ci_hi",
    "final_iqm",
];

impl Summary {
    /// The paper's headline, its std over seeds and its time, then the final return's mean, 95%
    /// interval and IQM, in the order of [`SUMMARY_COLUMNS`] (NaN where there is no paper
    /// statistic).
    pub fn values(&self) -> [f64; 7] {
        let nan = f64::NAN;
        let p = self.paper;
        [
            p.map_or(nan, |p| p.best),
            p.map_or(nan, |p| p.std),
            p.map_or(nan, |p| p.at),
            self.final_mean,
            self.final_ci.lo,
            self.final_ci.hi,
            self.final_iqm,
        ]
    }
}

/// A method's final returns against a baseline's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Versus {
    /// `P(method > baseline)` over seed pairs.
    pub poi: f64,
    /// Its 95% bootstrap interval.
    pub poi_ci: Interval,
    /// Welch's t-test of the final returns (method minus baseline).
    pub welch: Welch,
}

/// The final returns of curves, in seed order.
pub fn finals(curves: &[&Curve]) -> Vec<f64> {
    curves.iter().map(|c| final_return(c, FINAL_EVALS)).collect()
}

/// [`Summary`] of `curves` (one per seed, non-empty), against `baseline`'s when given.
pub fn summarise(curves: &[&Curve], baseline: Option<&[&Curve]>) -> Summary {
    let f = finals(curves);
    let versus = baseline.filter(|b| !b.is_empty()).map(|b| {
        let g = finals(b);
        Versus {
            poi: probability_of_improvement(std::slice::from_ref(&f), std::slice::from_ref(&g)),
            poi_ci: probability_of_improvement_ci(
                std::slice::from_ref(&f),
                std::slice::from_ref(&g),
                BOOTSTRAP_REPS,
                LEVEL,
                1,
            ),
            welch: welch_t_test(&f, &g),
        }
    });
    Summary {
        seeds: curves.len(),
        paper: paper_return(curves),
        final_mean: mean(&f),
        final_ci: t_interval(&f, LEVEL),
        final_iqm: iqm(&f),
        versus,
    }
}

/// The cells `paper`, `final [CI]`, `IQM`, `P(>base) [CI]`, `Welch p` of a [`Summary`]
/// (dashes where a statistic does not apply).
pub fn summary_cells(s: &Summary) -> [String; 5] {
    let paper = s.paper.map_or("–".into(), |p| format!("{:.0} ± {:.0}", p.best, p.std));
    let (poi, p) = s.versus.map_or(("–".into(), "–".into()), |v| {
        (format!("{:.2} [{:.2}, {:.2}]", v.poi, v.poi_ci.lo, v.poi_ci.hi), p_value(v.welch.p))
    });
    [
        paper,
        format!("{:.0} [{:.0}, {:.0}]", s.final_mean, s.final_ci.lo, s.final_ci.hi),
        format!("{:.0}", s.final_iqm),
        poi,
        p,
    ]
}

/// [`summary_cells`] as one markdown fragment, `a | b | c | d | e`.
pub fn markdown_cells(s: &Summary) -> String {
    summary_cells(s).join(" | ")
}

/// The headers of [`summary_cells`]; `baseline` names the method compared against.
pub fn summary_header(baseline: &str) -> [String; 5] {
    [
        "paper: max seed-mean ± std".into(),
        "final [95% CI]".into(),
        "final IQM".into(),
        format!("P(> {baseline}) [95% CI]"),
        "Welch p".into(),
    ]
}

/// The header cells matching [`markdown_cells`].
pub const MARKDOWN_HEADER: &str =
    "paper: max seed-mean ± std | final [95% CI] | final IQM | P(> baseline) [95% CI] | Welch p";

/// A p-value with two significant digits (`<0.001` below).
pub fn p_value(p: f64) -> String {
    if p.is_nan() {
        "–".into()
    } else if p < 0.001 {
        "<0.001".into()
    } else {
        format!("{p:.3}")
    }
}

/// The caption sentence that says which statistic is which.
pub const CAPTION: &str = "Paper: the maximum over evaluation times of the seed-mean curve (raw means of 20 \
     episodes), ± population std over seeds at that time, as the authors' `eval_utils.py` computes it (biased \
     upward: a maximum over noisy means). Final: each seed's mean of its last 5 evaluations; mean over seeds with \
     its 95% Student-t interval, and the interquartile mean. P(> baseline): probability that a \
     seed of this method ends above a seed of the baseline (ties ½), with its bootstrap interval; Welch p: \
     two-sided Welch t-test of the final returns (rliable methodology, Agarwal et al. 2021).";
