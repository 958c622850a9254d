//! The language study's verdicts: Ada-DPO against DPO paired by seed (the same data, split and
//! SFT reference), on the test split, in each data condition, at the defaults and after each
//! loss's own sweep is chosen on validation (DPO over β, Ada-DPO over ρ0, by the mean validation
//! win rate over the sweep's seeds). Per metric: both means, the mean paired difference
//! Ada-DPO − DPO with its standard error and its 95% paired Student-t interval, the two-sided p
//! of the exact paired sign-flip test over seeds (all `2^n` swaps: [`crate::stats::paired_means`]),
//! its Holm adjustment over the table's family (every row), and the paired t-test's p beside it.
//!
//! Verdict ([`crate::stats::Verdict`], the paper's claim being that Ada-DPO does better):
//! reproduced / reversed where the sign-flip p < 0.05 with the difference above / below 0, else
//! inconclusive; KL has no claimed direction and no verdict. With 5 seeds the smallest sign-flip p
//! is 2/32 = 0.0625: the comparisons chosen on validation (5 seeds) cannot decide anything.

use std::collections::BTreeMap;

use polars::prelude::*;

use super::lang_runs::{MIXED, ONE_BETA, Sweep, select_in};
use crate::dpo::DpoMethod;
use crate::stats::{
    Claim, LEVEL, Verdict, holm, mean, mean_se, paired_means, student_t_two_sided, t_interval,
};
use crate::store::{num_column, num_columns};

/// The compared metrics (columns of the runs frame) and their labels.
pub const PAIRED_METRICS: [(&str, &str); 5] = [
    ("test_accuracy", "accuracy (labels)"),
    ("test_gold_accuracy", "accuracy (gold)"),
    ("test_win_rate", "win rate vs SFT"),
    ("test_gold_diff", "gold diff vs SFT"),
    ("test_kl", "KL(π‖πref)"),
];

/// Rows of `method` in `condition` at the setting `key` (β for DPO, ρ0 for Ada-DPO at the
/// default β) chosen by the best mean validation win rate over the seeds every setting has, or
/// at the defaults when `tuned` is false; by seed.
fn runs_by_seed(
    runs: &DataFrame,
    condition: &str,
    method: &str,
    tuned: bool,
) -> PolarsResult<(String, BTreeMap<u64, usize>)> {
    let dpo = method == DpoMethod::Dpo.as_str();
    let default_beta = crate::dpo::DpoConfig::default().beta;
    let rows = select_in(runs, condition, |m, b, r| {
        m == method && (dpo || (b - default_beta).abs() < 1e-12) && (tuned || super::is_default(m, b, r))
    })?;
    let (seed, beta, rho0) =
        (num_column(runs, "seed")?, num_column(runs, "beta")?, num_column(runs, "rho0")?);
    let val = num_column(runs, "val_win_rate")?;
    let sweep = Sweep::new(&rows, if dpo { &beta } else { &rho0 }, &seed);
    let Some((x, rs)) = sweep.best(&seed, &val) else {
        return Ok((String::new(), BTreeMap::new()));
    };
    let label = if dpo { format!("β = {x}") } else { format!("ρ0 = {x}") };
    Ok((label, rs.iter().map(|&i| (seed[i] as u64, i)).collect()))
}

/// One row per (condition, selection, metric): `condition, selection, metric, verdict, seeds,
/// dpo_setting, ada_setting, dpo, ada, diff, diff_se, ci_lo, ci_hi` (paired t interval),
/// `perm_p` (exact sign flip), `holm_p` (over every row) and `p` (paired t).
pub fn lang_paired_frame(runs: &DataFrame) -> PolarsResult<DataFrame> {
    let keys: Vec<&str> = PAIRED_METRICS.iter().map(|m| m.0).collect();
    let v = num_columns(runs, &keys)?;
    let mut text: [Vec<String>; 5] = Default::default();
    let mut seeds = vec![];
    let mut nums: [Vec<f64>; 8] = Default::default();
    let mut verdicts = vec![];
    for condition in [ONE_BETA, MIXED] {
        for (selection, tuned) in [("defaults", false), ("chosen on validation (win rate)", true)] {
            let (ds, d) = runs_by_seed(runs, condition, DpoMethod::Dpo.as_str(), tuned)?;
            let (a_s, a) = runs_by_seed(runs, condition, DpoMethod::AdaDpo.as_str(), tuned)?;
            let paired: Vec<(usize, usize)> =
                d.iter().filter_map(|(s, &i)| a.get(s).map(|&j| (i, j))).collect();
            if paired.len() < 2 {
                continue;
            }
            for (k, (_, label)) in PAIRED_METRICS.iter().enumerate() {
                let diffs: Vec<f64> = paired.iter().map(|&(i, j)| v[k][j] - v[k][i]).collect();
                let (m, se) = mean_se(&diffs);
                let ci = t_interval(&diffs, LEVEL);
                let (ada, dpo): (Vec<f64>, Vec<f64>) =
                    paired.iter().map(|&(i, j)| (v[k][j], v[k][i])).unzip();
                let perm = paired_means(&ada, &dpo, 0x1A_6D).p();
                let claimed = !PAIRED_METRICS[k].0.ends_with("kl");
                verdicts.push(if claimed {
                    Verdict::of(m, perm, ci, Claim::direction(true)).as_str().to_string()
                } else {
                    String::new()
                });
                let p =
                    if se > 0.0 { student_t_two_sided(m / se, diffs.len() as f64 - 1.0) } else { f64::NAN };
                for (col, s) in text.iter_mut().zip([condition, selection, label, &ds, &a_s]) {
                    col.push(s.to_string());
                }
                seeds.push(paired.len() as u32);
                let means = |idx: usize| {
                    mean(&paired.iter().map(|p| v[k][if idx == 0 { p.0 } else { p.1 }]).collect::<Vec<_>>())
                };
                for (col, x) in nums.iter_mut().zip([means(0), means(1), m, se, ci.lo, ci.hi, perm, p]) {
                    col.push(x);
                }
            }
        }
    }
    let [c, s, m, ds, a_s] = text;
    let [d, a, diff, se, lo, hi, perm, p] = nums;
    let adjusted = holm(&perm);
    df!(
        "condition" => c, "selection" => s, "metric" => m, "verdict" => verdicts, "seeds" => seeds,
        "dpo_setting" => ds, "ada_setting" => a_s, "dpo" => d, "ada" => a, "diff" => diff, "diff_se" => se,
        "ci_lo" => lo, "ci_hi" => hi, "perm_p" => perm, "holm_p" => adjusted, "p" => p,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::store::str_column;

    /// Pairs are matched by seed, the difference is Ada-DPO − DPO, and the chosen settings are
    /// those with the best mean validation win rate.
    #[test]
    fn differences_are_paired_by_seed_and_settings_chosen_on_validation() {
        let runs = df!(
            "condition" => [ONE_BETA; 6],
            "method" => ["dpo", "dpo", "dpo", "ada-dpo", "ada-dpo", "ada-dpo"],
            "seed" => [0u64, 1, 0, 1, 0, 0],
            "beta" => [0.1, 0.1, 0.2, 0.1, 0.1, 0.1],
            "rho0" => [0.1, 0.1, 0.1, 0.1, 0.1, 0.4],
            "val_win_rate" => [0.5, 0.5, 0.9, 0.5, 0.5, 0.9],
            "test_accuracy" => [0.60, 0.70, 0.0, 0.75, 0.62, 0.0],
            "test_gold_accuracy" => [0.5; 6],
            "test_win_rate" => [0.5; 6],
            "test_gold_diff" => [0.0; 6],
            "test_kl" => [1.0; 6],
        )
        .unwrap();
        let f = lang_paired_frame(&runs).unwrap();
        let sel = str_column(&f, "selection").unwrap();
        assert!(sel.iter().all(|s| s == "defaults"), "the tuned comparison needs two seeds per side: {f}");
        let diff = num_column(&f, "diff").unwrap();
        // Seed 0: 0.62 − 0.60, seed 1: 0.75 − 0.70.
        assert!((diff[0] - 0.035).abs() < 1e-12, "{diff:?}");
        let (lo, hi) = (num_column(&f, "ci_lo").unwrap()[0], num_column(&f, "ci_hi").unwrap()[0]);
        // The paired t interval: 0.035 ± t_{0.975, 1} · 0.015 (t = 12.706204736174698, scipy).
        assert!((lo - (0.035 - 12.706_204_736_174_698 * 0.015)).abs() < 1e-9, "{lo}");
        assert!((hi - (0.035 + 12.706_204_736_174_698 * 0.015)).abs() < 1e-9, "{hi}");
        // Two pairs: 4 sign patterns, and only the two extremes reach |0.035|: p = 1/2, and no
        // verdict is possible.
        assert!((num_column(&f, "perm_p").unwrap()[0] - 0.5).abs() < 1e-12);
        assert_eq!(str_column(&f, "verdict").unwrap()[0], "inconclusive");
        assert_eq!(str_column(&f, "verdict").unwrap()[4], "", "KL has no claimed direction");
        let (label, rows) = runs_by_seed(&runs, ONE_BETA, "dpo", true).unwrap();
        assert_eq!((label.as_str(), rows.len()), ("β = 0.2", 1));
    }
}
