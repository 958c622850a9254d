//! The authors' code beside ours ([`crate::analysis::peer_authors`]) as a document.

use std::path::Path;

use polars::prelude::*;

use crate::analysis::paper_tables::SUCCESS_LENGTH;
use crate::analysis::peer_authors::{EQUIVALENCE_MARGIN, OURS_SET};
use crate::figures::FigureError;
use crate::figures::cells::{fixed, signed_ci};
use crate::figures::style::method_label;
use crate::figures::table::{Align, Block, Table, TableDoc};
use crate::stats::p_value;
use crate::store::{num_column, str_column};

/// A [`peer_frame`] as a captioned table.
///
/// # Errors
/// A frame without the expected columns.
pub fn peer_doc(f: &DataFrame, set: &str, authors_dir: &Path, ours_dir: &Path) -> PolarsResult<TableDoc> {
    use Align::{Left as L, Right as R};
    let mut t = Table::new(&[
        ("task", L),
        ("method", L),
        ("timesteps", R),
        ("seeds: authors, ours", R),
        ("final: authors [95% t CI]", R),
        ("final: ours [95% t CI]", R),
        ("paper's statistic: authors / ours", R),
        ("seeds that learn: authors / ours", R),
        ("ours − authors [95% CI]", R),
        ("p", R),
        ("verdict", L),
        ("Ada-Pref − Pref, authors [95% CI], p", R),
        ("Ada-Pref − Pref, ours [95% CI], p", R),
    ]);
    let (env, method, verdict) = (str_column(f, "env")?, str_column(f, "method")?, str_column(f, "verdict")?);
    let g = |c: &str, i: usize| -> PolarsResult<f64> { Ok(num_column(f, c)?[i]) };
    for i in 0..f.height() {
        let learn = |k: &str, lo: &str, hi: &str, n: &str| -> PolarsResult<String> {
            let k = g(k, i)?;
            Ok(if k.is_nan() {
                "–".into()
            } else {
                format!("{k} of {} [{:.0}%, {:.0}%]", g(n, i)?, 100.0 * g(lo, i)?, 100.0 * g(hi, i)?)
            })
        };
        let gap = |m: &str, p: &str| -> PolarsResult<String> {
            let (x, lo, hi) = (g(m, i)?, g(&format!("{m}_lo"), i)?, g(&format!("{m}_hi"), i)?);
            Ok(if x.is_nan() {
                "–".into()
            } else {
                format!("{}, p {}", signed_ci(x, lo, hi, 0), p_value(g(p, i)?))
            })
        };
        let v = if verdict[i].starts_with("undecided") && g("ruled_out", i)?.is_finite() {
            format!("{}; |Δ| > {:.0} ruled out", verdict[i], g("ruled_out", i)?)
        } else {
            verdict[i].clone()
        };
        t.row(vec![
            env[i].clone(),
            method_label(&method[i]).to_string(),
            {
                let b = g("budget", i)?;
                if b % 1e6 == 0.0 {
                    format!("{}M", b / 1e6)
                } else if b % 1e3 == 0.0 {
                    format!("{}k", b / 1e3)
                } else {
                    format!("{b}")
                }
            },
            format!("{}, {}", g("authors_seeds", i)?, g("ours_seeds", i)?),
            format!(
                "{} [{}, {}]",
                fixed(g("authors_final", i)?, 0),
                fixed(g("authors_lo", i)?, 0),
                fixed(g("authors_hi", i)?, 0)
            ),
            format!(
                "{} [{}, {}]",
                fixed(g("ours_final", i)?, 0),
                fixed(g("ours_lo", i)?, 0),
                fixed(g("ours_hi", i)?, 0)
            ),
            format!("{:.0} / {:.0}", g("authors_paper", i)?, g("ours_paper", i)?),
            format!(
                "{} / {}",
                learn("authors_learn", "authors_learn_lo", "authors_learn_hi", "authors_seeds")?,
                learn("ours_learn", "ours_learn_lo", "ours_learn_hi", "ours_seeds")?
            ),
            signed_ci(g("diff", i)?, g("diff_lo", i)?, g("diff_hi", i)?, 0),
            p_value(g("diff_p", i)?),
            v,
            gap("authors_gap", "authors_gap_p")?,
            gap("ours_gap", "ours_gap_p")?,
        ]);
    }
    let caption = format!(
        "The authors' unchanged robotic-control code (`{}/rlhf/{set}/`, PyBullet 3.2.7, Table 5's settings; \
         `benches/authors/run_authors.py`) beside ours (`{}/rlhf/{OURS_SET}/`, the same settings and the authors' \
         loop, read up to the same timesteps), 20 deterministic evaluation episodes every 10k timesteps in both. \
         Final: each seed's mean of its last 5 evaluations within the budget; mean with its 95% Student-t \
         interval. Paper's statistic: the maximum over evaluation times of the seed-mean curve within the budget. \
         Seeds that learn (Hopper): final mean episode length of at least {SUCCESS_LENGTH} steps, with the exact \
         Clopper–Pearson interval. Ours − authors: the difference of final means with the 95% interval of the \
         inverted label-permutation test and its two-sided p. Verdict: `differs` where p < 0.05; `equivalent \
         within ±m` only where both one-sided tests reject at 5% (the 90% interval inside ±m, m = {:.0}% of the \
         authors' Pref mean on the task, fixed before the runs); else `undecided at this n`, with the largest \
         difference the 95% interval rules out. A non-significant difference is not agreement. Ada-Pref − Pref: \
         each stack's own gap in final returns, its interval and p.",
        authors_dir.display(),
        ours_dir.display(),
        100.0 * EQUIVALENCE_MARGIN,
    );
    Ok(TableDoc::captioned(caption, t))
}

/// Every comparison of the authors' runs with ours, as one document, from the frames the main
/// job saved under `data_dir` (`table_peer_authors_<budget>.parquet`, then the swap's
/// `table_peer_swap_<budget>.parquet` and the three stacks' `table_peer_accuracy_<budget>.parquet`;
/// [`super::saved_docs`]; then the same-policy probes, read from `authors_dir`; then each
/// candidate robot model's `table_model_probe_<sim>_<budget>.parquet`, for the models with runs
/// beside `authors_dir` in `model_probe/`; for a notebook cell), or a line saying there are none
/// yet.
///
/// # Errors
/// A saved frame that cannot be read.
pub fn peer_tables_doc(data_dir: &Path, authors_dir: &Path) -> Result<TableDoc, FigureError> {
    let budgets = crate::store::saved_budgets(data_dir, "table_peer_authors");
    if budgets.is_empty() {
        let text = format!(
            "No comparison with the authors' runs under {} yet: `cargo run --release` writes one per budget of \
             the runs under {}/rlhf/.",
            data_dir.display(),
            authors_dir.display()
        );
        return Ok(TableDoc(vec![Block::Text(text)]));
    }
    let stems = budgets.into_iter().map(|b| (format!("table_peer_authors_{b}"), b));
    let mut doc = super::saved_docs(data_dir, stems, |set, f| peer_doc(f, set, authors_dir, data_dir))?;
    let swaps = crate::store::saved_budgets(data_dir, "table_peer_swap")
        .into_iter()
        .map(|b| (format!("table_peer_swap_{b}"), b));
    let swap = |set: &str, f: &DataFrame| super::peer_swap::swap_doc(f, set, authors_dir, data_dir);
    doc.0.extend(super::saved_docs(data_dir, swaps, swap)?.0);
    let accuracy = crate::store::saved_budgets(data_dir, "table_peer_accuracy")
        .into_iter()
        .map(|b| (format!("table_peer_accuracy_{b}"), b));
    let acc = |set: &str, f: &DataFrame| super::peer_accuracy::accuracy_doc(f, set, authors_dir, data_dir);
    doc.0.extend(super::saved_docs(data_dir, accuracy, acc)?.0);
    if let Some((_, same)) = super::same_policy_table(authors_dir)? {
        doc.0.extend(same.0);
    }
    for (sim, dir) in super::model_probe::probe_sims(authors_dir) {
        let stem = format!("table_model_probe_{sim}");
        let stems =
            crate::store::saved_budgets(data_dir, &stem).into_iter().map(|b| (format!("{stem}_{b}"), b));
        let probe = |set: &str, f: &DataFrame| {
            super::model_probe::model_probe_doc(f, &sim, set, &dir, authors_dir, data_dir)
        };
        doc.0.extend(super::saved_docs(data_dir, stems, probe)?.0);
    }
    Ok(doc)
}

/// [`peer_tables_doc`] as markdown.
///
/// # Errors
/// As [`peer_tables_doc`].
pub fn peer_tables_markdown(data_dir: &Path, authors_dir: &Path) -> Result<String, FigureError> {
    Ok(peer_tables_doc(data_dir, authors_dir)?.markdown())
}
