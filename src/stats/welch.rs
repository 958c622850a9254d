//! Welch's unequal-variance t-test, two-sided.
//!
//! `t = (x̄ − ȳ) / √(s²_x/n + s²_y/m)` with sample variances (n − 1), Welch–Satterthwaite
//! degrees of freedom `ν = (s²_x/n + s²_y/m)² / ((s²_x/n)²/(n−1) + (s²_y/m)²/(m−1))`, and
//! `p = P(|T_ν| ≥ |t|) = I_{ν/(ν+t²)}(ν/2, ½)`, the regularised incomplete beta function
//! (evaluated by its continued fraction, Numerical Recipes §6.4).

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

/// `P(|T| ≥ |t|)` for Student's t with `df` degrees of freedom.
pub fn student_t_two_sided(t: f64, df: f64) -> f64 {
    if !t.is_finite() || df.is_nan() || df <= 0.0 {
        return f64::NAN;
    }
    incomplete_beta(df / (df + t * t), df / 2.0, 0.5)
}

/// `ln Γ(x)`, Lanczos (g = 7, 9 terms), x > 0.
fn ln_gamma(x: f64) -> f64 {
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        let pi = std::f64::consts::PI;
        return (pi / (pi * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (i, &c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// The regularised incomplete beta function `I_x(a, b)`.
fn incomplete_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let front = (ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln()).exp();
    if x < (a + 1.0) / (a + b + 2.0) {
        front * beta_cf(x, a, b) / a
    } else {
        1.0 - front * beta_cf(1.0 - x, b, a) / b
    }
}

/// The continued fraction of `I_x(a, b)`, modified Lentz.
fn beta_cf(x: f64, a: f64, b: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 - qab * x / qap;
    if d.abs() < TINY {
        d = TINY;
    }
    d = 1.0 / d;
    let mut h = d;
    for m in 1..500 {
        let m = m as f64;
        let m2 = 2.0 * m;
        let aa = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        h *= d * c;
        let aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 + aa * d;
        d = if d.abs() < TINY { TINY } else { d };
        c = 1.0 + aa / c;
        c = if c.abs() < TINY { TINY } else { c };
        d = 1.0 / d;
        let del = d * c;
        h *= del;
        if (del - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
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
}
