//! Tables 1–4 and the quadratic table ([`crate::analysis::paper_tables`]) as documents: the
//! table, its caption (what the runs were, what each statistic is, what the verdict means).

use std::path::Path;

use polars::prelude::*;

use super::tau_claims::tau_claims_doc;
use crate::analysis::paper_tables::{
    BIMODAL_TASKS, PAPER_TABLE_NUMERIC, PAPER_TABLES, PaperTable, SUCCESS_LENGTH, family_size,
};
use crate::figures::FigureError;
use crate::figures::cells::signed_ci;
use crate::figures::style::method_label;
use crate::figures::table::{Align, Table, TableDoc};
use crate::stats::p_value;
use crate::store::num_column;

/// A [`paper_table_frame`] as a [`Table`].
///
/// # Errors
/// A frame without the expected columns.
pub fn paper_table_table(f: &DataFrame) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let mut out = Table::new(&[
        ("task", L),
        ("method", L),
        ("seeds", R),
        ("return: paper", R),
        ("return: ours, paper's statistic", R),
        ("held-out time (optimism)", R),
        ("accuracy: paper", R),
        ("accuracy: ours, first 1M", R),
        ("final return [95% t CI]", R),
        ("final IQM", R),
        ("seeds that learn [95% CI]", R),
        ("ΔR̂ vs Pref: paper", R),
        ("ΔR̂ vs Pref: ours [95% CI]", R),
        ("ΔR̂ p (Holm)", R),
        ("ΔR̂ paired p", R),
        ("verdict (return)", L),
        ("ΔR̂ held-out", R),
        ("Δ final [95% CI]", R),
        ("Δ final p (Holm)", R),
        ("Δ final paired p", R),
        ("P(> Pref)", R),
        ("Welch p", R),
        ("Δ accuracy: paper", R),
        ("Δ accuracy: ours [95% CI]", R),
        ("Δ accuracy p (Holm)", R),
        ("learn: Fisher p", R),
        ("paper's grid", R),
        ("ΔR̂ from the grid alone (null)", R),
    ]);
    let (env, method, verdict) = (
        crate::store::str_column(f, "env")?,
        crate::store::str_column(f, "method")?,
        crate::store::str_column(f, "verdict")?,
    );
    let c: Vec<Vec<f64>> = crate::store::num_columns(f, &PAPER_TABLE_NUMERIC)?;
    let col = |name: &str| PAPER_TABLE_NUMERIC.iter().position(|n| *n == name).expect("a paper-table column");
    for i in 0..f.height() {
        let g = |name: &str| c[col(name)][i];
        let dash_or = |x: f64, s: String| if x.is_nan() { "–".to_string() } else { s };
        // A Monte Carlo p (more splits than enumeration affords) carries its standard error.
        let with_holm = |p: &str, h: &str| {
            let se = g(&format!("{p}_se"));
            let err = if se > 0.0 { format!(" ± {se:.3}") } else { String::new() };
            dash_or(g(p), format!("{}{err} ({})", p_value(g(p)), p_value(g(h))))
        };
        out.row(vec![
            env[i].clone(),
            method_label(&method[i]).to_string(),
            format!("{}", g("seeds")),
            format!("{:.2}", g("published_return")),
            dash_or(g("paper_return"), format!("{:.0} ± {:.0}", g("paper_return"), g("paper_return_std"))),
            dash_or(g("held_out_return"), format!("{:.0} ({:+.0})", g("held_out_return"), g("optimism"))),
            format!("{:.2}%", g("published_accuracy")),
            dash_or(g("accuracy_1m"), format!("{:.2}%", g("accuracy_1m"))),
            format!("{:.0} [{:.0}, {:.0}]", g("final_return"), g("final_ci_lo"), g("final_ci_hi")),
            format!("{:.0}", g("final_iqm")),
            dash_or(
                g("success_k"),
                format!(
                    "{} of {} [{:.0}%, {:.0}%]",
                    g("success_k"),
                    g("seeds"),
                    100.0 * g("success_lo"),
                    100.0 * g("success_hi")
                ),
            ),
            dash_or(g("published_gain"), format!("{:+.0}", g("published_gain"))),
            signed_ci(g("paper_gain"), g("paper_gain_lo"), g("paper_gain_hi"), 0),
            with_holm("paper_gain_p", "paper_gain_holm"),
            dash_or(g("paper_gain_paired_p"), p_value(g("paper_gain_paired_p"))),
            if verdict[i].is_empty() { "–".into() } else { verdict[i].clone() },
            dash_or(g("held_out_gain"), format!("{:+.0}", g("held_out_gain"))),
            signed_ci(g("final_gain"), g("final_gain_lo"), g("final_gain_hi"), 0),
            with_holm("final_gain_p", "final_gain_holm"),
            dash_or(g("final_gain_paired_p"), p_value(g("final_gain_paired_p"))),
            dash_or(g("poi"), format!("{:.2}", g("poi"))),
            dash_or(g("welch_p"), p_value(g("welch_p"))),
            dash_or(g("published_accuracy_gain"), format!("{:+.2}", g("published_accuracy_gain"))),
            signed_ci(g("accuracy_gain"), g("accuracy_gain_lo"), g("accuracy_gain_hi"), 2),
            with_holm("accuracy_gain_p", "accuracy_gain_holm"),
            dash_or(g("success_p"), p_value(g("success_p"))),
            format!("{}", g("grid_cells")),
            dash_or(g("null_selection_gain"), format!("{:+.0}", g("null_selection_gain"))),
        ]);
    }
    Ok(out)
}

/// The caption of one paper table: what the runs were (seeds and budget from the frame), what
/// each statistic is, and what the verdict means.
pub fn paper_table_caption(
    table: &PaperTable,
    f: &DataFrame,
    data_dir: &std::path::Path,
) -> PolarsResult<String> {
    let seeds = num_column(f, "seeds")?;
    let budget = num_column(f, "budget")?;
    let range = |v: &[f64]| {
        let (lo, hi) = v.iter().fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(*x), b.max(*x)));
        if lo == hi { format!("{lo}") } else { format!("{lo}–{hi}") }
    };
    let steps =
        |v: &[f64]| v.iter().map(|b| format!("{}M", b / 1e6)).collect::<std::collections::BTreeSet<_>>();
    Ok(format!(
        "{}. Ours: `{}/rlhf/{}/` ({}; loop: {}), {} seeds per method, {} timesteps, 20 \
         deterministic evaluation episodes every 10k timesteps. The paper: 10 seeds, 3M timesteps. \
         Return, paper's statistic: the maximum over evaluation times of the seed-mean curve ± the std over seeds \
         at that time (the authors' `eval_utils.py`; biased upward, a maximum over about 300 noisy means). \
         Held-out time: the evaluation time chosen on half the seeds and scored on the other half, averaged \
         over every split; in brackets the paper's statistic minus it, its optimism. \
         Accuracy: each seed's mean reward-model test accuracy over the stages of its first 1M timesteps, \
         averaged over seeds. Final return: each seed's mean of its last 5 evaluations; mean with its 95% \
         Student-t interval, and the IQM. Seeds that learn ({}): seeds whose final mean episode length \
         is at least {} of the 1000 steps, with the exact Clopper–Pearson interval of the rate, and Fisher's \
         exact p between the methods. ΔR̂: the paper's statistic of the adaptive method minus Pref's; Δ final \
         and Δ accuracy likewise of the means. Each difference has the two-sided p of the exact label-permutation \
         test over seeds (every split of the pooled seeds up to 200,000 splits, else 20,000 random ones with the p's \
         standard error after ±; Holm-adjusted over the table's family of {} tests in brackets) and the 95% interval found by inverting it (the shifts the test does not reject: coverage \
         at least 95% when one method is the other shifted); paired p: the sign-flip test pairing seed i of both \
         methods (same initial policy and first rollout). ΔR̂ held-out: the difference of the held-out \
         estimates. Verdict: {}. P(> Pref): probability that a seed ends above a Pref seed; \
         Welch p: two-sided Welch t-test of the final returns. Paper's grid: how many settings \
         the paper chose each method's row from by its headline (Appendix C.1); ΔR̂ from the grid alone: what \
         choosing the best of that many settings adds to the adaptive method's headline gain if every \
         setting behaved like ours (each a bootstrap draw of our seeds; the adaptive grid is 6× \
         larger), an estimate under that null, not a measurement.",
        table.title,
        data_dir.display(),
        table.set,
        table.settings,
        {
            let mut l = crate::store::str_column(f, "loop")?;
            l.sort();
            l.dedup();
            l.join("; ")
        },
        range(&seeds),
        steps(&budget).into_iter().collect::<Vec<_>>().join(" / "),
        BIMODAL_TASKS.join(", "),
        SUCCESS_LENGTH,
        family_size(f)?,
        crate::stats::RULE,
    ))
}

/// The whole document of one paper table.
///
/// # Errors
/// A frame without the expected columns.
pub fn paper_table_doc(
    table: &PaperTable,
    f: &DataFrame,
    data_dir: &std::path::Path,
) -> PolarsResult<TableDoc> {
    Ok(TableDoc::captioned(paper_table_caption(table, f, data_dir)?, paper_table_table(f)?))
}

/// Tables 1–4, the quadratic table and the τ claims of `seg1`, as one document, from the frames
/// the main job saved under `data_dir` ([`super::saved_docs`]; for a notebook cell).
///
/// # Errors
/// A saved frame that cannot be read.
pub fn paper_tables_doc(data_dir: &Path) -> Result<TableDoc, FigureError> {
    let set = crate::experiments::ExperimentSet::Seg1.as_str();
    let stems = PAPER_TABLES
        .iter()
        .map(|t| (t.id.to_string(), t.id.to_string()))
        .chain([(format!("table_tau_claims_{set}"), String::new())]);
    super::saved_docs(data_dir, stems, |id, f| match PAPER_TABLES.iter().find(|t| t.id == id) {
        Some(t) => paper_table_doc(t, f, data_dir),
        None => tau_claims_doc(f, set, data_dir),
    })
}

/// [`paper_tables_doc`] as markdown.
///
/// # Errors
/// As [`paper_tables_doc`].
pub fn paper_tables_markdown(data_dir: &Path) -> Result<String, FigureError> {
    Ok(paper_tables_doc(data_dir)?.markdown())
}
