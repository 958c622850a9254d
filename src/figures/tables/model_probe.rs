//! A candidate simulator model tried with our loop ([`crate::analysis::model_probe`]) as a
//! document.

use std::path::Path;

use polars::prelude::*;

use crate::analysis::model_probe::{DIGITS, QUANTITIES};
use crate::analysis::peer_authors::OURS_SET;
use crate::figures::cells::{fixed, signed_ci};
use crate::figures::table::{Align, Table, TableDoc};
use crate::stats::p_value;
use crate::store::{num_column, str_column};

/// The candidate models with runs beside `authors_dir`, in name order: each folder of
/// `<data>/model_probe/` as `(sim, folder)`; none when there is no such directory.
pub fn probe_sims(authors_dir: &Path) -> Vec<(String, std::path::PathBuf)> {
    let root = authors_dir.with_file_name("model_probe");
    let mut sims: Vec<_> = std::fs::read_dir(&root)
        .map(|rd| rd.filter_map(Result::ok).map(|e| e.path()).filter(|p| p.is_dir()).collect())
        .unwrap_or_default();
    sims.sort();
    sims.into_iter()
        .map(|dir| (dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(), dir))
        .collect()
}

/// A [`crate::analysis::model_probe::model_probe_frame`] of model `sim` at budget `set` as a
/// captioned table.
///
/// # Errors
/// A frame without the expected columns.
pub fn model_probe_doc(
    f: &DataFrame,
    sim: &str,
    set: &str,
    probe_dir: &Path,
    authors_dir: &Path,
    ours_dir: &Path,
) -> PolarsResult<TableDoc> {
    use Align::{Left as L, Right as R};
    let mut t = Table::new(&[
        ("task", L),
        ("quantity", L),
        ("seeds: authors; ours, old model; ours, candidate", R),
        ("authors' code on PyBullet [95% CI]", R),
        ("ours, `bullet-ankles` [95% CI]", R),
        (&*format!("ours, `{sim}` [95% CI]"), R),
        ("candidate − authors [95% CI], p", R),
        ("verdict", L),
        ("candidate − old model [95% CI], p", R),
        ("verdict", L),
    ]);
    let (env, quantity) = (str_column(f, "env")?, str_column(f, "quantity")?);
    let (va, vo) = (str_column(f, "vs_authors_verdict")?, str_column(f, "vs_old_verdict")?);
    let g = |c: &str, i: usize| -> PolarsResult<f64> { Ok(num_column(f, c)?[i]) };
    for i in 0..f.height() {
        let gap = quantity[i].contains('−');
        let d = QUANTITIES.iter().position(|q| *q == quantity[i]).map_or(0, |k| DIGITS[k]);
        let level = |m: &str| -> PolarsResult<String> {
            let (x, lo, hi) = (g(m, i)?, g(&format!("{m}_lo"), i)?, g(&format!("{m}_hi"), i)?);
            Ok(if gap {
                format!("{}, p {}", signed_ci(x, lo, hi, d), p_value(g(&format!("gap_p_{m}"), i)?))
            } else if lo.is_finite() {
                format!("{} [{}, {}]", fixed(x, d), fixed(lo, d), fixed(hi, d))
            } else {
                fixed(x, d)
            })
        };
        let diff = |m: &str| -> PolarsResult<String> {
            let (x, lo, hi, p) =
                (g(m, i)?, g(&format!("{m}_lo"), i)?, g(&format!("{m}_hi"), i)?, g(&format!("{m}_p"), i)?);
            let ci = signed_ci(x, lo, hi, d);
            Ok(if p.is_nan() { ci } else { format!("{ci}, p {}", p_value(p)) })
        };
        t.row(vec![
            env[i].clone(),
            quantity[i].clone(),
            format!("{}; {}; {}", g("authors_n", i)?, g("old_n", i)?, g("new_n", i)?),
            level("authors")?,
            level("old")?,
            level("new")?,
            diff("vs_authors")?,
            va[i].clone(),
            diff("vs_old")?,
            vo[i].clone(),
        ]);
    }
    let caption = format!(
        "A candidate robot model, `{sim}`, tried with our loop at {set} (`bash benches/cheetah_model_probe.sh`; runs in \
         `{}/{set}/`): Pref and Ada-Pref with Table 5's settings, beside the authors' unchanged code on PyBullet 3.2.7 \
         (`{}/rlhf/{set}/`) and our paper-scale runs on the model they were made on, `bullet-ankles` \
         (`{}/rlhf/{OURS_SET}/`, read up to the same budget). Final return: each seed's mean of its last 5 evaluations \
         within the budget; levels with their 95% Student-t interval, differences with the 95% interval of the \
         inverted label-permutation test and its two-sided p. On the gap row each stack's Ada-Pref − Pref is tested \
         the same way, and the two changes of the gap are differences in differences with their 95% Welch t \
         interval. `differs` where p < 0.05 (or the interval excludes 0), else `undecided at this n`, which is not \
         agreement. The budget, seeds, statistic and question were fixed before the candidate's runs were read. The \
         last two rows were added after the finals were read (exploratory): the step at which Ada-Pref's reward \
         model leaves τ0 (the first stage whose mean τ passes 1; the budget for a seed that never does), and the \
         early accuracy gap, each seed's mean test accuracy over 100k–200k steps, Ada-Pref − Pref, tested as the \
         return's gap.",
        probe_dir.display(),
        authors_dir.display(),
        ours_dir.display(),
    );
    Ok(TableDoc::captioned(caption, t))
}
