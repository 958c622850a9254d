//! What Figure 5 can and cannot show, and the figure that can: with the linear regulariser the
//! optimal temperature is a function of the margin alone,
//!
//! `τ*(d) = argmin_{τ ∈ [τ0, τmax]} −τ log σ(d/τ) + (ρ0 − ln 2) τ`,
//!
//! (eq. 6, solved by [`crate::loss::AdaptiveLoss::solve`]), so "τ rises with the labellers'
//! confidence" holds for **any** model whose margins rise with confidence. The **control**
//! applies τ* to the final training margins of DPO, which never saw τ; Ada-DPO's recorded τ is
//! drawn beside it ([`ConfidencePlot`](crate::figures::ConfidencePlot) and [`tau_levels`]).
//!
//! The mixed-labeller condition knows each pair's annotator rationality βᵢ, so τ can be read
//! against the truth the paper's argument is about ([`RationalityPlot`]): if adaptive scaling
//! captures preference strength, Ada-DPO's τ should separate the near-deterministic from the
//! near-random pairs by more than the control does.

use polars::prelude::*;

use super::lang_runs::{ONE_BETA, is_default, select_in};
use crate::dpo::DpoMethod;
use crate::loss::Regularizer;
use crate::stats::mean_se;
use crate::store::col::lang as L;
use crate::store::{num_column, str_column};

/// τ* of eq. 6 at each margin `d = βh`, with the default Ada-DPO settings (linear regulariser,
/// τ0 0.1, τmax 5, ρ0 0.1), solved exactly.
pub fn formula_tau(margins: &[f64]) -> Vec<f64> {
    let c = crate::dpo::DpoConfig::default().adaptive.with_regularizer(Regularizer::Linear);
    let loss = c.with_solver(crate::loss::TauSolver::Exact).build().expect("the default settings are valid");
    margins.iter().map(|&d| loss.solve(d).tau).collect()
}

/// One group's mean τ: `(group key, mean, s.e., pairs)`.
pub type TauLevel = (f64, f64, f64, usize);

/// Mean τ per value of `key` (a pairs column: `confidence` or `beta_true`) over the training
/// pairs of the default runs of `method` in `condition`: Ada-DPO's recorded τ, or for the
/// control ([`formula_tau`] on the margins) any method's final margins.
pub fn tau_levels(
    pairs: &DataFrame,
    condition: &str,
    method: &str,
    key: &str,
    control: bool,
) -> PolarsResult<Vec<TauLevel>> {
    let rows = select_in(pairs, condition, |m, b, r| m == method && is_default(m, b, r))?;
    let split = str_column(pairs, L::SPLIT)?;
    let (k, tau, margin) =
        (num_column(pairs, key)?, num_column(pairs, L::TAU)?, num_column(pairs, L::MARGIN)?);
    let rows: Vec<usize> = rows.into_iter().filter(|&i| split[i] == "train" && !k[i].is_nan()).collect();
    let value: Vec<f64> = if control {
        formula_tau(&rows.iter().map(|&i| margin[i]).collect::<Vec<_>>())
    } else {
        rows.iter().map(|&i| tau[i]).collect()
    };
    let mut keys: Vec<f64> = rows.iter().map(|&i| k[i]).collect();
    keys.sort_by(f64::total_cmp);
    keys.dedup();
    Ok(keys
        .into_iter()
        .map(|g| {
            let v: Vec<f64> = rows
                .iter()
                .zip(&value)
                .filter(|(i, t)| k[**i] == g && !t.is_nan())
                .map(|(_, &t)| t)
                .collect();
            let (m, se) = mean_se(&v);
            (g, m, se, v.len())
        })
        .filter(|l| l.3 > 0)
        .collect())
}

/// The one-β condition's levels by confidence: Ada-DPO's recorded τ and the control.
pub fn confidence_levels(pairs: &DataFrame) -> PolarsResult<(Vec<TauLevel>, Vec<TauLevel>)> {
    Ok((
        tau_levels(pairs, ONE_BETA, DpoMethod::AdaDpo.as_str(), L::CONFIDENCE, false)?,
        tau_levels(pairs, ONE_BETA, DpoMethod::Dpo.as_str(), L::CONFIDENCE, true)?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::MIXED;

    /// τ* is τ0 at a zero margin, rises with |d|, and is the closed form of the linear
    /// regulariser's stationarity condition in between (checked against a fine grid).
    #[test]
    fn formula_tau_is_the_minimiser_of_eq6() {
        let t = formula_tau(&[0.0, 0.5, 1.0, 2.0, -2.0]);
        assert!((t[0] - 0.1).abs() < 1e-9, "{t:?}");
        assert!(t[1] <= t[2] && t[2] <= t[3], "{t:?}");
        assert!((t[3] - t[4]).abs() < 1e-9, "even in d");
        let loss = |d: f64, tau: f64| {
            -tau * crate::loss::math::log_sigmoid(d / tau) + (0.1 - std::f64::consts::LN_2) * tau
        };
        for (&d, &tau) in [0.5, 1.0, 2.0].iter().zip(&t[1..4]) {
            let best =
                (0..=4900).map(|k| 0.1 + k as f64 * 0.001).map(|x| loss(d, x)).fold(f64::MAX, f64::min);
            assert!(loss(d, tau) <= best + 1e-9, "d = {d}: τ* = {tau}");
        }
    }

    fn frame() -> DataFrame {
        // Two mixed runs: Ada-DPO with recorded τ, DPO whose margins feed the control.
        df!(
            "run" => ["a", "a", "a", "d", "d", "d"],
            "condition" => [MIXED; 6],
            "method" => ["ada-dpo", "ada-dpo", "ada-dpo", "dpo", "dpo", "dpo"],
            "seed" => [0u64; 6],
            "beta" => [0.1; 6],
            "rho0" => [0.1; 6],
            L::SPLIT => ["train", "train", "test", "train", "train", "train"],
            L::CONFIDENCE => [1u32, 4, 4, 1, 4, 4],
            L::BETA_TRUE => [0.1, 10.0, 10.0, 0.1, 10.0, 10.0],
            L::MARGIN => [0.0, 3.0, 9.0, 0.0, 1.0, 2.0],
            L::TAU => [0.2, 1.5, 9.9, 1.0, 1.0, 1.0],
        )
        .unwrap()
    }

    #[test]
    fn levels_average_training_pairs_only_and_the_control_uses_the_margins() {
        let f = frame();
        let ada = tau_levels(&f, MIXED, "ada-dpo", L::BETA_TRUE, false).unwrap();
        assert_eq!(ada, vec![(0.1, 0.2, 0.0, 1), (10.0, 1.5, 0.0, 1)], "the test pair's τ is left out");
        let control = tau_levels(&f, MIXED, "dpo", L::BETA_TRUE, true).unwrap();
        let want = formula_tau(&[1.0, 2.0]);
        assert_eq!(control[0], (0.1, 0.1, 0.0, 1));
        assert!((control[1].1 - (want[0] + want[1]) / 2.0).abs() < 1e-12 && control[1].3 == 2);
        assert!(tau_levels(&f, ONE_BETA, "dpo", L::BETA_TRUE, true).unwrap().is_empty(), "other condition");
    }
}
