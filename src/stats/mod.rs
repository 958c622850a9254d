//! Statistics of evaluation curves over seeds: the paper's own ([`paper`]: the maximum of the
//! seed-mean curve, ± std over seeds, each seed's best evaluation) and the robust ones a careful
//! reader wants beside them ([`robust`]: final return, interquartile mean, stratified-bootstrap
//! confidence intervals, probability of improvement — the `rliable` methodology of Agarwal et
//! al., 2021 — and [`welch`]'s t-test).
//!
//! A curve is one seed's evaluations as `(timesteps, mean return over its episodes)`, in time
//! order.

pub mod paper;
pub mod robust;
pub mod welch;

pub use paper::{PaperReturn, best_of_k, best_per_seed, paper_return, seed_mean_curve};
pub use robust::{
    Interval, bootstrap_ci, difference_ci, difference_in_differences_ci, final_return, iqm, mean, mean_se,
    median, probability_of_improvement, probability_of_improvement_ci,
};
pub use welch::{Welch, student_t_two_sided, welch_t_test};

/// One seed's evaluations: `(timesteps, mean return)`.
pub type Curve = [(f64, f64)];

/// Evaluations averaged into a seed's final return.
pub const FINAL_EVALS: usize = 5;
/// Bootstrap resamples behind every interval.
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
    /// Its 95% bootstrap interval over seeds.
    pub final_ci: Interval,
    /// Interquartile mean of the seeds' final returns.
    pub final_iqm: f64,
    /// Against a baseline's seeds (final returns), when given.
    pub versus: Option<Versus>,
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
        final_ci: bootstrap_ci(std::slice::from_ref(&f), mean, BOOTSTRAP_REPS, LEVEL, 0),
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
     a 95% bootstrap interval (10,000 resamples), and the interquartile mean. P(> baseline): probability that a \
     seed of this method ends above a seed of the baseline (ties ½), with its bootstrap interval; Welch p: \
     two-sided Welch t-test of the final returns (rliable methodology, Agarwal et al. 2021).";
