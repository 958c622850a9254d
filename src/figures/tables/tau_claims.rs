//! The τ claims ([`crate::analysis::tau_claims`]) as a document.

use polars::prelude::*;

use crate::analysis::tau_claims::{FLAT_TOLERANCE, SOLVER_TOLERANCE};
use crate::figures::cells::signed_ci;
use crate::figures::style::method_label;
use crate::figures::table::{Align, Table, TableDoc};
use crate::store::num_column;

/// A [`tau_claims_frame`] as a [`Table`].
///
/// # Errors
/// A frame without the expected columns.
pub fn tau_claims_table(f: &DataFrame) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let mut out = Table::new(&[
        ("task", L),
        ("method", L),
        ("seeds", R),
        ("at τ0: ours [95% CI]", R),
        ("at τ0: paper", R),
        ("at τmax: ours [95% CI]", R),
        ("at τmax: paper", R),
        ("mean τ: weakest → strongest bin", R),
        ("spread of bin means ÷ τ range", R),
        ("Spearman ρ(bin, τ) [95% CI]", R),
        ("ρ t-test p (Holm)", R),
        ("increasing seeds", R),
        ("verdict (τ vs strength)", L),
        ("raw gap, weakest bin: Pref / adaptive", R),
        ("raw gap, strongest bin: Pref / adaptive", R),
        ("Δ relative gap, weakest [95% CI]", R),
        ("weakest p (Holm)", R),
        ("Δ relative gap, strongest [95% CI]", R),
        ("strongest p (Holm)", R),
        ("verdict (gaps)", L),
        ("solver: mean distance to τ*", R),
        ("solver: pairs off τ* (worst seed)", R),
    ]);
    let s = |c: &str| crate::store::str_column(f, c);
    let (env, method, tv, gv) = (s("env")?, s("method")?, s("tau_verdict")?, s("gap_verdict")?);
    let g = |c: &str, i: usize| -> PolarsResult<f64> { Ok(num_column(f, c)?[i]) };
    let pct = |x: f64| if x.is_nan() { "–".to_string() } else { format!("{:.0}%", 100.0 * x) };
    let pct1 = |x: f64| if x.is_nan() { "–".to_string() } else { format!("{:.1}%", 100.0 * x) };
    for i in 0..f.height() {
        let ci = |m: &str, lo: &str, hi: &str, pctg: bool| -> PolarsResult<String> {
            let (m, lo, hi) = (g(m, i)?, g(lo, i)?, g(hi, i)?);
            Ok(if m.is_nan() {
                "–".into()
            } else if pctg {
                format!("{:.1}% [{:.1}, {:.1}]", 100.0 * m, 100.0 * lo, 100.0 * hi)
            } else {
                signed_ci(m, lo, hi, 2)
            })
        };
        let holm_cell = |p: &str, h: &str| -> PolarsResult<String> {
            let (p, h) = (g(p, i)?, g(h, i)?);
            Ok(if p.is_nan() {
                "–".into()
            } else {
                format!("{} ({})", crate::stats::p_value(p), crate::stats::p_value(h))
            })
        };
        out.row(vec![
            env[i].clone(),
            method_label(&method[i]).to_string(),
            format!("{}", g("seeds", i)?),
            ci("at_tau0", "at_tau0_lo", "at_tau0_hi", true)?,
            pct(g("paper_at_tau0", i)?),
            ci("at_tau_max", "at_tau_max_lo", "at_tau_max_hi", true)?,
            pct(g("paper_at_tau_max", i)?),
            format!("{:.3} → {:.3}", g("tau_weakest", i)?, g("tau_strongest", i)?),
            pct1(g("tau_spread", i)?),
            ci("spearman", "spearman_lo", "spearman_hi", false)?,
            holm_cell("spearman_p", "spearman_holm")?,
            format!("{} of {}", g("increasing_seeds", i)?, g("seeds", i)?),
            tv[i].clone(),
            format!("{:.3} / {:.3}", g("gap_weak_pref", i)?, g("gap_weak_ada", i)?),
            format!("{:.3} / {:.3}", g("gap_strong_pref", i)?, g("gap_strong_ada", i)?),
            ci("rel_gap_weak_diff", "rel_gap_weak_lo", "rel_gap_weak_hi", false)?,
            holm_cell("rel_gap_weak_p", "rel_gap_weak_holm")?,
            ci("rel_gap_strong_diff", "rel_gap_strong_lo", "rel_gap_strong_hi", false)?,
            holm_cell("rel_gap_strong_p", "rel_gap_strong_holm")?,
            gv[i].clone(),
            format!("{:.4}", g("solver_gap", i)?),
            format!("{} ({})", pct1(g("solver_off", i)?), pct1(g("solver_off_max", i)?)),
        ]);
    }
    Ok(out)
}

/// The caption of the τ-claims table for `set` under `data_dir`.
pub fn tau_claims_caption(set: &str, data_dir: &std::path::Path) -> String {
    format!(
        "The paper's claims about τ (Section 5.1, Figure 4: Ant), tested per seed on the last reward-model \
         stage's test pairs of `{}/rlhf/{set}/`. At τ0 / τmax: each seed's share of τ within 0.1% of the τ range (τmax − τ0; for Ada-Pref-Quad, which has no τmax, the largest τ* − τ0) \
         of the bound; mean over seeds, 95% Student-t interval cut to [0, 1]; the paper's shares are read off its Ant \
         histogram (~10% / ~60%). Strength bins: 5 equal-count bins of the true reward difference. Spearman \
         ρ(bin, τ): per seed, the rank correlation of the bin index with the bin's mean τ; mean over seeds with \
         its 95% t interval and the two-sided p of the one-sample t-test over seeds. Spread: per seed, the largest minus the smallest bin mean of τ, divided by the τ range, \
         mean over seeds; below {:.0}% the τ-vs-strength verdict is `flat`, whatever the ranks say. Gaps: the mean learned reward difference per bin (raw, as the paper draws it); \
         relative gap: divided by the seed's mean over all its pairs, so the two reward models' scales \
         cancel; Δ = adaptive − Pref with the two-sided p of the exact label-permutation test over seeds and \
         the 95% interval found by inverting it. The paper \
         claims Δ < 0 on the weakest bin and Δ > 0 on the strongest. In brackets after each p: Holm-adjusted \
         over the table's family (the three tests of every row). Solver: the τ the run's solver found \
         (the paper's projected Newton) against the exact minimiser τ* at the same learned difference; mean \
         distance between τ and τ* over pairs, mean over seeds, and the share of pairs off τ* by more than {:.0}% of the τ range. \
         Verdicts: τ vs strength is `flat` when the spread is below the tolerance, else the rule on ρ's \
         test (claimed rise); gaps are reproduced only when both bins' tests are reproduced (p < 0.05 in the \
         claimed directions), reversed when both are reversed, else inconclusive. The rule: {}.",
        data_dir.display(),
        100.0 * FLAT_TOLERANCE,
        100.0 * SOLVER_TOLERANCE,
        crate::stats::RULE
    )
}

/// The whole document.
///
/// # Errors
/// A frame without the expected columns.
pub fn tau_claims_doc(f: &DataFrame, set: &str, data_dir: &std::path::Path) -> PolarsResult<TableDoc> {
    Ok(TableDoc::captioned(tau_claims_caption(set, data_dir), tau_claims_table(f)?))
}
