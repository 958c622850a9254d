//! What the report reads beyond the paper tables: Figure 8's ρ0 comparisons from the study's
//! frames, the beyond-paper sets' signal rows, the authors' peer tables.

use super::*;

/// Figure 8's comparison on Ant: Ada-Pref's final return at ρ0 = 0.1 (the `seg1` runs) against
/// ρ0 = 0.3 and 0.5 (the `rho0` runs), the paper finding smaller ρ0 better.
pub(super) struct Rho0 {
    pub(super) rho0: f64,
    pub(super) seeds: usize,
    pub(super) mean: f64,
    pub(super) base_seeds: usize,
    pub(super) base_mean: f64,
    pub(super) c: crate::stats::Comparison,
}

pub(super) fn rho0_comparisons(paper: &Path) -> Result<Vec<Rho0>, FigureError> {
    use crate::analysis::{RlhfFrames, select, summarise_curves};
    use polars::prelude::*;
    let curves = RlhfFrames::read_or_build(paper)?.curves;
    if curves.height() == 0 {
        return Ok(vec![]);
    }
    let ada = select(&curves, "", "ant", "ada-pref")?;
    // Each seed's final return, per ρ0 and set (a set's runs of one ρ0 summarised on their own:
    // `rho0` holds several ρ0 under the same seeds).
    let finals = |set: &str, rho: f64| -> Result<Vec<f64>, FigureError> {
        let group = ada.filter(&ada.column("rho0")?.f64()?.equal(rho))?;
        Ok(summarise_curves(&group, set, "ant", "ada-pref")?
            .map(|s| {
                s.curves.iter().map(|c| crate::stats::final_return(c, crate::stats::FINAL_EVALS)).collect()
            })
            .unwrap_or_default())
    };
    let mut rhos = crate::store::num_column(&select(&ada, "rho0", "", "")?, "rho0")?;
    rhos.sort_by(f64::total_cmp);
    rhos.dedup();
    let base = finals("seg1", 0.1)?;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let mut out = vec![];
    for rho in rhos.into_iter().filter(|_| !base.is_empty()) {
        let y = finals("rho0", rho)?;
        out.push(Rho0 {
            rho0: rho,
            seeds: y.len(),
            mean: mean(&y),
            base_seeds: base.len(),
            base_mean: mean(&base),
            c: crate::stats::compare_means(&base, &y, Claim::direction(true), false, 0),
        });
    }
    Ok(out)
}

/// A study beyond the paper: Ada-Pref − Pref final return from its signal table.
pub(super) struct Beyond {
    pub(super) set: &'static str,
    pub(super) what: &'static str,
    pub(super) frame: Frame,
    pub(super) runs: Frame,
}

pub(super) const BEYOND: [(&str, &str); 5] = [
    ("remedy", "Hopper with r̂ shifted so that live steps are non-negative (the loop study's remedy)"),
    ("noisy", "HalfCheetah with a noisy teacher (B-Pref: rationality β 1, mistake rate 0.1)"),
    ("noisy-rho0", "the noisy teacher with Ada-Pref at ρ0 0.1, where its τ can leave τ0"),
    ("standardize", "HalfCheetah with r̂ standardised per rollout, both losses (a diagnostic of Table 1)"),
    (
        "matched",
        "HalfCheetah, Ada-Pref with Pref's reward-model epochs and learning rate (a diagnostic of Table 1)",
    ),
];

pub(super) fn beyond_rows(paper: &Path) -> Result<Vec<Beyond>, FigureError> {
    BEYOND
        .iter()
        .map(|(set, what)| {
            Ok(Beyond {
                set,
                what,
                frame: Frame::read(&paper.join(format!("table_signal_{set}.parquet")))?,
                runs: Frame::read(&paper.join(format!("table_runs_{set}.parquet")))?,
            })
        })
        .collect()
}

/// The saved tables `<stem>_<budget>.parquet` (`table_peer_authors`, `table_peer_swap`,
/// `table_peer_accuracy`), by budget.
pub(super) fn peer_frames(paper: &Path, stem: &str) -> Result<Vec<(String, Frame)>, FigureError> {
    crate::store::saved_budgets(paper, stem)
        .into_iter()
        .map(|b| {
            let frame = Frame::read(&paper.join(format!("{stem}_{b}.parquet")))?;
            Ok((b, frame))
        })
        .collect()
}
