//! The reward–KL frontier (Rafailov et al., 2023, Fig. 2): how much gold reward a policy gains
//! over the SFT model for how far it moved from the reference, `KL(π‖πref)` estimated on its
//! own samples. One point per setting of the sweeps (DPO over β, Ada-DPO over ρ0 at the default
//! β), the mean over its seeds of the final test evaluation, with ± 1 s.e. in both directions,
//! in each data condition. A loss whose points sit higher at the same KL uses its budget better.

use std::collections::BTreeMap;

use polars::prelude::*;

use crate::dpo::DpoMethod;
use crate::stats::mean_se;
use crate::store::{num_columns, str_column};

/// One row per (condition, method, setting) of the main runs' sweeps: `condition, method, setting, beta,
/// rho0, seeds, kl, kl_se, gold_diff, gold_diff_se, win_rate, win_rate_se` (means over seeds of
/// the final test evaluation and their standard errors).
pub fn lang_frontier_frame(runs: &DataFrame) -> PolarsResult<DataFrame> {
    let (cond, method) = (str_column(runs, "condition")?, str_column(runs, "method")?);
    let v = num_columns(runs, &["beta", "rho0", "test_kl", "test_gold_diff", "test_win_rate"])?;
    let default_beta = crate::dpo::DpoConfig::default().beta;
    let mut groups: BTreeMap<(String, String, u64, u64), Vec<usize>> = BTreeMap::new();
    let main = super::lang_runs::select_arm(runs, "main", super::ONE_BETA, |_, _, _| true)?
        .into_iter()
        .chain(super::lang_runs::select_arm(runs, "main", super::MIXED, |_, _, _| true)?)
        .collect::<std::collections::BTreeSet<usize>>();
    for i in (0..runs.height()).filter(|i| main.contains(i)) {
        let dpo = method[i] == DpoMethod::Dpo.as_str();
        let ada = method[i] == DpoMethod::AdaDpo.as_str() && (v[0][i] - default_beta).abs() < 1e-12;
        if dpo || ada {
            let rho = if dpo { 0.0 } else { v[1][i] };
            groups
                .entry((cond[i].clone(), method[i].clone(), v[0][i].to_bits(), rho.to_bits()))
                .or_default()
                .push(i);
        }
    }
    let (mut cond_c, mut method_c, mut setting_c) =
        (Vec::<String>::new(), Vec::<String>::new(), Vec::<String>::new());
    let (mut beta_c, mut rho_c, mut seeds_c) = (Vec::<f64>::new(), Vec::<f64>::new(), Vec::<u32>::new());
    let mut stats: [Vec<f64>; 6] = Default::default();
    for ((c, m, b, r), rows) in groups {
        let (b, r) = (f64::from_bits(b), f64::from_bits(r));
        let dpo = m == DpoMethod::Dpo.as_str();
        cond_c.push(c);
        setting_c.push(if dpo { format!("β = {b}") } else { format!("ρ0 = {r}") });
        method_c.push(m);
        beta_c.push(b);
        rho_c.push(if dpo { f64::NAN } else { r });
        seeds_c.push(rows.len() as u32);
        for (k, col) in [2, 3, 4].into_iter().enumerate() {
            let (mean, se) = mean_se(&rows.iter().map(|&i| v[col][i]).collect::<Vec<_>>());
            stats[2 * k].push(mean);
            stats[2 * k + 1].push(se);
        }
    }
    let [kl, kl_se, g, g_se, w, w_se] = stats;
    df!(
        "condition" => cond_c, "method" => method_c, "setting" => setting_c, "beta" => beta_c, "rho0" => rho_c,
        "seeds" => seeds_c, "kl" => kl, "kl_se" => kl_se, "gold_diff" => g, "gold_diff_se" => g_se,
        "win_rate" => w, "win_rate_se" => w_se,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{MIXED, ONE_BETA};

    #[test]
    fn settings_are_grouped_over_seeds_and_off_default_beta_ada_runs_left_out() {
        let runs = df!(
            "condition" => [ONE_BETA, ONE_BETA, ONE_BETA, MIXED, ONE_BETA],
            "method" => ["dpo", "dpo", "ada-dpo", "dpo", "ada-dpo"],
            "beta" => [0.1, 0.1, 0.1, 0.1, 0.2],
            "rho0" => [0.1, 0.1, 0.4, 0.1, 0.1],
            "test_kl" => [1.0, 3.0, 2.0, 5.0, 9.0],
            "test_gold_diff" => [0.1, 0.3, 0.2, 0.5, 0.9],
            "test_win_rate" => [0.5, 0.7, 0.6, 0.8, 0.9],
        )
        .unwrap();
        let f = lang_frontier_frame(&runs).unwrap();
        assert_eq!(f.height(), 3, "{f}");
        let kl = crate::store::num_column(&f, "kl").unwrap();
        let seeds = crate::store::num_column(&f, "seeds").unwrap();
        let setting = str_column(&f, "setting").unwrap();
        let i = (0..3).find(|&i| setting[i] == "β = 0.1" && seeds[i] == 2.0).unwrap();
        assert_eq!(kl[i], 2.0);
        let se = crate::store::num_column(&f, "kl_se").unwrap()[i];
        assert!((se - 1.0).abs() < 1e-12, "sd √2 over √2 seeds: {se}");
        assert!(setting.iter().any(|s| s == "ρ0 = 0.4"));
    }
}
