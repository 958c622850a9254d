//! The arms of the language study ([`crate::experiments::arm_of`]): Ada-DPO against
//! baselines tuned as the paper tunes them, against the losses made for noisy labels, across
//! learning rates, and where its upper bound τmax binds.
//!
//! Every comparison is Ada-DPO against one baseline, paired by seed (the same data, split and
//! SFT reference), on the test split, each side at its setting chosen on **validation** (the
//! best mean validation win rate over the seeds its settings share; [`Sweep`]). Per metric: both
//! means, the mean paired difference Ada-DPO − baseline, its 95% paired-t interval, the exact
//! sign-flip p over seeds, Holm over the family's rows and the verdict by the house rule
//! ([`crate::stats::Verdict`]; the paper's claim is that Ada-DPO does better). With the sweep's 5
//! seeds the smallest sign-flip p is 2/32 = 0.0625, so these rows can say "inconclusive" and
//! bound the difference by their intervals, but not decide.
//!
//! The families:
//! - **baselines** (one rationality): DPO over β ∈ {0.01, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5} (the
//!   paper's grid and the study's), IPO and SLiC-HF over the paper's {0.01, 0.1, 0.3, 0.5};
//!   Ada-DPO over its ρ0 sweep;
//! - **lr** (both conditions): DPO and Ada-DPO each over the learning rates {1e-4, 3e-4, 1e-3};
//! - **noise** (mixed labellers): DPO at the defaults, cDPO and robust DPO over ε ∈ {0.1, 0.2,
//!   0.3}; Ada-DPO over its ρ0 sweep;
//! - **taumax** (both conditions): DPO and Ada-DPO at β = 1, no tuning.
//!
//! [`lang_tau_max_frame`] gives the shares of training τ at τ0 and at τmax, at β = 0.1 and 1.

use std::collections::BTreeMap;

use polars::prelude::*;

use super::lang_runs::{MIXED, ONE_BETA, Sweep};
use crate::stats::{Claim, LEVEL, Verdict, holm, mean, mean_se, paired_means, t_interval};
use crate::store::{num_column, num_columns, str_column};

/// The compared metrics (columns of the runs frame) and their labels.
pub const ARM_METRICS: [(&str, &str); 2] =
    [("test_win_rate", "win rate vs SFT"), ("test_gold_accuracy", "accuracy (gold)")];

/// One side of a comparison: its label, the rows it may choose among, and the column its
/// settings differ in (`None`: one setting).
struct Side {
    label: String,
    rows: Vec<usize>,
    key: Option<&'static str>,
}

/// The columns a side is selected on.
struct Cols {
    run_arm: Vec<String>,
    condition: Vec<String>,
    method: Vec<String>,
    seed: Vec<f64>,
    beta: Vec<f64>,
    rho0: Vec<f64>,
    lr: Vec<f64>,
    eps: Vec<f64>,
}

impl Cols {
    fn of(runs: &DataFrame) -> PolarsResult<Self> {
        Ok(Cols {
            run_arm: str_column(runs, "arm")?,
            condition: str_column(runs, "condition")?,
            method: str_column(runs, "method")?,
            seed: num_column(runs, "seed")?,
            beta: num_column(runs, "beta")?,
            rho0: num_column(runs, "rho0")?,
            lr: num_column(runs, "lr")?,
            eps: num_column(runs, "label_smoothing")?,
        })
    }

    fn key(&self, k: &str) -> &[f64] {
        match k {
            "beta" => &self.beta,
            "rho0" => &self.rho0,
            "lr" => &self.lr,
            _ => &self.eps,
        }
    }

    /// Rows of `method` in `condition` from `arms` passing `keep`.
    fn rows(
        &self,
        arms: &[&str],
        condition: &str,
        method: &str,
        keep: impl Fn(&Self, usize) -> bool,
    ) -> Vec<usize> {
        (0..self.seed.len())
            .filter(|&i| {
                arms.contains(&self.run_arm[i].as_str())
                    && self.condition[i] == condition
                    && self.method[i] == method
                    && keep(self, i)
            })
            .collect()
    }

    /// Whether row `i` is at the defaults but for the named columns.
    fn default_but(&self, i: usize, free: &[&str]) -> bool {
        let d = crate::dpo::DpoConfig::default();
        let lr = crate::lang::PrefConfig::default().lr;
        let at = |k: &str, v: f64, want: f64| free.contains(&k) || (v - want).abs() < 1e-12;
        at("beta", self.beta[i], d.beta)
            && at("rho0", self.rho0[i], d.adaptive.rho0)
            && at("lr", self.lr[i], lr)
            && at("label_smoothing", self.eps[i], d.label_smoothing)
    }
}

/// A side's chosen setting (label) and its rows by seed.
fn chosen(c: &Cols, side: &Side, val: &[f64]) -> (String, BTreeMap<u64, usize>) {
    let Some(key) = side.key else {
        return ("defaults".into(), side.rows.iter().map(|&i| (c.seed[i] as u64, i)).collect());
    };
    let sweep = Sweep::new(&side.rows, c.key(key), &c.seed);
    let Some((x, rs)) = sweep.best(&c.seed, val) else { return (String::new(), BTreeMap::new()) };
    let name = match key {
        "beta" => "β",
        "rho0" => "ρ0",
        "lr" => "lr",
        _ => "ε",
    };
    (format!("{name} = {x}"), rs.iter().map(|&i| (c.seed[i] as u64, i)).collect())
}

/// The comparisons of every family: `(family, condition, baseline side, Ada-DPO side)`.
fn plan(c: &Cols) -> Vec<(&'static str, &'static str, Side, Side)> {
    use crate::dpo::DpoMethod::{AdaDpo, Dpo, Ipo, Robust, Slic};
    let side =
        |label: &str, rows: Vec<usize>, key: Option<&'static str>| Side { label: label.into(), rows, key };
    let ada_rho0 = |cond: &str| {
        side(
            "Ada-DPO",
            c.rows(&["main"], cond, AdaDpo.as_str(), |c, i| c.default_but(i, &["rho0"])),
            Some("rho0"),
        )
    };
    let mut v = vec![];
    for m in [Dpo, Ipo, Slic] {
        let rows = c.rows(&["main", "baselines"], ONE_BETA, m.as_str(), |c, i| c.default_but(i, &["beta"]));
        let label = match m {
            Dpo => "DPO",
            Ipo => "IPO",
            _ => "SLiC-HF",
        };
        v.push(("baselines", ONE_BETA, side(label, rows, Some("beta")), ada_rho0(ONE_BETA)));
    }
    for cond in [ONE_BETA, MIXED] {
        let lr_side = |m: crate::dpo::DpoMethod, label: &str| {
            side(
                label,
                c.rows(&["main", "lr"], cond, m.as_str(), |c, i| c.default_but(i, &["lr"])),
                Some("lr"),
            )
        };
        v.push(("lr", cond, lr_side(Dpo, "DPO"), lr_side(AdaDpo, "Ada-DPO")));
    }
    let dpo_default = side("DPO", c.rows(&["main"], MIXED, Dpo.as_str(), |c, i| c.default_but(i, &[])), None);
    v.push(("noise", MIXED, dpo_default, ada_rho0(MIXED)));
    for (label, m) in [("cDPO", Dpo), ("robust DPO", Robust)] {
        let rows = c.rows(&["noise"], MIXED, m.as_str(), |c, i| c.default_but(i, &["label_smoothing"]));
        v.push(("noise", MIXED, side(label, rows, Some("label_smoothing")), ada_rho0(MIXED)));
    }
    for cond in [ONE_BETA, MIXED] {
        let at_one = |m: crate::dpo::DpoMethod, label: &str| {
            let rows = c.rows(&["taumax"], cond, m.as_str(), |c, i| {
                c.default_but(i, &["beta"]) && (c.beta[i] - crate::experiments::TAU_MAX_BETA).abs() < 1e-12
            });
            side(label, rows, None)
        };
        v.push(("taumax", cond, at_one(Dpo, "DPO (β = 1)"), at_one(AdaDpo, "Ada-DPO (β = 1)")));
    }
    v
}

/// One row per (family, condition, baseline, metric) with at least two paired seeds:
/// `family, condition, baseline, baseline_setting, ada_setting, metric, verdict, seeds,
/// baseline_mean, ada, diff, ci_lo, ci_hi, perm_p, holm_p` (Holm within the family).
pub fn lang_arms_frame(runs: &DataFrame) -> PolarsResult<DataFrame> {
    let c = Cols::of(runs)?;
    let val = num_column(runs, "val_win_rate")?;
    let keys: Vec<&str> = ARM_METRICS.iter().map(|m| m.0).collect();
    let v = num_columns(runs, &keys)?;
    let mut text: [Vec<String>; 7] = Default::default();
    let mut seeds = vec![];
    let mut nums: [Vec<f64>; 6] = Default::default();
    let mut families = vec![];
    for (family, cond, base, ada) in plan(&c) {
        let (bs, b) = chosen(&c, &base, &val);
        let (a_s, a) = chosen(&c, &ada, &val);
        let paired: Vec<(usize, usize)> = b.iter().filter_map(|(s, &i)| a.get(s).map(|&j| (i, j))).collect();
        if paired.len() < 2 {
            continue;
        }
        for (k, (_, label)) in ARM_METRICS.iter().enumerate() {
            let (ada_v, base_v): (Vec<f64>, Vec<f64>) =
                paired.iter().map(|&(i, j)| (v[k][j], v[k][i])).unzip();
            let diffs: Vec<f64> = ada_v.iter().zip(&base_v).map(|(x, y)| x - y).collect();
            let m = mean_se(&diffs).0;
            let ci = t_interval(&diffs, LEVEL);
            let perm = paired_means(&ada_v, &base_v, 0x34_A2).p();
            let verdict = Verdict::of(m, perm, ci, Claim::direction(true)).as_str().to_string();
            for (col, s) in text.iter_mut().zip([family, cond, &base.label, &bs, &a_s, label, &verdict]) {
                col.push(s.to_string());
            }
            seeds.push(paired.len() as u32);
            for (col, x) in nums.iter_mut().zip([mean(&base_v), mean(&ada_v), m, ci.lo, ci.hi, perm]) {
                col.push(x);
            }
            families.push(family);
        }
    }
    let [f, cond, base, bs, a_s, metric, verdict] = text;
    let [bm, am, diff, lo, hi, perm] = nums;
    let mut holm_p = vec![f64::NAN; perm.len()];
    for family in crate::experiments::ARMS {
        let idx: Vec<usize> = (0..perm.len()).filter(|&i| families[i] == family).collect();
        let adjusted = holm(&idx.iter().map(|&i| perm[i]).collect::<Vec<_>>());
        for (&i, p) in idx.iter().zip(adjusted) {
            holm_p[i] = p;
        }
    }
    df!(
        "family" => f, "condition" => cond, "baseline" => base, "baseline_setting" => bs, "ada_setting" => a_s,
        "metric" => metric, "verdict" => verdict, "seeds" => seeds, "baseline_mean" => bm, "ada" => am,
        "diff" => diff, "ci_lo" => lo, "ci_hi" => hi, "perm_p" => perm, "holm_p" => holm_p,
    )
}

/// Where τ sits in Ada-DPO's training pairs at the default β and at β = 1 (the taumax arm), per
/// condition: `condition, beta, runs, pairs, at_tau0, at_tau_max, median, max` (shares of the
/// pairs whose final training τ is at τ0 or at τmax, within 1e-6 relative). The paper's
/// summarisation runs have about 40% of τ at τmax (Figure 5).
pub fn lang_tau_max_frame(pairs: &DataFrame) -> PolarsResult<DataFrame> {
    let d = crate::dpo::DpoConfig::default();
    let (tau0, tau_max) = (d.adaptive.tau0, d.adaptive.tau_max);
    let (arm, cond, method, split) = (
        str_column(pairs, "arm")?,
        str_column(pairs, "condition")?,
        str_column(pairs, "method")?,
        str_column(pairs, "split")?,
    );
    let (beta, rho0, lr, eps, tau, run) = (
        num_column(pairs, "beta")?,
        num_column(pairs, "rho0")?,
        num_column(pairs, "lr")?,
        num_column(pairs, "label_smoothing")?,
        num_column(pairs, "tau")?,
        str_column(pairs, "run")?,
    );
    let lr_default = crate::lang::PrefConfig::default().lr;
    let mut out: (Vec<String>, Vec<f64>, Vec<u32>, Vec<u32>, [Vec<f64>; 4]) = Default::default();
    for condition in [ONE_BETA, MIXED] {
        for (b, which) in [(d.beta, "main"), (crate::experiments::TAU_MAX_BETA, "taumax")] {
            let rows: Vec<usize> = (0..tau.len())
                .filter(|&i| {
                    arm[i] == which
                        && cond[i] == condition
                        && method[i] == crate::dpo::DpoMethod::AdaDpo.as_str()
                        && split[i] == "train"
                        && (beta[i] - b).abs() < 1e-12
                        && (rho0[i] - d.adaptive.rho0).abs() < 1e-12
                        && (lr[i] - lr_default).abs() < 1e-12
                        && eps[i] == 0.0
                        && !tau[i].is_nan()
                })
                .collect();
            if rows.is_empty() {
                continue;
            }
            let mut t: Vec<f64> = rows.iter().map(|&i| tau[i]).collect();
            t.sort_by(f64::total_cmp);
            let n = t.len() as f64;
            let share = |f: &dyn Fn(f64) -> bool| t.iter().filter(|x| f(**x)).count() as f64 / n;
            let names: std::collections::BTreeSet<&str> = rows.iter().map(|&i| run[i].as_str()).collect();
            out.0.push(condition.to_string());
            out.1.push(b);
            out.2.push(names.len() as u32);
            out.3.push(t.len() as u32);
            for (col, x) in out.4.iter_mut().zip([
                share(&|x| x <= tau0 * (1.0 + 1e-6)),
                share(&|x| x >= tau_max * (1.0 - 1e-6)),
                t[t.len() / 2],
                t[t.len() - 1],
            ]) {
                col.push(x);
            }
        }
    }
    let [at0, atmax, med, max] = out.4;
    df!(
        "condition" => out.0, "beta" => out.1, "runs" => out.2, "pairs" => out.3,
        "at_tau0" => at0, "at_tau_max" => atmax, "median" => med, "max" => max,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each side takes its best validation setting from the arms it may use, the difference is
    /// Ada-DPO − baseline by seed, and runs of other arms or settings stay out.
    #[test]
    fn each_side_is_chosen_on_validation_within_its_grid_and_paired_by_seed() {
        let n = 12;
        let runs = df!(
            "arm" => ["main", "main", "main", "baselines", "baselines", "baselines", "main", "main", "main", "lr", "lr", "lr"],
            "condition" => vec!["one-beta"; n],
            "method" => ["ipo", "ipo", "ipo", "ipo", "ipo", "ipo", "ada-dpo", "ada-dpo", "ada-dpo", "ipo", "ipo", "ipo"],
            "seed" => [0.0, 1.0, 2.0, 0.0, 1.0, 2.0, 0.0, 1.0, 2.0, 0.0, 1.0, 2.0],
            "beta" => [0.1, 0.1, 0.1, 0.3, 0.3, 0.3, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1],
            "rho0" => vec![0.1; n],
            "lr" => [3e-4, 3e-4, 3e-4, 3e-4, 3e-4, 3e-4, 3e-4, 3e-4, 3e-4, 1e-3, 1e-3, 1e-3],
            "label_smoothing" => vec![0.0; n],
            // β = 0.3 wins on validation; the lr arm's IPO would win too but is not IPO's grid.
            "val_win_rate" => [0.4, 0.4, 0.4, 0.5, 0.5, 0.5, 0.45, 0.45, 0.45, 0.9, 0.9, 0.9],
            "test_win_rate" => [0.40, 0.41, 0.42, 0.50, 0.52, 0.51, 0.55, 0.50, 0.60, 0.0, 0.0, 0.0],
            "test_gold_accuracy" => vec![0.7; n],
        )
        .unwrap();
        let f = lang_arms_frame(&runs).unwrap();
        assert_eq!(f.height(), 2, "one baseline (IPO) with Ada-DPO, two metrics");
        assert_eq!(str_column(&f, "baseline_setting").unwrap()[0], "β = 0.3");
        assert_eq!(str_column(&f, "ada_setting").unwrap()[0], "ρ0 = 0.1");
        let diff = num_column(&f, "diff").unwrap()[0];
        assert!((diff - ((0.55 - 0.50) + (0.50 - 0.52) + (0.60 - 0.51)) / 3.0).abs() < 1e-12, "{diff}");
        assert_eq!(num_column(&f, "seeds").unwrap()[0], 3.0);
        // 3 seeds: the smallest sign-flip p is 2/8: never decided.
        assert_eq!(str_column(&f, "verdict").unwrap()[0], "inconclusive");
    }

    /// The shares at the bounds count the training pairs of Ada-DPO's runs at each β.
    #[test]
    fn tau_shares_count_the_training_pairs_at_each_bound() {
        let n = 6;
        let pairs = df!(
            "run" => ["a", "a", "a", "b", "b", "b"],
            "arm" => ["main", "main", "main", "taumax", "taumax", "taumax"],
            "condition" => vec!["one-beta"; n],
            "method" => vec!["ada-dpo"; n],
            "split" => ["train", "train", "val", "train", "train", "train"],
            "beta" => [0.1, 0.1, 0.1, 1.0, 1.0, 1.0],
            "rho0" => vec![0.1; n],
            "lr" => vec![3e-4; n],
            "label_smoothing" => vec![0.0; n],
            "tau" => [0.1, 0.3, 5.0, 5.0, 5.0, 0.1],
        )
        .unwrap();
        let f = lang_tau_max_frame(&pairs).unwrap();
        assert_eq!(num_column(&f, "beta").unwrap(), vec![0.1, 1.0]);
        assert_eq!(num_column(&f, "pairs").unwrap(), vec![2.0, 3.0], "held-out pairs left out");
        assert_eq!(num_column(&f, "at_tau0").unwrap(), vec![0.5, 1.0 / 3.0]);
        assert_eq!(num_column(&f, "at_tau_max").unwrap(), vec![0.0, 2.0 / 3.0]);
        assert_eq!(num_column(&f, "max").unwrap(), vec![0.3, 5.0]);
    }
}
