//! Tables 1–2 of a sweep: the paper's two tuning criteria, written into the sweep's folder.

use std::path::Path;

use polars::prelude::*;

use super::table::{Align, Table, TableDoc, write_doc};
use crate::experiments::sweep::{SweepGrid, criteria, summarise};
use crate::store::{StoreError, file, write_derived};

/// Writes a sweep's Tables 1–2 into its folder (`table.md`, `table.html` and `table.parquet`):
/// per method and criterion the chosen setting, its return (the paper's and the robust ones)
/// and its accuracy ([`criteria`] of [`summarise`]). Returns the document.
pub fn write_sweep_table(dir: &Path, accuracy_fraction: f64) -> Result<TableDoc, StoreError> {
    let summary = summarise(dir, accuracy_fraction)?;
    let pol = |source| StoreError::Polars { path: dir.to_path_buf(), source };
    let rows = criteria(&summary).map_err(pol)?;
    let grid: SweepGrid = crate::store::read_json(&dir.join(file::GRID), "a sweep grid")?;
    let caption = format!(
        "{} — {} timesteps per run. Return (the paper's, which criterion 1 maximises): the maximum over evaluation times of the seed-mean curve. Final: each seed's mean of its last 5 evaluations; mean over seeds [95% Student-t interval] and IQM. Accuracy: reward-model test accuracy over the first {:.0}% of the budget.",
        grid.base.ppo.env.as_str(),
        grid.base.ppo.total_timesteps,
        100.0 * accuracy_fraction
    );
    use Align::{Left as L, Right as R};
    let mut table = Table::new(&[
        ("method", L),
        ("criterion", L),
        ("setting", L),
        ("seeds", R),
        ("return (paper)", R),
        ("final [95% CI]", R),
        ("final IQM", R),
        ("accuracy", R),
    ]);
    for r in &rows {
        let crit = if r.criterion == 1 { "1: best return" } else { "2: best accuracy" };
        table.row(vec![
            r.method.clone(),
            crit.to_string(),
            r.setting.clone(),
            r.seeds.to_string(),
            format!("{:.1}", r.ret),
            format!("{:.1} [{:.1}, {:.1}]", r.final_return, r.final_ci.lo, r.final_ci.hi),
            format!("{:.1}", r.final_iqm),
            format!("{:.2}%", 100.0 * r.accuracy),
        ]);
    }
    let doc = TableDoc::captioned(caption, table);
    write_doc(&doc, &dir.join(file::TABLE_MD))?;
    let mut df = df!(
        "method" => rows.iter().map(|r| r.method.clone()).collect::<Vec<_>>(),
        "criterion" => rows.iter().map(|r| r.criterion as u32).collect::<Vec<_>>(),
        "setting" => rows.iter().map(|r| r.setting.clone()).collect::<Vec<_>>(),
        "return" => rows.iter().map(|r| r.ret).collect::<Vec<_>>(),
        "final_return" => rows.iter().map(|r| r.final_return).collect::<Vec<_>>(),
        "final_ci_lo" => rows.iter().map(|r| r.final_ci.lo).collect::<Vec<_>>(),
        "final_ci_hi" => rows.iter().map(|r| r.final_ci.hi).collect::<Vec<_>>(),
        "final_iqm" => rows.iter().map(|r| r.final_iqm).collect::<Vec<_>>(),
        "accuracy" => rows.iter().map(|r| r.accuracy).collect::<Vec<_>>(),
        "seeds" => rows.iter().map(|r| r.seeds).collect::<Vec<_>>(),
    )
    .expect("equal lengths");
    write_derived(&mut df, &dir.join(file::TABLE_PARQUET), &crate::store::provenance("sweep table", &grid))?;
    Ok(doc)
}
