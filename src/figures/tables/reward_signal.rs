//! What PPO receives from each reward model ([`crate::analysis::reward_signal`]) as a document.

use std::path::Path;

use polars::prelude::*;

use crate::figures::FigureError;
use crate::figures::cells::{FrameRow, fixed};
use crate::figures::style::method_label;
use crate::figures::table::{Align, Table, TableDoc};
use crate::stats::FINAL_EVALS;

/// A [`reward_signal_frame`] as a [`Table`].
///
/// # Errors
/// A frame without the expected columns.
pub fn reward_signal_table(f: &DataFrame) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let mut out = Table::new(&[
        ("task", L),
        ("loop", L),
        ("method", L),
        ("seeds", R),
        ("r̂ slope on r", R),
        ("slope ÷ Pref's", R),
        ("test accuracy", R),
        ("Δ accuracy [95% CI]", R),
        ("PPO value loss", R),
        ("value loss ÷ Pref's", R),
        ("explained variance", R),
        ("Δ explained variance [95% CI]", R),
        ("final return", R),
        ("Δ final [95% CI]", R),
    ]);
    let s = |c: &str| crate::store::str_column(f, c);
    let (env, lp, method) = (s("env")?, s("loop")?, s("method")?);
    for i in 0..f.height() {
        let r = FrameRow { frame: f, i };
        let acc = r.get("accuracy")?;
        out.row(vec![
            env[i].clone(),
            lp[i].clone(),
            method_label(&method[i]).to_string(),
            format!("{}", r.get("seeds")?),
            fixed(r.get("slope")?, 2),
            fixed(r.get("slope_ratio")?, 2),
            if acc.is_nan() { "–".into() } else { format!("{:.2}%", 100.0 * acc) },
            r.ci_p("accuracy_diff", "accuracy_lo", "accuracy_hi", "accuracy_p", 100.0, 2)?,
            fixed(r.get("value_loss")?, 0),
            fixed(r.get("value_loss_ratio")?, 2),
            fixed(r.get("explained_variance")?, 3),
            r.ci_p("ev_diff", "ev_lo", "ev_hi", "ev_p", 1.0, 3)?,
            fixed(r.get("final_return")?, 0),
            r.ci_p("final_diff", "final_lo", "final_hi", "final_p", 1.0, 0)?,
        ]);
    }
    Ok(out)
}

/// The caption of the reward-signal table for `set` under `data_dir`.
pub fn reward_signal_caption(set: &str, data_dir: &std::path::Path) -> String {
    format!(
        "What PPO receives from each reward model (beyond the paper), runs of `{}/rlhf/{set}/`, over each \
         run's last third of timesteps. r̂ slope on r: the least-squares slope of the predicted on the true \
         reward over a rollout's live steps, before any transform (`standardize`), median over the window's \
         stages (the reward model's own scale). Test \
         accuracy: mean over the window's stages. PPO value loss and explained variance (1 − Var(R − V) / \
         Var(R)): mean over the window's updates. Final return: the mean of the last {FINAL_EVALS} \
         evaluations. Over seeds: the median for slope and value loss (a seed that stands still has a \
         meaningless slope), else the mean; ratios are of the medians; Δ = adaptive − Pref with \
         the 95% interval of the inverted label-permutation test over seeds and that test's two-sided p (exact: every \
         split of the pooled seeds). Associations across seeds, not causes: see \
         `figures::reward_signal`.",
        data_dir.display()
    )
}

/// The whole document.
///
/// # Errors
/// A frame without the expected columns.
pub fn reward_signal_doc(f: &DataFrame, set: &str, data_dir: &std::path::Path) -> PolarsResult<TableDoc> {
    Ok(TableDoc::captioned(reward_signal_caption(set, data_dir), reward_signal_table(f)?))
}

/// The reward-signal tables of `sets`, as one document, from the frames the main job saved
/// under `data_dir` ([`super::saved_docs`]; for a notebook cell).
///
/// # Errors
/// A saved frame that cannot be read.
pub fn reward_signal_doc_all(data_dir: &Path, sets: &[&str]) -> Result<TableDoc, FigureError> {
    let stems = sets.iter().map(|s| (format!("table_signal_{s}"), s.to_string()));
    super::saved_docs(data_dir, stems, |set, f| reward_signal_doc(f, set, data_dir))
}

/// [`reward_signal_doc_all`] as markdown.
///
/// # Errors
/// As [`reward_signal_doc_all`].
pub fn reward_signal_markdown(data_dir: &Path, sets: &[&str]) -> Result<String, FigureError> {
    Ok(reward_signal_doc_all(data_dir, sets)?.markdown())
}
