//! Figure 3's numbers: the paper's two selection criteria over the language sweeps, chosen on the
//! validation split and reported on the test split (frame, table and plot).

use polars::prelude::*;

use super::lang_runs::{Sweep, select_run};
use crate::dpo::DpoMethod;
use crate::stats::mean_se;
use crate::store::{num_column, num_columns};

/// The paper's two selection criteria (Figs. 2–3) over a sweep, chosen on the **validation**
/// split and reported on the **test** split: DPO over β, Ada-DPO over ρ0 (at the default β), in
/// the one-β condition. Each setting is scored by its mean over the seeds that every setting of
/// the family has (the sweep's seeds); the chosen setting's test numbers are means over those
/// seeds with their standard errors. Rows: `method, criterion, setting, seeds, val_score,
/// test_win_rate, test_win_rate_se, test_accuracy, test_accuracy_se`.
pub fn lang_criteria_frame(runs: &DataFrame) -> PolarsResult<DataFrame> {
    let seed = num_column(runs, "seed")?;
    let (beta, rho0) = (num_column(runs, "beta")?, num_column(runs, "rho0")?);
    let cols = num_columns(runs, &["val_win_rate", "val_accuracy", "test_win_rate", "test_accuracy"])?;
    let default_beta = crate::dpo::DpoConfig::default().beta;
    let (mut method_c, mut criterion_c, mut setting_c) =
        (Vec::<String>::new(), Vec::<String>::new(), Vec::<String>::new());
    let (mut seeds_c, mut score_c) = (Vec::<u32>::new(), Vec::<f64>::new());
    let mut test: [Vec<f64>; 4] = Default::default();
    for method in [DpoMethod::Dpo.as_str(), DpoMethod::AdaDpo.as_str()] {
        let dpo = method == DpoMethod::Dpo.as_str();
        let rows = select_run(runs, |m, b, _| m == method && (dpo || (b - default_beta).abs() < 1e-12))?;
        // Settings (β for DPO, ρ0 for Ada-DPO) and the seeds they share.
        let sweep = Sweep::new(&rows, if dpo { &beta } else { &rho0 }, &seed);
        if sweep.settings.len() < 2 || sweep.common.is_empty() {
            continue;
        }
        let common = &sweep.common;
        let at = |rs: &[usize], k: usize| sweep.values(rs, &seed, &cols[k]);
        for (criterion, k) in [("best win rate", 0), ("best accuracy", 1)] {
            let Some((x, rs)) = sweep.best(&seed, &cols[k]) else { continue };
            let label = if dpo { "β" } else { "ρ0" };
            method_c.push(method.to_string());
            criterion_c.push(criterion.to_string());
            setting_c.push(format!("{label} = {x}"));
            seeds_c.push(common.len() as u32);
            score_c.push(mean_se(&at(rs, k)).0);
            let (w, wse) = mean_se(&at(rs, 2));
            let (a, ase) = mean_se(&at(rs, 3));
            for (v, x) in test.iter_mut().zip([w, wse, a, ase]) {
                v.push(x);
            }
        }
    }
    let [w, wse, a, ase] = test;
    df!(
        "method" => method_c, "criterion" => criterion_c, "setting" => setting_c, "seeds" => seeds_c, "val_score" => score_c,
        "test_win_rate" => w, "test_win_rate_se" => wse, "test_accuracy" => a, "test_accuracy_se" => ase,
    )
}
