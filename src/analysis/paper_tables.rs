//! Tables 1–4 and the quadratic table of the paper (Section 5.1, Appendices B and D) from our
//! runs, next to the numbers the paper published.
//!
//! Each row puts the paper's return and accuracy beside ours, computed the paper's way and
//! the robust way:
//!
//! - **return, paper's way**: `max_t mean_s R_s(t)`, the maximum over evaluation times of the
//!   seed-mean curve, ± the std over seeds at that time ([`crate::stats::paper_return`]), and
//!   beside it the **held-out-time estimate** (the time chosen on half the seeds, scored on the
//!   other half, averaged over splits: [`crate::stats::held_out_max_mean`]); their difference is
//!   the statistic's optimism;
//! - **accuracy, paper's way**: each seed's mean reward-model test accuracy over the stages of
//!   its first 1M timesteps (Appendix C.1), averaged over seeds;
//! - **return, robust way**: the final return (mean of the last 5 evaluations) with its 95%
//!   Student-t interval and its IQM ([`crate::stats::summarise`]);
//! - **seeds that learn** on tasks whose seeds split into clusters ([`BIMODAL_TASKS`]): the
//!   count with a final mean episode length of at least [`SUCCESS_LENGTH`] steps, with its
//!   Clopper–Pearson interval.
//!
//! An adaptive row adds the gain over Pref, each difference with the two-sided p of the exact
//! label-permutation test over seeds ([`crate::stats::two_sample`]: all 184,756 splits of 10 + 10
//! seeds), its Holm-adjusted p over the table's family (every such test in the table), the 95%
//! interval found by inverting that test, and the paired sign-flip p (seed `i` of both methods
//! shares its initial policy and first rollout: [`crate::stats::paired`]):
//!
//! - **ΔR̂** = paper statistic(Ada) − paper statistic(Pref), next to the published gain, and the
//!   held-out ΔR̂;
//! - **Δ final**, the probability of improvement and Welch's p;
//! - **Δ accuracy**;
//! - on [`BIMODAL_TASKS`], Fisher's exact p of the two success counts.
//!
//! The return verdict is [`crate::stats::Verdict::of`] on ΔR̂: reproduced / reversed where its
//! permutation p < 0.05 in / against the paper's direction, not reproduced where its interval
//! lies below the paper's gain, inconclusive otherwise.

use polars::prelude::*;

use super::{final_lengths, select, summarise_curves};
use crate::rlhf::Method;
use crate::stats::{
    Claim, Count, LEVEL, aligned_rows, clopper_pearson, compare, compare_means, fisher_exact,
    held_out_max_mean, holm, mean,
};
use crate::store::{NumColumns, num_column};

/// One row the paper published: task, method, return, preference accuracy (%).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Published {
    /// `half-cheetah`, `ant`, `hopper`.
    pub env: &'static str,
    /// `pref`, `ada-pref`, `ada-pref-quad`.
    pub method: &'static str,
    /// The return the paper reports (its headline statistic).
    pub ret: f64,
    /// The preference accuracy the paper reports, in %.
    pub acc: f64,
}

const fn p(env: &'static str, method: &'static str, ret: f64, acc: f64) -> Published {
    Published { env, method, ret, acc }
}

/// One of the paper's robotic-control tables.
#[derive(Clone, Copy, Debug)]
pub struct PaperTable {
    /// File stem: `table1_paper` … `table_quad_paper`.
    pub id: &'static str,
    /// The paper's table and what it reports.
    pub title: &'static str,
    /// Our set the rows come from.
    pub set: &'static str,
    /// The hyperparameters our runs used.
    pub settings: &'static str,
    /// The adaptive method compared with Pref.
    pub adaptive: &'static str,
    /// The paper's numbers.
    pub published: &'static [Published],
}

const TABLE1: [Published; 6] = [
    p("half-cheetah", "pref", 2724.42, 89.09),
    p("half-cheetah", "ada-pref", 2875.45, 89.46),
    p("ant", "pref", 2917.81, 85.57),
    p("ant", "ada-pref", 3177.11, 85.48),
    p("hopper", "pref", 1324.91, 92.08),
    p("hopper", "ada-pref", 1692.1, 91.36),
];

const TABLE2: [Published; 6] = [
    p("half-cheetah", "pref", 2620.83, 89.41),
    p("half-cheetah", "ada-pref", 2865.07, 90.75),
    p("ant", "pref", 2750.99, 87.93),
    p("ant", "ada-pref", 3008.69, 89.23),
    p("hopper", "pref", 744.66, 93.18),
    p("hopper", "ada-pref", 1134.73, 93.26),
];

const TABLE3: [Published; 6] = [
    p("half-cheetah", "pref", 2575.69, 90.82),
    p("half-cheetah", "ada-pref", 2689.9, 90.35),
    p("ant", "pref", 2832.87, 84.88),
    p("ant", "ada-pref", 2960.47, 84.09),
    p("hopper", "pref", 883.49, 85.0),
    p("hopper", "ada-pref", 1025.74, 85.15),
];

const TABLE4: [Published; 6] = [
    p("half-cheetah", "pref", 2564.49, 91.38),
    p("half-cheetah", "ada-pref", 2609.03, 90.79),
    p("ant", "pref", 2738.4, 86.21),
    p("ant", "ada-pref", 2917.22, 85.15),
    p("hopper", "pref", 796.52, 85.79),
    p("hopper", "ada-pref", 1025.74, 85.15),
];

const QUAD: [Published; 2] = [p("ant", "pref", 2917.81, 90.08), p("ant", "ada-pref-quad", 3116.57, 90.66)];

/// Tables 1–4 and the quadratic table, in the paper's order.
pub const PAPER_TABLES: [PaperTable; 5] = [
    PaperTable {
        id: "table1_paper",
        title: "Table 1 (criterion 1): the highest return of the best policy and its reward model's accuracy",
        set: "seg1",
        settings: "Table 5 hyperparameters, segment length 1",
        adaptive: "ada-pref",
        published: &TABLE1,
    },
    PaperTable {
        id: "table2_paper",
        title: "Table 2 (criterion 2): the accuracy of the best reward model and its policy's highest return",
        set: "seg1-acc",
        settings: "Table 6 hyperparameters, segment length 1",
        adaptive: "ada-pref",
        published: &TABLE2,
    },
    PaperTable {
        id: "table3_paper",
        title: "Table 3 (criterion 1, segment length 25)",
        set: "seg25",
        settings: "Table 5 hyperparameters, segments of 25 steps cut across episode boundaries",
        adaptive: "ada-pref",
        published: &TABLE3,
    },
    PaperTable {
        id: "table4_paper",
        title: "Table 4 (criterion 2, segment length 25)",
        set: "seg25-acc",
        settings: "Table 6 hyperparameters, segments of 25 steps cut across episode boundaries",
        adaptive: "ada-pref",
        published: &TABLE4,
    },
    PaperTable {
        id: "table_quad_paper",
        title: "The quadratic table (Appendix B, left): Ant, Pref vs Ada-Pref-Quad",
        set: "seg1",
        settings: "Table 5 hyperparameters, segment length 1",
        adaptive: "ada-pref-quad",
        published: &QUAD,
    },
];

/// How many settings the paper's grid held for `method` on `env` (Appendix C.1): epochs
/// {1, 3, 5} × lr {5e-3, 1e-3, 5e-4, 1e-4} (Hopper: lr 1e-2 only), and for an adaptive method
/// also τmax {1, 3} × ρ0 {0.1, 0.3, 0.5} (assumed the same for Ada-Pref-Quad, whose grid the
/// paper does not give).
pub fn grid_cells(env: &str, method: &str) -> usize {
    let base = 3 * if env == "hopper" { 1 } else { 4 };
    if method == Method::Pref.as_str() { base } else { base * 6 }
}

/// Draws behind [`crate::stats::best_of_k`] in the tables.
pub const SELECTION_REPS: usize = 500;

/// Timesteps over which the paper averages the reward model's accuracy (Appendix C.1).
pub const ACCURACY_WINDOW: f64 = 1_000_000.0;

/// Tasks whose seeds split into two clusters (Hopper: seeds that collapse to 4–9-step episodes,
/// seeds that hop or stand for most of the 1000-step limit): their rows report success counts.
pub const BIMODAL_TASKS: [&str; 1] = ["hopper"];

/// A seed *learns* when its final mean episode length (mean of its last 5 evaluations) is at
/// least this many steps. Fixed from the committed 3M-step Hopper runs (80 seeds over every
/// set): their final lengths fall in a cluster at 4–9 steps (the collapse), a sparse middle
/// (18–244) and a cluster from 484 to the 1000-step limit; the widest gap above the collapse is
/// 244 → 484, and 400 sits in it. Surviving 400 of 1000 steps is also what no collapsed policy
/// does. Counting "return ≥ 1500" instead would split the upper cluster (seeds that stand at
/// ~1000 for 1000 steps, seeds that hop at 1300–1600).
pub const SUCCESS_LENGTH: f64 = 400.0;

/// The `(k, n)` success count of seeds by their final lengths.
fn success_count(lengths: &std::collections::BTreeMap<u64, f64>) -> Count {
    Count::reaching(&lengths.values().copied().collect::<Vec<_>>(), SUCCESS_LENGTH)
}

/// Each seed's mean test accuracy over its stages up to `window` timesteps, by seed.
fn accuracy_by_seed(
    stages: &DataFrame,
    set: &str,
    env: &str,
    method: &str,
    window: f64,
) -> PolarsResult<Vec<f64>> {
    let d = select(stages, set, env, method)?;
    if d.height() == 0 {
        return Ok(vec![]);
    }
    let (seed, t, acc) =
        (num_column(&d, "seed")?, num_column(&d, "timesteps")?, num_column(&d, "test_accuracy")?);
    let mut by: std::collections::BTreeMap<u64, Vec<f64>> = Default::default();
    for ((s, t), a) in seed.iter().zip(&t).zip(&acc) {
        if *t <= window && !a.is_nan() {
            by.entry(*s as u64).or_default().push(*a);
        }
    }
    Ok(by.values().map(|v| mean(v)).collect())
}

/// The numeric columns of [`paper_table_frame`], in order.
pub const PAPER_TABLE_NUMERIC: [&str; 44] = [
    "seeds",
    "budget",
    "published_return",
    "published_accuracy",
    "paper_return",
    "paper_return_std",
    "held_out_return",
    "optimism",
    "accuracy_1m",
    "final_return",
    "final_ci_lo",
    "final_ci_hi",
    "final_iqm",
    "success_k",
    "success_lo",
    "success_hi",
    "published_gain",
    "paper_gain",
    "paper_gain_lo",
    "paper_gain_hi",
    "paper_gain_p",
    "paper_gain_holm",
    "paper_gain_paired_p",
    "held_out_gain",
    "final_gain",
    "final_gain_lo",
    "final_gain_hi",
    "final_gain_p",
    "final_gain_holm",
    "final_gain_paired_p",
    "poi",
    "welch_p",
    "published_accuracy_gain",
    "accuracy_gain",
    "accuracy_gain_lo",
    "accuracy_gain_hi",
    "accuracy_gain_p",
    "accuracy_gain_holm",
    "success_p",
    "grid_cells",
    "null_selection_gain",
    "paper_gain_p_se",
    "final_gain_p_se",
    "accuracy_gain_p_se",
];

/// The columns of [`PAPER_TABLE_NUMERIC`] whose p-values form a table's family (Holm), each with
/// the column its adjusted p goes to.
const FAMILY: [(&str, &str); 3] = [
    ("paper_gain_p", "paper_gain_holm"),
    ("final_gain_p", "final_gain_holm"),
    ("accuracy_gain_p", "accuracy_gain_holm"),
];

/// Rows as slices.
fn as_rows(r: &[Vec<f64>]) -> Vec<&[f64]> {
    r.iter().map(Vec::as_slice).collect()
}

/// One paper table from the curves and stages frames ([`super::rlhf_curves_frame`],
/// [`super::rlhf_stages_frame`]): a row per published row that has runs, with
/// `env`, `method`, `verdict` (adaptive rows; empty for Pref), `loop`
/// ([`super::loop_label`]) and [`PAPER_TABLE_NUMERIC`]
/// (NaN where a statistic does not apply). A task appears once both Pref and the adaptive
/// method have runs on it; an empty frame when none does.
///
/// # Errors
/// A frame without the expected columns.
pub fn paper_table_frame(
    curves: &DataFrame,
    stages: &DataFrame,
    table: &PaperTable,
) -> PolarsResult<DataFrame> {
    let (mut env, mut method, mut verdict, mut loops) = (vec![], vec![], vec![], vec![]);
    let mut num = NumColumns::new(PAPER_TABLE_NUMERIC);
    let nan = f64::NAN;
    let pref_name = Method::Pref.as_str();
    for row in table.published {
        // A task appears once both of its methods have runs.
        let Some(pref) = summarise_curves(curves, table.set, row.env, pref_name)? else {
            continue;
        };
        if summarise_curves(curves, table.set, row.env, table.adaptive)?.is_none() {
            continue;
        }
        let Some(s) = summarise_curves(curves, table.set, row.env, row.method)? else { continue };
        let adaptive = row.method != pref_name;
        let budget = num_column(&select(curves, table.set, row.env, row.method)?, "budget")?
            .into_iter()
            .fold(0.0, f64::max);
        let own: Vec<&[(f64, f64)]> = s.curves.iter().map(Vec::as_slice).collect();
        let pref_curves: Vec<&[(f64, f64)]> = pref.curves.iter().map(Vec::as_slice).collect();
        let sum = crate::stats::summarise(&own, adaptive.then_some(pref_curves.as_slice()));
        let acc = accuracy_by_seed(stages, table.set, row.env, row.method, ACCURACY_WINDOW)?;
        let own_rows = aligned_rows(&own);
        let held = held_out_max_mean(&own_rows.iter().map(Vec::as_slice).collect::<Vec<_>>());
        let paper_best = sum.paper.map_or(nan, |p| p.best);
        let bimodal = BIMODAL_TASKS.contains(&row.env);
        let lengths =
            if bimodal { final_lengths(curves, table.set, row.env, row.method)? } else { Default::default() };
        let success = bimodal.then(|| success_count(&lengths));
        let sci = success.map(|c| clopper_pearson(c, LEVEL));
        let mut cells = vec![
            s.curves.len() as f64,
            budget,
            row.ret,
            row.acc,
            paper_best,
            sum.paper.map_or(nan, |p| p.std),
            held,
            paper_best - held,
            100.0 * mean(&acc),
            sum.final_mean,
            sum.final_ci.lo,
            sum.final_ci.hi,
            sum.final_iqm,
            success.map_or(nan, |c| c.k as f64),
            sci.map_or(nan, |c| c.lo),
            sci.map_or(nan, |c| c.hi),
        ];
        let base = table.published.iter().find(|b| b.env == row.env && b.method == pref_name);
        let mut v = String::new();
        match (sum.versus, base) {
            (Some(vs), Some(base)) => {
                let pairs = s.seeds == pref.seeds;
                // Both methods' curves at the times all their seeds reached.
                let both: Vec<&[(f64, f64)]> = own.iter().chain(&pref_curves).copied().collect();
                let mut rows = aligned_rows(&both);
                let pref_rows = rows.split_off(own.len());
                let published_gain = row.ret - base.ret;
                let gain =
                    compare(&as_rows(&rows), &as_rows(&pref_rows), Claim::gain(published_gain), pairs, 11);
                let pref_held = held_out_max_mean(&pref_rows.iter().map(Vec::as_slice).collect::<Vec<_>>());
                let ada_held = held_out_max_mean(&rows.iter().map(Vec::as_slice).collect::<Vec<_>>());
                let finals = |c: &[Vec<(f64, f64)>]| -> Vec<f64> {
                    c.iter().map(|c| crate::stats::final_return(c, crate::stats::FINAL_EVALS)).collect()
                };
                let fin = compare_means(
                    &finals(&s.curves),
                    &finals(&pref.curves),
                    Claim::direction(true),
                    pairs,
                    13,
                );
                let acc_pref = accuracy_by_seed(stages, table.set, row.env, pref_name, ACCURACY_WINDOW)?;
                let pct = |v: &[f64]| v.iter().map(|a| 100.0 * a).collect::<Vec<_>>();
                let (a, b) = (pct(&acc), pct(&acc_pref));
                let accuracy = if a.is_empty() || b.is_empty() {
                    crate::stats::Comparison::NONE
                } else {
                    let claim = Claim::gain(row.acc - base.acc);
                    // Stage accuracies pair by seed only where both methods have every seed.
                    compare_means(&a, &b, claim, false, 15)
                };
                let success_p = if bimodal {
                    let p = final_lengths(curves, table.set, row.env, pref_name)?;
                    fisher_exact(success_count(&lengths), success_count(&p))
                } else {
                    nan
                };
                // What the larger grid alone adds to the headline gain, if settings were
                // exchangeable with ours: each side's best of its grid minus its best of one.
                let lift = |c: &[Vec<(f64, f64)>], k: usize, seed: u64| {
                    let r: Vec<&[(f64, f64)]> = c.iter().map(Vec::as_slice).collect();
                    crate::stats::best_of_k(&r, k, SELECTION_REPS, seed)
                        - crate::stats::best_of_k(&r, 1, SELECTION_REPS, seed + 1)
                };
                let null_gain = lift(&s.curves, grid_cells(row.env, row.method), 31)
                    - lift(&pref.curves, grid_cells(row.env, pref_name), 33);
                v = gain.verdict.as_str().to_string();
                cells.extend([
                    published_gain,
                    gain.diff,
                    gain.ci.lo,
                    gain.ci.hi,
                    gain.p,
                    nan,
                    gain.paired_p,
                    ada_held - pref_held,
                    fin.diff,
                    fin.ci.lo,
                    fin.ci.hi,
                    fin.p,
                    nan,
                    fin.paired_p,
                    vs.poi,
                    vs.welch.p,
                    row.acc - base.acc,
                    accuracy.diff,
                    accuracy.ci.lo,
                    accuracy.ci.hi,
                    accuracy.p,
                    nan,
                    success_p,
                    grid_cells(row.env, row.method) as f64,
                    null_gain,
                    gain.p_se,
                    fin.p_se,
                    accuracy.p_se,
                ]);
            }
            _ => cells.extend([nan; 23].into_iter().chain([
                grid_cells(row.env, row.method) as f64,
                nan,
                nan,
                nan,
                nan,
            ])),
        }
        env.push(row.env.to_string());
        method.push(row.method.to_string());
        loops.push(super::distinct(&select(curves, table.set, row.env, row.method)?, "loop").join(", "));
        verdict.push(v);
        num.push(cells);
    }
    // Holm over every permutation test of the table.
    num.adjust_family(&FAMILY, holm);
    let mut cols = vec![
        Column::new("env".into(), env),
        Column::new("method".into(), method),
        Column::new("verdict".into(), verdict),
        Column::new("loop".into(), loops),
    ];
    cols.extend(num.into_columns());
    DataFrame::new_infer_height(cols)
}

/// How many p-values a paper-table frame's family holds (for captions).
///
/// # Errors
/// A frame without the expected columns.
pub fn family_size(f: &DataFrame) -> PolarsResult<usize> {
    let mut n = 0;
    for (p, _) in FAMILY {
        n += num_column(f, p)?.iter().filter(|x| !x.is_nan()).count();
    }
    Ok(n)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn published_tables_pair_every_adaptive_row_with_a_pref_row() {
        for t in PAPER_TABLES {
            for r in t.published {
                assert!(t.published.iter().any(|b| b.env == r.env && b.method == "pref"), "{}", t.id);
                assert!(r.method == "pref" || r.method == t.adaptive, "{}: {}", t.id, r.method);
            }
        }
        // Spot checks against SPEC §2 and the paper's Tables 3–4.
        assert_eq!(TABLE1[3], p("ant", "ada-pref", 3177.11, 85.48));
        assert_eq!(TABLE4[5].ret, 1025.74);
    }
}
