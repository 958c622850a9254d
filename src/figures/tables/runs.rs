//! The runs table of an RLHF set ([`crate::analysis::runs_table_frame`]) as a table.

use polars::prelude::*;

use crate::analysis::runs_table::runs_numeric;
use crate::analysis::runs_table_frame;
use crate::figures::style::method_label;
use crate::figures::table::{Align, Table};
use crate::store::{num_column, num_columns, str_column};

/// [`runs_table_frame`] as a markdown table.
pub fn runs_table(curves: &DataFrame, stages: &DataFrame, set: &str) -> PolarsResult<String> {
    runs_table_markdown(&runs_table_frame(curves, stages, set)?)
}

/// [`runs_table_table`] as markdown.
pub fn runs_table_markdown(f: &DataFrame) -> PolarsResult<String> {
    Ok(runs_table_table(f)?.markdown() + "\n")
}

/// A [`runs_table_frame`] as a [`Table`] (both kinds of statistics; see
/// [`crate::stats::CAPTION`]).
pub fn runs_table_table(f: &DataFrame) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let stats = crate::stats::summary_header("Pref");
    let mut columns: Vec<(&str, Align)> =
        vec![("task", L), ("method", L), ("loop", L), ("ρ0", R), ("seeds", R)];
    columns.extend(stats.iter().map(|h| (h.as_str(), R)));
    columns.extend([("test accuracy", R), ("τ mean (last)", R), ("at τmax (last)", R)]);
    let mut out = Table::new(&columns);
    let (env, method, lp) = (str_column(f, "env")?, str_column(f, "method")?, str_column(f, "loop")?);
    let (seeds, rho) = (num_column(f, "seeds")?, num_column(f, "rho0")?);
    let names = runs_numeric();
    let c: Vec<Vec<f64>> = num_columns(f, &names)?;
    let col = |name: &str| names.iter().position(|n| *n == name).expect("a runs-table column");
    for i in 0..f.height() {
        let get = |name: &str| c[col(name)][i];
        let summary = crate::stats::Summary {
            seeds: seeds[i] as usize,
            paper: (!get("paper_return").is_nan()).then(|| crate::stats::PaperReturn {
                best: get("paper_return"),
                at: get("paper_return_at"),
                std: get("paper_return_std"),
            }),
            final_mean: get("final_return"),
            final_ci: crate::stats::Interval { lo: get("final_ci_lo"), hi: get("final_ci_hi") },
            final_iqm: get("final_iqm"),
            versus: (!get("poi_vs_pref").is_nan()).then(|| crate::stats::Versus {
                poi: get("poi_vs_pref"),
                poi_ci: crate::stats::Interval { lo: get("poi_ci_lo"), hi: get("poi_ci_hi") },
                welch: crate::stats::Welch { t: get("welch_t"), df: f64::NAN, p: get("welch_p") },
            }),
        };
        let (tau, at_max) = (get("last_tau_mean"), get("last_tau_at_max"));
        let mut row = vec![
            env[i].clone(),
            method_label(&method[i]).to_string(),
            lp[i].clone(),
            if rho[i].is_nan() { "–".into() } else { format!("{}", rho[i]) },
            format!("{}", seeds[i]),
        ];
        row.extend(crate::stats::summary_cells(&summary));
        row.extend([
            format!("{:.2}%", 100.0 * get("test_accuracy")),
            if tau.is_nan() { "–".into() } else { format!("{tau:.3}") },
            if at_max.is_nan() { "–".into() } else { format!("{:.1}%", 100.0 * at_max) },
        ]);
        out.row(row);
    }
    Ok(out)
}
