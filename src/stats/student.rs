//! Student's t: Welch's unequal-variance t-test (two-sided), its interval, and the t interval
//! of a mean.
//!
//! `t = (x̄ − ȳ) / √(s²_x/n + s²_y/m)` with sample variances (n − 1), Welch–Satterthwaite
//! degrees of freedom `ν = (s²_x/n + s²_y/m)² / ((s²_x/n)²/(n−1) + (s²_y/m)²/(m−1))`, and
//! `p = P(|T_ν| ≥ |t|) = I_{ν/(ν+t²)}(ν/2, ½)`, the regularised incomplete beta function;
//! the t distribution is `statrs`'s.

use statrs::distribution::{ContinuousCDF, StudentsT};

use super::Interval;

/// A Welch test's outcome.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Welch {
    /// The t statistic (positive when `x` has the larger mean).
    pub t: f64,
    /// Welch–Satterthwaite degrees of freedom.
    pub df: f64,
    /// Two-sided p-value (NaN with fewer than two values on a side or no variance).
    pub p: f64,
}

/// Welch's t-test of `x` against `y`.
pub fn welch_t_test(x: &[f64], y: &[f64]) -> Welch {
    let stats = |v: &[f64]| {
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        (m, v.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (n - 1.0), n)
    };
    if x.len() < 2 || y.len() < 2 {
        return Welch { t: f64::NAN, df: f64::NAN, p: f64::NAN };
    }
    let ((mx, vx, nx), (my, vy, ny)) = (stats(x), stats(y));
    let (ax, ay) = (vx / nx, vy / ny);
    let se2 = ax + ay;
    if se2 <= 0.0 {
        return Welch { t: f64::NAN, df: f64::NAN, p: f64::NAN };
    }
    let t = (mx - my) / se2.sqrt();
    let df = se2 * se2 / (ax * ax / (nx - 1.0) + ay * ay / (ny - 1.0));
    Welch { t, df, p: student_t_two_sided(t, df) }
}

/// `P(|T| ≥ |t|)` for Student's t with `df` degrees of freedom (`2·sf(|t|)`, statrs).
pub fn student_t_two_sided(t: f64, df: f64) -> f64 {
    if !t.is_finite() || df.is_nan() || df <= 0.0 {
        return f64::NAN;
    }
    let dist = StudentsT::new(0.0, 1.0, df).expect("df > 0");
    (2.0 * dist.sf(t.abs())).min(1.0_f64)
}

/// The `q`-quantile of Student's t with `df` degrees of freedom.
pub fn student_t_quantile(q: f64, df: f64) -> f64 {
    StudentsT::new(0.0, 1.0, df).map_or(f64::NAN, |d| d.inverse_cdf(q))
}

/// The `level` t interval of a mean: `x̄ ± t_{(1+level)/2, n−1} · s/√n` (sample sd, `n − 1`).
/// Its coverage is exact for normal values and close for others at `n ≥ 5` unless they are
/// strongly skewed or bimodal (then see the success counts of [`super::binary`]). NaN ends with
/// fewer than two values; a point for constant values.
pub fn t_interval(v: &[f64], level: f64) -> Interval {
    let (m, se) = super::mean_se(v);
    if v.len() < 2 {
        return Interval { lo: f64::NAN, hi: f64::NAN };
    }
    let h = student_t_quantile(0.5 + level / 2.0, v.len() as f64 - 1.0) * se;
    Interval { lo: m - h, hi: m + h }
}

/// How much a change moved a gap, `(x̄₂ − ȳ₂) − (x̄₁ − ȳ₁)`, with its `level` interval
/// `± t_{(1+level)/2, ν} · se`, `se² = Σ_g s²_g / n_g` over the four independent groups and
/// the Welch–Satterthwaite `ν = se⁴ / Σ_g (s²_g / n_g)² / (n_g − 1)`. NaN ends when a group has
/// fewer than two values. Where two groups share runs, their difference varies less than this
/// assumes and the interval is wider than it need be.
pub fn difference_in_differences_t(
    x2: &[f64],
    y2: &[f64],
    x1: &[f64],
    y1: &[f64],
    level: f64,
) -> (f64, Interval) {
    let m = super::mean;
    let d = (m(x2) - m(y2)) - (m(x1) - m(y1));
    let groups = [x2, y2, x1, y1];
    if groups.iter().any(|g| g.len() < 2) {
        return (d, Interval { lo: f64::NAN, hi: f64::NAN });
    }
    let a: Vec<(f64, f64)> = groups
        .iter()
        .map(|g| {
            let se = super::mean_se(g).1;
            (se * se, g.len() as f64 - 1.0)
        })
        .collect();
    let se2: f64 = a.iter().map(|x| x.0).sum();
    if se2 == 0.0 {
        return (d, Interval { lo: d, hi: d });
    }
    let df = se2 * se2 / a.iter().map(|(v, k)| v * v / k).sum::<f64>();
    let h = student_t_quantile(0.5 + level / 2.0, df) * se2.sqrt();
    (d, Interval { lo: d - h, hi: d + h })
}

/// The one-sample t-test of "the mean is 0": two-sided `p = P(|T_{n−1}| ≥ |x̄ / (s/√n)|)`; for
/// constant values, 0 when they are not 0 and 1 when they are. NaN with fewer than two values.
pub fn one_sample_t_p(v: &[f64]) -> f64 {
    let (m, se) = super::mean_se(v);
    if v.len() < 2 {
        f64::NAN
    } else if se == 0.0 {
        if m == 0.0 { 1.0 } else { 0.0 }
    } else {
        student_t_two_sided(m / se, v.len() as f64 - 1.0)
    }
}

/// The `level` Welch interval of `x̄ − ȳ`: `± t_{(1+level)/2, ν} · √(s²_x/n + s²_y/m)` with the
/// Welch–Satterthwaite `ν`. NaN ends with fewer than two values on a side.
pub fn welch_interval(x: &[f64], y: &[f64], level: f64) -> Interval {
    let d = super::mean(x) - super::mean(y);
    if x.len() < 2 || y.len() < 2 {
        return Interval { lo: f64::NAN, hi: f64::NAN };
    }
    let (sx, sy) = (super::mean_se(x).1, super::mean_se(y).1);
    let se = (sx * sx + sy * sy).sqrt();
    if se == 0.0 {
        return Interval { lo: d, hi: d };
    }
    let df = welch_t_test(x, y).df;
    let h = student_t_quantile(0.5 + level / 2.0, df) * se;
    Interval { lo: d - h, hi: d + h }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_tails_match_the_closed_forms_for_one_two_and_four_degrees_of_freedom() {
        for t in [0.3, 1.0, 2.5, 7.0] {
            // ν = 1 (Cauchy): 1 − (2/π) atan|t|.
            let p1 = 1.0 - 2.0 / std::f64::consts::PI * f64::atan(t);
            assert!((student_t_two_sided(t, 1.0) - p1).abs() < 1e-12, "ν=1, t={t}");
            // ν = 2: 1 − t/√(2 + t²).
            let p2 = 1.0 - t / (2.0 + t * t).sqrt();
            assert!((student_t_two_sided(t, 2.0) - p2).abs() < 1e-12, "ν=2, t={t}");
            // ν = 4: with θ = atan(t/2), 1 − sin θ (1 + ½ cos²θ)... written as
            // 1 − (t/√(4+t²)) (1 + 2/(4+t²)).
            let p4 = 1.0 - t / (4.0 + t * t).sqrt() * (1.0 + 2.0 / (4.0 + t * t));
            assert!((student_t_two_sided(t, 4.0) - p4).abs() < 1e-12, "ν=4, t={t}");
        }
        assert_eq!(student_t_two_sided(0.0, 3.0), 1.0);
    }

    #[test]
    fn welch_statistic_and_degrees_of_freedom_by_hand() {
        // x̄ = 2.5, s²_x = 5/3; ȳ = 5, s²_y = 20/3; s.e.² = 5/12 + 5/3 = 25/12.
        let w = welch_t_test(&[1.0, 2.0, 3.0, 4.0], &[2.0, 4.0, 6.0, 8.0]);
        let t = -2.5 / (25.0f64 / 12.0).sqrt();
        let df = (25.0f64 / 12.0).powi(2) / ((5.0f64 / 12.0).powi(2) / 3.0 + (5.0f64 / 3.0).powi(2) / 3.0);
        assert!((w.t - t).abs() < 1e-12 && (w.df - df).abs() < 1e-12, "{w:?}");
        assert!((df - 4.411_764_705_882_353).abs() < 1e-9);
        assert!((w.p - student_t_two_sided(t, df)).abs() < 1e-15);
        // Between the ν = 4 and ν = 5 tails of |t| = √3.
        assert!(w.p < student_t_two_sided(t, 4.0) && w.p > student_t_two_sided(t, 5.0));
        // Swapping the samples flips t only.
        let s = welch_t_test(&[2.0, 4.0, 6.0, 8.0], &[1.0, 2.0, 3.0, 4.0]);
        assert!((s.t + w.t).abs() < 1e-12 && (s.p - w.p).abs() < 1e-15);
        assert!(welch_t_test(&[1.0], &[1.0, 2.0]).p.is_nan());
    }

    #[test]
    fn t_interval_matches_scipy() {
        // scipy.stats.t.interval(0.95, 4, loc=3, scale=np.std([1,2,3,4,5], ddof=1)/np.sqrt(5))
        //   = (1.0367568385224393, 4.963243161477561)
        let c = t_interval(&[1.0, 2.0, 3.0, 4.0, 5.0], 0.95);
        assert!(
            (c.lo - 1.036_756_838_522_439_3).abs() < 1e-9 && (c.hi - 4.963_243_161_477_561).abs() < 1e-9,
            "{c:?}"
        );
        // t_{0.975, 9} = 2.2621571627409915 (scipy.stats.t.ppf(0.975, 9)).
        assert!((student_t_quantile(0.975, 9.0) - 2.262_157_162_740_991_5).abs() < 1e-9);
        // Welch's interval is centred on the difference and excludes 0 exactly when p < 0.05.
        let (x, y) = ([5.0, 6.0, 7.0, 8.0], [1.0, 2.0, 4.0, 3.0]);
        let w = welch_interval(&x, &y, 0.95);
        assert!(((w.lo + w.hi) / 2.0 - 4.0).abs() < 1e-12 && w.lo > 0.0);
        assert!(welch_t_test(&x, &y).p < 0.05);
        // Equal means with spread: an interval centred on 0, not NaN.
        let e = welch_interval(&[1.0, 3.0], &[0.0, 4.0], 0.95);
        assert!(e.lo < 0.0 && e.hi > 0.0 && (e.lo + e.hi).abs() < 1e-12, "{e:?}");
        // One sample: 1..5 has t = 3 / (1.5811/√5) = 4.2426; scipy.stats.ttest_1samp(range(1, 6), 0).pvalue.
        assert!((one_sample_t_p(&[1.0, 2.0, 3.0, 4.0, 5.0]) - 0.013_235_599_563_682_69).abs() < 1e-9);
        assert_eq!((one_sample_t_p(&[0.7; 4]), one_sample_t_p(&[0.0; 3])), (0.0, 1.0));
    }

    #[test]
    fn a_difference_in_differences_with_two_groups_constant_is_welchs_interval() {
        // x1, y1 constant: the gap's change is x̄₂ − ȳ₂ − const, with Welch's interval.
        let (x2, y2) = ([5.0, 6.0, 7.0, 9.0], [1.0, 2.0, 4.0, 3.0, 2.5]);
        let (d, c) = difference_in_differences_t(&x2, &y2, &[1.0; 3], &[4.0; 3], 0.95);
        let w = welch_interval(&x2, &y2, 0.95);
        assert!((d - (6.75 - 2.5 + 3.0)).abs() < 1e-12);
        assert!((c.lo - (w.lo + 3.0)).abs() < 1e-9 && (c.hi - (w.hi + 3.0)).abs() < 1e-9, "{c:?} {w:?}");
        let (_, c) = difference_in_differences_t(&[1.0; 2], &[1.0; 2], &[0.0; 2], &[0.0; 2], 0.95);
        assert_eq!((c.lo, c.hi), (0.0, 0.0));
    }
}
