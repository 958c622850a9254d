//! One task's adaptive-vs-Pref comparison across the study's sets
//! ([`crate::analysis::signal_across_sets`]) as a document.

use std::path::Path;

use polars::prelude::*;

use crate::analysis::signal_across_sets::set_change;
use crate::figures::FigureError;
use crate::figures::cells::{FrameRow, fixed};
use crate::figures::style::method_label;
use crate::figures::table::{Align, Table, TableDoc};
use crate::store::str_column;

/// A [`signal_across_sets_frame`] as a [`Table`].
///
/// # Errors
/// A frame without the expected columns.
pub fn signal_across_sets_table(f: &DataFrame) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let mut out = Table::new(&[
        ("set", L),
        ("what changes", L),
        ("loop", L),
        ("method", L),
        ("seeds (Pref, adaptive) × timesteps", R),
        ("Pref final", R),
        ("adaptive final", R),
        ("Δ final [95% CI]", R),
        ("Δ final − first set's Δ [95% CI]", R),
        ("r̂ slope ÷ Pref's", R),
        ("value loss ÷ Pref's", R),
        ("Δ explained variance [95% CI]", R),
        ("Δ accuracy [95% CI]", R),
    ]);
    let (set, lp, method) = (str_column(f, "set")?, str_column(f, "loop")?, str_column(f, "method")?);
    for i in 0..f.height() {
        let r = FrameRow { frame: f, i };
        out.row(vec![
            set[i].clone(),
            set_change(&set[i]).to_string(),
            lp[i].clone(),
            method_label(&method[i]).to_string(),
            format!("{}, {} × {}M", r.get("pref_seeds")?, r.get("seeds")?, fixed(r.get("budget")? / 1e6, 0)),
            fixed(r.get("pref_final_return")?, 0),
            fixed(r.get("final_return")?, 0),
            r.ci_p("final_diff", "final_lo", "final_hi", "final_p", 1.0, 0)?,
            r.ci("did", "did_lo", "did_hi", 1.0, 0)?,
            fixed(r.get("slope_ratio")?, 2),
            fixed(r.get("value_loss_ratio")?, 2),
            r.ci_p("ev_diff", "ev_lo", "ev_hi", "ev_p", 1.0, 3)?,
            r.ci_p("accuracy_diff", "accuracy_lo", "accuracy_hi", "accuracy_p", 100.0, 2)?,
        ]);
    }
    Ok(out)
}

/// The whole document for `env`, with its caption.
///
/// # Errors
/// A frame without the expected columns.
pub fn signal_across_sets_doc(
    f: &DataFrame,
    env: &str,
    data_dir: &std::path::Path,
) -> PolarsResult<TableDoc> {
    let caption = format!(
        "{env}: each adaptive method against Pref in every set of `{}/rlhf/` that has both (beyond the paper). \
         Final return: the mean over seeds of each seed's mean of its last {} evaluations; Δ = adaptive − Pref \
         with the 95% interval of the inverted label-permutation test over that set's seeds and its two-sided p \
         (likewise for Δ explained variance and Δ accuracy). Δ final − first set's Δ: how \
         much the set's change moved the gap, against the method's first row with the same timesteps (`seg1` \
         for the study's 3M sets, `seg25` for its 1M sets), with the \
         95% Welch–Satterthwaite t interval over the four groups (taken as independent; where two share runs, the \
         interval is wider than it need be). Over each run's last third of \
         timesteps: the ratio of median r̂ slopes on the true reward (r̂ as the model predicts it, before any \
         transform) and of median PPO value losses, and the \
         differences in explained variance and test accuracy (see `table_signal_<set>`). Each set is its own \
         runs: compare the rows, not seeds across them.",
        data_dir.display(),
        crate::stats::FINAL_EVALS,
    );
    Ok(TableDoc::captioned(caption, signal_across_sets_table(f)?))
}

/// The across-sets tables of `envs`, as one document, from the frames the main job saved under
/// `data_dir` ([`super::saved_docs`]; for a notebook cell).
///
/// # Errors
/// A saved frame that cannot be read.
pub fn signal_across_sets_doc_all(data_dir: &Path, envs: &[&str]) -> Result<TableDoc, FigureError> {
    let stems = envs.iter().map(|e| (format!("table_signal_across_sets_{e}"), e.to_string()));
    super::saved_docs(data_dir, stems, |env, f| signal_across_sets_doc(f, env, data_dir))
}

/// [`signal_across_sets_doc_all`] as markdown.
///
/// # Errors
/// As [`signal_across_sets_doc_all`].
pub fn signal_across_sets_markdown(data_dir: &Path, envs: &[&str]) -> Result<String, FigureError> {
    Ok(signal_across_sets_doc_all(data_dir, envs)?.markdown())
}
