//! The language study's tables: the methods table, the criteria, Ada-DPO against DPO paired by
//! seed, the frontier, the case study (frames from [`crate::analysis`]).

use polars::prelude::*;

use crate::analysis::lang_methods::TABLE_STATS;
use crate::figures::style::method_label;
use crate::figures::table::{Align, Table};
use crate::store::{num_column, num_columns, str_column};

/// [`lang_methods_table_frame`] as markdown.
pub fn lang_methods_table_markdown(f: &DataFrame) -> PolarsResult<String> {
    Ok(lang_methods_table(f)?.markdown() + "\n")
}

/// `m% ± s` of a share and its standard error.
pub(super) fn pct(m: f64, se: f64) -> String {
    if m.is_nan() { "–".into() } else { format!("{:.1}% ± {:.1}", 100.0 * m, 100.0 * se) }
}

/// [`lang_methods_table_frame`] as a [`Table`].
pub fn lang_methods_table(f: &DataFrame) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let mut t = Table::new(&[
        ("loss", L),
        ("seeds", R),
        ("accuracy (labels)", R),
        ("accuracy (gold)", R),
        ("Bayes ceiling", R),
        ("win rate vs SFT", R),
        ("gold diff vs SFT", R),
        ("KL(π‖πref)", R),
        ("valid words", R),
        ("EOS", R),
        ("repeats a word", R),
        ("mean τ (train)", R),
    ]);
    let m = str_column(f, "method")?;
    let get = |k: &str| num_column(f, k);
    let seeds = get("seeds")?;
    let s: Vec<(Vec<f64>, Vec<f64>)> =
        TABLE_STATS.iter().map(|k| Ok((get(k)?, get(&format!("{k}_se"))?))).collect::<PolarsResult<_>>()?;
    let tau = get("train_tau_mean")?;
    for i in 0..f.height() {
        let p = |k: usize| pct(s[k].0[i], s[k].1[i]);
        t.row(vec![
            method_label(&m[i]).to_string(),
            format!("{}", seeds[i]),
            p(0),
            p(1),
            format!("{:.1}%", 100.0 * s[2].0[i]),
            p(3),
            format!("{:+.3} ± {:.3}", s[4].0[i], s[4].1[i]),
            format!("{:.2} ± {:.2}", s[5].0[i], s[5].1[i]),
            format!("{:.1}% (SFT {:.1}%)", 100.0 * s[6].0[i], 100.0 * s[9].0[i]),
            format!("{:.1}%", 100.0 * s[7].0[i]),
            format!("{:.1}% (SFT {:.1}%)", 100.0 * s[8].0[i], 100.0 * s[10].0[i]),
            if tau[i].is_nan() { "–".into() } else { format!("{:.3}", tau[i]) },
        ]);
    }
    Ok(t)
}

/// [`lang_criteria_frame`] as markdown.
pub fn lang_criteria_markdown(f: &DataFrame) -> PolarsResult<String> {
    Ok(lang_criteria_table(f)?.markdown() + "\n")
}

/// [`lang_criteria_frame`] as a [`Table`].
pub fn lang_criteria_table(f: &DataFrame) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let mut t = Table::new(&[
        ("loss", L),
        ("criterion (on validation)", L),
        ("chosen setting", L),
        ("seeds", R),
        ("validation score", R),
        ("test win rate vs SFT", R),
        ("test accuracy", R),
    ]);
    let (m, c, r) = (str_column(f, "method")?, str_column(f, "criterion")?, str_column(f, "setting")?);
    let v = num_columns(
        f,
        &["seeds", "val_score", "test_win_rate", "test_win_rate_se", "test_accuracy", "test_accuracy_se"],
    )?;
    for i in 0..f.height() {
        t.row(vec![
            method_label(&m[i]).to_string(),
            c[i].clone(),
            r[i].clone(),
            format!("{}", v[0][i]),
            format!("{:.1}%", 100.0 * v[1][i]),
            pct(v[2][i], v[3][i]),
            pct(v[4][i], v[5][i]),
        ]);
    }
    Ok(t)
}

/// [`lang_paired_frame`] as a [`Table`]: shares in percentage points, the rest as numbers.
pub fn lang_paired_table(f: &DataFrame) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let mut t = Table::new(&[
        ("condition", L),
        ("selection", L),
        ("metric", L),
        ("seeds", R),
        ("DPO", R),
        ("Ada-DPO", R),
        ("Ada-DPO − DPO", R),
        ("95% CI (paired t)", R),
        ("sign-flip p (Holm)", R),
        ("verdict", L),
        ("p (paired t)", R),
    ]);
    let (c, s, m) = (str_column(f, "condition")?, str_column(f, "selection")?, str_column(f, "metric")?);
    let (ds, a_s) = (str_column(f, "dpo_setting")?, str_column(f, "ada_setting")?);
    let v = num_columns(
        f,
        &["seeds", "dpo", "ada", "diff", "diff_se", "ci_lo", "ci_hi", "perm_p", "holm_p", "p"],
    )?;
    let verdict = str_column(f, "verdict")?;
    for i in 0..f.height() {
        let share = !(m[i].starts_with("gold diff") || m[i].starts_with("KL"));
        let (k, unit) = if share { (100.0, " pt") } else { (1.0, "") };
        let val = |x: f64| if share { format!("{:.1}%", 100.0 * x) } else { format!("{x:.3}") };
        t.row(vec![
            c[i].clone(),
            s[i].clone(),
            m[i].clone(),
            format!("{}", v[0][i]),
            format!("{} ({})", val(v[1][i]), ds[i]),
            format!("{} ({})", val(v[2][i]), a_s[i]),
            format!("{:+.2} ± {:.2}{unit}", k * v[3][i], k * v[4][i]),
            format!("[{:+.2}, {:+.2}]", k * v[5][i], k * v[6][i]),
            format!("{} ({})", crate::stats::p_value(v[7][i]), crate::stats::p_value(v[8][i])),
            if verdict[i].is_empty() { "–".into() } else { verdict[i].clone() },
            crate::stats::p_value(v[9][i]),
        ]);
    }
    Ok(t)
}

/// [`lang_frontier_frame`] as a [`Table`].
pub fn lang_frontier_table(f: &DataFrame) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let mut t = Table::new(&[
        ("condition", L),
        ("loss", L),
        ("setting", L),
        ("seeds", R),
        ("KL(π‖πref)", R),
        ("gold diff vs SFT", R),
        ("win rate vs SFT", R),
    ]);
    let (c, m, s) = (str_column(f, "condition")?, str_column(f, "method")?, str_column(f, "setting")?);
    let v =
        num_columns(f, &["seeds", "kl", "kl_se", "gold_diff", "gold_diff_se", "win_rate", "win_rate_se"])?;
    for i in 0..f.height() {
        t.row(vec![
            c[i].clone(),
            method_label(&m[i]).to_string(),
            s[i].clone(),
            format!("{}", v[0][i]),
            format!("{:.2} ± {:.2}", v[1][i], v[2][i]),
            format!("{:+.3} ± {:.3}", v[3][i], v[4][i]),
            format!("{:.1}% ± {:.1}", 100.0 * v[5][i], 100.0 * v[6][i]),
        ]);
    }
    Ok(t)
}

/// [`lang_cases_frame`] as markdown.
pub fn lang_cases_markdown(f: &DataFrame) -> PolarsResult<String> {
    Ok(lang_cases_table(f)?.markdown() + "\n")
}

/// [`lang_cases_frame`] as a [`Table`].
pub fn lang_cases_table(f: &DataFrame) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let mut t = Table::new(&[
        ("pair", L),
        ("τ (Ada-DPO)", R),
        ("confidence", R),
        ("p(chosen ≻ rejected)", R),
        ("margin Ada-DPO", R),
        ("margin DPO", R),
        ("prompt", L),
        ("chosen", L),
        ("rejected", L),
    ]);
    let (rank, prompt, chosen, rejected) = (
        str_column(f, "rank")?,
        str_column(f, "prompt")?,
        str_column(f, "chosen")?,
        str_column(f, "rejected")?,
    );
    let c: Vec<Vec<f64>> = num_columns(f, &["tau", "confidence", "p_true", "margin_ada", "margin_dpo"])?;
    for i in 0..f.height() {
        t.row(vec![
            rank[i].clone(),
            format!("{:.3}", c[0][i]),
            format!("{}", c[1][i]),
            format!("{:.3}", c[2][i]),
            format!("{:+.3}", c[3][i]),
            format!("{:+.3}", c[4][i]),
            prompt[i].clone(),
            chosen[i].clone(),
            rejected[i].clone(),
        ]);
    }
    Ok(t)
}

/// [`crate::analysis::lang_arms::lang_arms_frame`] as a [`Table`]: shares in percentage points.
pub fn lang_arms_table(f: &DataFrame) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let mut t = Table::new(&[
        ("arm", L),
        ("condition", L),
        ("metric", L),
        ("seeds", R),
        ("baseline (setting)", R),
        ("Ada-DPO (setting)", R),
        ("Ada-DPO − baseline [95% CI]", R),
        ("sign-flip p (Holm)", R),
        ("verdict", L),
    ]);
    let text = |k: &str| str_column(f, k);
    let (arm, c, b, bs, a_s, m, verdict) = (
        text("family")?,
        text("condition")?,
        text("baseline")?,
        text("baseline_setting")?,
        text("ada_setting")?,
        text("metric")?,
        text("verdict")?,
    );
    let v = num_columns(f, &["seeds", "baseline_mean", "ada", "diff", "ci_lo", "ci_hi", "perm_p", "holm_p"])?;
    for i in 0..f.height() {
        t.row(vec![
            arm[i].clone(),
            c[i].clone(),
            m[i].clone(),
            format!("{}", v[0][i]),
            format!("{}: {:.1}% ({})", b[i], 100.0 * v[1][i], bs[i]),
            format!("{:.1}% ({})", 100.0 * v[2][i], a_s[i]),
            format!("{:+.1} [{:+.1}, {:+.1}] pt", 100.0 * v[3][i], 100.0 * v[4][i], 100.0 * v[5][i]),
            format!("{} ({})", crate::stats::p_value(v[6][i]), crate::stats::p_value(v[7][i])),
            verdict[i].clone(),
        ]);
    }
    Ok(t)
}

/// [`crate::analysis::lang_arms::lang_tau_max_frame`] as a [`Table`].
pub fn lang_tau_max_table(f: &DataFrame) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let mut t = Table::new(&[
        ("condition", L),
        ("β", R),
        ("runs", R),
        ("training pairs", R),
        ("τ at τ0 = 0.1", R),
        ("τ at τmax = 5", R),
        ("median τ", R),
        ("largest τ", R),
    ]);
    let c = str_column(f, "condition")?;
    let v = num_columns(f, &["beta", "runs", "pairs", "at_tau0", "at_tau_max", "median", "max"])?;
    for i in 0..f.height() {
        t.row(vec![
            c[i].clone(),
            format!("{}", v[0][i]),
            format!("{}", v[1][i]),
            format!("{}", v[2][i]),
            format!("{:.1}%", 100.0 * v[3][i]),
            format!("{:.1}%", 100.0 * v[4][i]),
            format!("{:.3}", v[5][i]),
            format!("{:.3}", v[6][i]),
        ]);
    }
    Ok(t)
}
