//! The verdict machinery keeps its promise: on synthetic seed curves drawn from known
//! distributions, the 95% intervals behind every between-method verdict cover the true
//! difference at least 93% of the time, "reproduced" / "reversed" is declared under a null of
//! identical methods at most about 5% of the time, and a real shift is detected at the power of a
//! t-test on the same data. The percentile bootstrap the tables used before fails the same
//! coverage check ([`the_percentile_bootstrap_fails_the_coverage_check`]), so the check can fail.
//! (At 5 seeds the bootstrap runs narrow even for a plain mean: no t correction, a spread shrunk
//! by √((n−1)/n). Under the null, "the interval holds 0" and "no verdict" are one event for the
//! inverted test, so the shift scenarios are the ones that test the interval's construction.)
//!
//! Each draw runs [`adapref::stats::compare`], the function every return table calls per
//! comparison (the paper's statistic on whole curves, and the final return), with 5 seeds per
//! method as in Tables 3–4 (exact enumeration: 252 splits), and 8 seeds where noted
//! (12,870 splits).

use adapref::rng::Rng;
use adapref::stats::{
    Claim, Count, LEVEL, Verdict, clopper_pearson, compare, compare_means, difference_ci, fisher_exact, mean,
    welch_t_test,
};

/// Evaluation times per curve.
const TIMES: usize = 30;

/// One seed's curve: a learning curve rising to 1000, a seed effect (sd 300) and evaluation noise
/// (sd 150, independent per time), everything moved by `shift`.
fn learning_curve(rng: &mut Rng, shift: f64) -> Vec<f64> {
    let seed_effect = 300.0 * rng.normal();
    (0..TIMES)
        .map(|t| 1000.0 * (1.0 - (-(t as f64) / 8.0).exp()) + seed_effect + 150.0 * rng.normal() + shift)
        .collect()
}

/// A Hopper-like seed: with probability `learn` a learning curve to ~2000, else a collapse to
/// ~20 (a few-step episode).
fn bimodal_curve(rng: &mut Rng, learn: f64) -> Vec<f64> {
    if rng.uniform() < learn {
        learning_curve(rng, 0.0).into_iter().map(|v| 2.0 * v).collect()
    } else {
        (0..TIMES).map(|_| 20.0 + 3.0 * rng.normal()).collect()
    }
}

/// The mean of a curve's last 5 values (the tables' final return).
fn final_of(c: &[f64]) -> f64 {
    mean(&c[c.len() - 5..])
}

fn rows(v: &[Vec<f64>]) -> Vec<&[f64]> {
    v.iter().map(Vec::as_slice).collect()
}

/// Outcome rates over `reps` draws of (X, Y) = (`draw_x`, `draw_y`) curves, `n` seeds each, with
/// the true difference `truth` of both statistics.
struct Rates {
    /// Share of the paper-statistic intervals holding `truth`.
    cover_paper: f64,
    /// Share of the final-return intervals holding `truth`.
    cover_final: f64,
    /// Share of paper-statistic comparisons declared reproduced or reversed.
    decided_paper: f64,
    /// Share of final-return comparisons declared reproduced (the claimed direction: a gain).
    reproduced_final: f64,
    /// Share of Welch t-tests on the same final returns with p < 0.05 and a positive difference.
    welch_final: f64,
}

fn simulate(
    reps: usize,
    (n, m): (usize, usize),
    truth: f64,
    seed: u64,
    mut draw_x: impl FnMut(&mut Rng) -> Vec<f64>,
    mut draw_y: impl FnMut(&mut Rng) -> Vec<f64>,
) -> Rates {
    let mut rng = Rng::new(seed);
    let (mut cp, mut cf, mut dp, mut rf, mut wf) = (0, 0, 0, 0, 0);
    let claim = Claim::gain(150.0);
    for r in 0..reps {
        let x: Vec<Vec<f64>> = (0..n).map(|_| draw_x(&mut rng)).collect();
        let y: Vec<Vec<f64>> = (0..m).map(|_| draw_y(&mut rng)).collect();
        let paper = compare(&rows(&x), &rows(&y), claim, false, r as u64);
        let (fx, fy): (Vec<f64>, Vec<f64>) =
            (x.iter().map(|c| final_of(c)).collect(), y.iter().map(|c| final_of(c)).collect());
        let fin = compare_means(&fx, &fy, claim, false, r as u64);
        cp += usize::from(paper.ci.lo <= truth && truth <= paper.ci.hi);
        cf += usize::from(fin.ci.lo <= truth && truth <= fin.ci.hi);
        dp += usize::from(matches!(paper.verdict, Verdict::Reproduced | Verdict::Reversed));
        rf += usize::from(fin.verdict == Verdict::Reproduced);
        let w = welch_t_test(&fx, &fy);
        wf += usize::from(w.p < 0.05 && w.t > 0.0);
    }
    let share = |k: usize| k as f64 / reps as f64;
    let r = Rates {
        cover_paper: share(cp),
        cover_final: share(cf),
        decided_paper: share(dp),
        reproduced_final: share(rf),
        welch_final: share(wf),
    };
    // `cargo test --release --test verdict_coverage -- --nocapture` prints what was measured.
    eprintln!(
        "{n} + {m} seeds, truth {truth}, {reps} draws: coverage paper {:.3} final {:.3}; decided (paper) {:.3}; \
         reproduced (final) {:.3}, Welch {:.3}",
        r.cover_paper, r.cover_final, r.decided_paper, r.reproduced_final, r.welch_final
    );
    r
}

#[test]
fn under_the_null_intervals_cover_and_false_verdicts_stay_near_five_percent() {
    let r = simulate(2000, (5, 5), 0.0, 1, |g| learning_curve(g, 0.0), |g| learning_curve(g, 0.0));
    // 2000 draws: a binomial standard error of 0.005 at 95%.
    assert!(r.cover_paper >= 0.93, "paper-statistic coverage {}", r.cover_paper);
    assert!(r.cover_final >= 0.93, "final-return coverage {}", r.cover_final);
    assert!(r.decided_paper <= 0.065, "false verdicts (paper statistic) {}", r.decided_paper);
    assert!(r.reproduced_final <= 0.035, "false 'reproduced' (final, one direction) {}", r.reproduced_final);
}

/// Under a shift: both intervals cover it at least `min_cover` of the time, and the permutation
/// test detects it about as often as Welch's t on the same data (within 5 points).
fn assert_covers_with_the_power_of_welch(r: &Rates, min_cover: f64, label: &str) {
    assert!(
        r.cover_paper >= min_cover && r.cover_final >= min_cover,
        "{label}: coverage {} / {}",
        r.cover_paper,
        r.cover_final
    );
    assert!(
        r.reproduced_final >= r.welch_final - 0.05,
        "{label}: permutation {} vs Welch {}",
        r.reproduced_final,
        r.welch_final
    );
}

#[test]
fn under_a_shift_intervals_cover_it_and_the_test_has_the_power_of_a_t_test() {
    // Every value of X moved by +400 (≈ 1.2 seed sd): both statistics move by exactly 400.
    let r = simulate(1500, (5, 5), 400.0, 2, |g| learning_curve(g, 400.0), |g| learning_curve(g, 0.0));
    assert!(r.welch_final > 0.3, "the scenario has power: Welch {}", r.welch_final);
    assert_covers_with_the_power_of_welch(&r, 0.93, "5 + 5");
    // With 8 seeds per method (12,870 splits; 300 draws), the same shift is detected more often.
    let r8 = simulate(300, (8, 8), 400.0, 3, |g| learning_curve(g, 400.0), |g| learning_curve(g, 0.0));
    assert_covers_with_the_power_of_welch(&r8, 0.91, "8 + 8");
    assert!(
        r8.reproduced_final > r.reproduced_final,
        "8 seeds {} vs 5 {}",
        r8.reproduced_final,
        r.reproduced_final
    );
    // Groups of unequal size (4 + 6: 210 splits), where the statistic's coefficient in the shift
    // and the smallest p differ from the balanced case: the intervals still cover.
    let r46 = simulate(4000, (4, 6), 400.0, 6, |g| learning_curve(g, 400.0), |g| learning_curve(g, 0.0));
    assert_covers_with_the_power_of_welch(&r46, 0.93, "4 + 6");
}

#[test]
fn bimodal_seeds_under_the_null_give_no_more_false_verdicts_and_success_counts_keep_their_level() {
    let r = simulate(2000, (5, 5), 0.0, 4, |g| bimodal_curve(g, 0.5), |g| bimodal_curve(g, 0.5));
    assert!(r.cover_paper >= 0.93 && r.cover_final >= 0.93, "coverage {} {}", r.cover_paper, r.cover_final);
    assert!(r.decided_paper <= 0.065, "false verdicts {}", r.decided_paper);
    // Success counts of 10 seeds at a learning rate of 0.4: Clopper–Pearson covers it at least 95%
    // of the time, and Fisher's test rejects equal rates at most 5% of the time.
    let mut rng = Rng::new(5);
    let (mut covered, mut rejected, reps) = (0, 0, 4000);
    for _ in 0..reps {
        let count = |g: &mut Rng| Count { k: (0..10).filter(|_| g.uniform() < 0.4).count() as u64, n: 10 };
        let (a, b) = (count(&mut rng), count(&mut rng));
        let ci = clopper_pearson(a, LEVEL);
        covered += usize::from(ci.lo <= 0.4 && 0.4 <= ci.hi);
        rejected += usize::from(fisher_exact(a, b) < 0.05);
    }
    eprintln!(
        "success counts, {reps} draws: Clopper–Pearson coverage {covered}, Fisher rejections {rejected}"
    );
    assert!(covered as f64 / reps as f64 >= 0.95, "Clopper–Pearson coverage {covered} of {reps}");
    assert!(rejected as f64 / reps as f64 <= 0.05, "Fisher false rejections {rejected} of {reps}");
}

/// The machinery the tables used before: the percentile interval of a two-sample bootstrap of the
/// paper's statistic, with the verdict "reproduced / reversed where the interval excludes 0".
/// Under the same null it covers well under 93% and declares far more than 5% (at 5 seeds a
/// percentile bootstrap runs narrow for a plain mean too): the coverage assertions above would
/// fail on it.
#[test]
fn the_percentile_bootstrap_fails_the_coverage_check() {
    let mut rng = Rng::new(1);
    let reps = 1500;
    let (mut covered, mut decided) = (0, 0);
    let max_mean = |g: &[Vec<f64>]| -> f64 {
        (0..TIMES).map(|t| mean(&g.iter().map(|c| c[t]).collect::<Vec<_>>())).fold(f64::MIN, f64::max)
    };
    for r in 0..reps {
        let x: Vec<Vec<f64>> = (0..5).map(|_| learning_curve(&mut rng, 0.0)).collect();
        let y: Vec<Vec<f64>> = (0..5).map(|_| learning_curve(&mut rng, 0.0)).collect();
        let (_, ci) = difference_ci(&x, &y, max_mean, 1000, LEVEL, r as u64);
        covered += usize::from(ci.lo <= 0.0 && 0.0 <= ci.hi);
        decided += usize::from(ci.lo > 0.0 || ci.hi < 0.0);
    }
    let (cover, decide) = (covered as f64 / reps as f64, decided as f64 / reps as f64);
    eprintln!(
        "percentile bootstrap, n = 5, {reps} draws under the null: coverage {cover:.3}, decided {decide:.3}"
    );
    assert!(cover < 0.93, "the old interval would pass the coverage check: {cover}");
    assert!(decide > 0.065, "the old verdicts would pass the false-verdict check: {decide}");
}
