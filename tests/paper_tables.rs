//! The paper's tables and τ claims from hand-made frames whose answers are known: the paper's
//! statistic and the first-1M accuracy are recomputed here by hand, the published numbers sit
//! beside them, and each verdict follows from an interval that clearly clears its threshold.

use adapref::analysis::paper_tables::{PAPER_TABLES, paper_table_frame};
use adapref::analysis::tau_claims::tau_claims_frame;
use adapref::figures::tables::paper::paper_table_doc;
use adapref::figures::tables::tau_claims::tau_claims_table;
use polars::prelude::*;

mod common;
use common::stack;

fn tags(set: &str, env: &str, method: &str, seed: u64, rows: usize) -> Vec<Column> {
    vec![
        Column::new("set".into(), vec![set; rows]),
        Column::new("env".into(), vec![env; rows]),
        Column::new("method".into(), vec![method; rows]),
        Column::new("seed".into(), vec![seed; rows]),
        Column::new("rho0".into(), vec![0.1; rows]),
        Column::new("tau0".into(), vec![0.1; rows]),
        Column::new("tau_max".into(), vec![1.0; rows]),
        Column::new("budget".into(), vec![2_000_000u64; rows]),
        Column::new("loop".into(), vec!["authors"; rows]),
    ]
}

/// Return of `method`'s seed `s` at `t`: `base + 10 s + t / 10⁴`, peaking at the last
/// evaluation (2M); Ada-Pref is Pref + 500.
fn ret(method: &str, s: u64, t: f64) -> f64 {
    (if method == "pref" { 1000.0 } else { 1500.0 }) + 10.0 * s as f64 + t / 1e4
}

fn frames() -> (DataFrame, DataFrame) {
    let (mut curves, mut stages) = (vec![], vec![]);
    for method in ["pref", "ada-pref"] {
        for seed in 0..5u64 {
            let t: Vec<f64> = (1..=20).map(|k| 100_000.0 * k as f64).collect();
            let r: Vec<f64> = t.iter().map(|&t| ret(method, seed, t)).collect();
            let mut c = tags("seg1", "ant", method, seed, t.len());
            c.push(Column::new("timesteps".into(), t));
            c.push(Column::new("mean_return".into(), r));
            curves.push(DataFrame::new_infer_height(c).unwrap());
            // Accuracy at 0.5M and 1M count; the stage at 1.5M (0.1) is past the window.
            let a = if method == "pref" { [0.8, 0.9, 0.1] } else { [0.85, 0.95, 0.1] };
            let mut s = tags("seg1", "ant", method, seed, 3);
            s.push(Column::new("timesteps".into(), vec![500_000.0, 1_000_000.0, 1_500_000.0]));
            s.push(Column::new("test_accuracy".into(), a.to_vec()));
            stages.push(DataFrame::new_infer_height(s).unwrap());
        }
    }
    (stack(curves), stack(stages))
}

#[test]
fn table1_puts_the_papers_statistic_and_first_million_accuracy_beside_the_published_numbers() {
    let (curves, stages) = frames();
    let t1 = &PAPER_TABLES[0];
    let f = paper_table_frame(&curves, &stages, t1).unwrap();
    assert_eq!(f.height(), 2, "only Ant has runs");
    let col = |c: &str| -> Vec<f64> {
        f.column(c).unwrap().cast(&DataType::Float64).unwrap().f64().unwrap().into_no_null_iter().collect()
    };
    // The paper's statistic by hand: the seed mean at 2M, 1000 + 10·mean(0..5) + 200.
    let pref_best = 1000.0 + 20.0 + 200.0;
    assert_eq!(col("paper_return"), [pref_best, pref_best + 500.0]);
    assert_eq!(col("published_return"), [2917.81, 3177.11]);
    assert_eq!(col("published_accuracy"), [85.57, 85.48]);
    let acc = col("accuracy_1m");
    assert!((acc[0] - 85.0).abs() < 1e-9 && (acc[1] - 90.0).abs() < 1e-9, "{acc:?}");
    assert_eq!(col("seeds"), [5.0, 5.0]);
    assert_eq!(col("budget"), [2e6, 2e6]);
    // The adaptive row: gains with intervals that clear 0.
    let (gain, lo, pg) = (col("paper_gain")[1], col("paper_gain_lo")[1], col("published_gain")[1]);
    assert!((gain - 500.0).abs() < 1e-9 && lo > 400.0, "{gain} {lo}");
    assert!((pg - (3177.11 - 2917.81)).abs() < 1e-9);
    assert!((col("final_gain")[1] - 500.0).abs() < 1e-9);
    assert!((col("accuracy_gain")[1] - 5.0).abs() < 1e-9);
    assert_eq!(col("poi")[1], 1.0);
    assert!(col("paper_gain")[0].is_nan(), "no gain on the Pref row");
    // The paper chose Pref's Ant row from 12 settings and Ada-Pref's from 72: with seeds spread
    // over 0–40, picking the best of more settings lifts a headline by at most the spread's
    // upper half (20), and more for the larger grid.
    assert_eq!(col("grid_cells"), [12.0, 72.0]);
    let null = col("null_selection_gain")[1];
    assert!(null > 0.0 && null <= 20.0, "{null}");
    // Every Ada-Pref seed beats every Pref seed by 500: of the C(10, 5) = 252 label splits only
    // the observed one and its mirror reach |ΔR̂|, so p = 2/252; of the 2⁵ sign flips of the five
    // seed pairs, 2 of 32. Holm over the table's three tests: 3 · 2/252.
    let p = 2.0 / 252.0;
    assert!((col("paper_gain_p")[1] - p).abs() < 1e-12 && (col("final_gain_p")[1] - p).abs() < 1e-12);
    assert!((col("accuracy_gain_p")[1] - p).abs() < 1e-12);
    assert!((col("paper_gain_paired_p")[1] - 2.0 / 32.0).abs() < 1e-12);
    assert!((col("paper_gain_holm")[1] - 3.0 * p).abs() < 1e-12);
    // The inverted interval of a constant shift of 500: the shifts the test does not reject lie
    // strictly around 500 and exclude 0.
    let (lo, hi) = (col("paper_gain_lo")[1], col("paper_gain_hi")[1]);
    assert!(lo > 400.0 && lo < 500.0 && hi > 500.0 && hi < 600.0, "[{lo}, {hi}]");
    // Every seed peaks at its last evaluation: the time chosen on half the seeds is the right
    // one, so the held-out estimate is the paper's statistic and its optimism 0.
    assert!(col("optimism").iter().all(|o| o.abs() < 1e-9), "{:?}", col("optimism"));
    assert!(col("held_out_gain")[1] - 500.0 < 1e-9);
    // Ant's seeds are not bimodal: no success counts.
    assert!(col("success_k").iter().all(|k| k.is_nan()));
    let verdict = adapref::store::str_column(&f, "verdict").unwrap();
    assert_eq!(verdict, ["", "reproduced"]);
    let doc = paper_table_doc(t1, &f, std::path::Path::new("data/paper")).unwrap().markdown();
    assert!(
        doc.contains("2917.81")
            && doc.contains("| reproduced |")
            && doc.contains("loop: authors), 5 seeds per method, 2M"),
        "{doc}"
    );
    // The quadratic table needs Ada-Pref-Quad beside Pref: no rows without it.
    assert_eq!(paper_table_frame(&curves, &stages, &PAPER_TABLES[4]).unwrap().height(), 0);
    // Table 2 reads another set: nothing here.
    assert_eq!(paper_table_frame(&curves, &stages, &PAPER_TABLES[1]).unwrap().height(), 0);
}

#[test]
fn a_gain_below_the_published_one_is_not_reproduced() {
    let (mut curves, stages) = frames();
    // Ada-Pref = Pref + 50 + noise across seeds: its interval holds 0 but not the paper's +259.
    let m = adapref::store::str_column(&curves, "method")
        .unwrap()
        .iter()
        .map(|m| m == "ada-pref")
        .collect::<Vec<_>>();
    let s = curves.column("seed").unwrap().u64().unwrap().into_no_null_iter().collect::<Vec<_>>();
    let r = curves.column("mean_return").unwrap().f64().unwrap().into_no_null_iter().collect::<Vec<_>>();
    let shifted: Vec<f64> = (0..r.len())
        .map(
            |i| if m[i] { r[i] - 450.0 + [-60.0, 60.0, -30.0, 30.0, 0.0][s[i] as usize] * 3.0 } else { r[i] },
        )
        .collect();
    curves.with_column(Column::new("mean_return".into(), shifted)).unwrap();
    let f = paper_table_frame(&curves, &stages, &PAPER_TABLES[0]).unwrap();
    let get = |c: &str| f.column(c).unwrap().f64().unwrap().get(1).unwrap();
    assert!(get("paper_gain_lo") < 0.0 && get("paper_gain_hi") < get("published_gain"), "{f}");
    assert_eq!(f.column("verdict").unwrap().str().unwrap().get(1), Some("not reproduced"));
}

#[test]
fn hopper_rows_count_the_seeds_that_learn_with_exact_intervals_and_fishers_test() {
    // Pref: seeds 0 and 1 hop (episodes of 900 steps at the end), 2–4 collapse to 5 steps;
    // Ada-Pref: all five hop. Returns follow the lengths.
    let mut curves = vec![];
    for method in ["pref", "ada-pref"] {
        for seed in 0..5u64 {
            let learns = method == "ada-pref" || seed < 2;
            let t: Vec<f64> = (1..=10).map(|k| 100_000.0 * k as f64).collect();
            let len: Vec<f64> = t.iter().map(|_| if learns { 900.0 } else { 5.0 }).collect();
            let r: Vec<f64> = len.iter().map(|l| 2.0 * l + seed as f64).collect();
            let mut c = tags("seg1", "hopper", method, seed, t.len());
            c.push(Column::new("timesteps".into(), t));
            c.push(Column::new("mean_return".into(), r));
            c.push(Column::new("mean_length".into(), len));
            curves.push(DataFrame::new_infer_height(c).unwrap());
        }
    }
    let curves = stack(curves);
    let mut stages = vec![];
    for method in ["pref", "ada-pref"] {
        for seed in 0..5u64 {
            let mut s = tags("seg1", "hopper", method, seed, 1);
            s.push(Column::new("timesteps".into(), vec![500_000.0]));
            s.push(Column::new("test_accuracy".into(), vec![0.9]));
            stages.push(DataFrame::new_infer_height(s).unwrap());
        }
    }
    let stages = stack(stages);
    let f = paper_table_frame(&curves, &stages, &PAPER_TABLES[0]).unwrap();
    let get = |c: &str| -> Vec<f64> {
        f.column(c).unwrap().cast(&DataType::Float64).unwrap().f64().unwrap().into_no_null_iter().collect()
    };
    assert_eq!(get("success_k"), [2.0, 5.0]);
    // scipy.stats.binomtest(2, 5).proportion_ci() = (0.05274495052631566, 0.8533672003653274);
    // binomtest(5, 5): (0.47817624989501856, 1.0).
    let (lo, hi) = (get("success_lo"), get("success_hi"));
    assert!(
        (lo[0] - 0.052_744_950_526_315_66).abs() < 1e-9 && (hi[0] - 0.853_367_200_365_327_4).abs() < 1e-9
    );
    assert!((lo[1] - 0.478_176_249_895_018_56).abs() < 1e-9 && hi[1] == 1.0);
    // scipy.stats.fisher_exact([[5, 0], [2, 3]]).pvalue = 0.16666666666666666.
    assert!((get("success_p")[1] - 1.0 / 6.0).abs() < 1e-9, "{f}");
    let doc = paper_table_doc(&PAPER_TABLES[0], &f, std::path::Path::new("data/paper")).unwrap().markdown();
    assert!(doc.contains("| 2 of 5 [5%, 85%] |") && doc.contains("| 5 of 5 [48%, 100%] |"), "{doc}");
}

/// Pairs of one seed: true differences 1..=100; Pref's learned gap is linear in them, the
/// adaptive one's quadratic (relatively smaller on weak pairs, larger on strong ones); τ
/// rises with strength: τ0 on the weakest 20, τmax on the strongest 40.
fn pairs(seed: u64) -> Vec<DataFrame> {
    let t: Vec<f32> = (1..=100).map(|k| k as f32).collect();
    let mut out = vec![];
    for method in ["pref", "ada-pref"] {
        let learned: Vec<f32> = t.iter().map(|&d| if method == "pref" { d } else { d * d / 100.0 }).collect();
        let tau: Vec<f32> = t
            .iter()
            .map(|&d| {
                if method == "pref" {
                    f32::NAN
                } else if d <= 20.0 {
                    0.1
                } else if d > 60.0 {
                    1.0
                } else {
                    d / 100.0
                }
            })
            .collect();
        let mut c = tags("seg1", "ant", method, seed, t.len());
        c.push(Column::new("true_diff".into(), t.clone()));
        c.push(Column::new("learned_diff".into(), learned));
        // τ* as the solver would have it, except on the 10 pairs of 41..=50, where the solver
        // stopped 0.2 short of it (more than 1% of τmax − τ0 = 0.9).
        let exact: Vec<f32> =
            t.iter().zip(&tau).map(|(&d, &x)| if (41.0..=50.0).contains(&d) { x + 0.2 } else { x }).collect();
        c.push(Column::new("tau".into(), tau));
        c.push(Column::new("tau_exact".into(), exact));
        out.push(DataFrame::new_infer_height(c).unwrap());
    }
    out
}

/// The four seeds of [`pairs`], each frame first passed with its method to `change`, stacked.
fn pairs_changed(mut change: impl FnMut(&str, &mut DataFrame)) -> DataFrame {
    stack(
        (0..4)
            .flat_map(pairs)
            .map(|mut d| {
                let m = d.column("method").unwrap().str().unwrap().get(0).unwrap().to_string();
                change(&m, &mut d);
                d
            })
            .collect(),
    )
}

/// A float column of one frame of [`pairs`].
fn f32s(d: &DataFrame, c: &str) -> Vec<f32> {
    d.column(c).unwrap().f32().unwrap().into_no_null_iter().collect()
}

#[test]
fn tau_claims_measure_the_bound_shares_the_rise_with_strength_and_the_relative_gaps() {
    let df = stack((0..4).flat_map(pairs).collect());
    let f = tau_claims_frame(&df, "seg1").unwrap();
    assert_eq!(f.height(), 1);
    let g = |c: &str| f.column(c).unwrap().f64().unwrap().get(0).unwrap();
    assert!((g("at_tau0") - 0.20).abs() < 1e-9 && (g("at_tau_max") - 0.40).abs() < 1e-9);
    assert_eq!((g("paper_at_tau0"), g("paper_at_tau_max")), (0.10, 0.60));
    // Bin means of τ: 0.1, 0.305, 0.505, 1, 1: ranks 1, 2, 3, 4.5, 4.5, so ρ = 9.5 / √95, and
    // no seed is strictly increasing (the top two bins tie at τmax).
    assert!((g("spearman") - 9.5 / 95f64.sqrt()).abs() < 1e-9, "{}", g("spearman"));
    assert_eq!(g("increasing_seeds"), 0.0);
    assert!((g("tau_weakest") - 0.1).abs() < 1e-6 && (g("tau_strongest") - 1.0).abs() < 1e-6);
    // Relative gaps: Pref 10.5 / 50.5 and 90.5 / 50.5; adaptive 1.435 / 33.835 and 82.235 / 33.835.
    let weak = 1.435 / 33.835 - 10.5 / 50.5;
    let strong = 82.235 / 33.835 - 90.5 / 50.5;
    assert!((g("rel_gap_weak_diff") - weak).abs() < 1e-5, "{}", g("rel_gap_weak_diff"));
    assert!((g("rel_gap_strong_diff") - strong).abs() < 1e-5, "{}", g("rel_gap_strong_diff"));
    assert!((g("gap_strong_pref") - 90.5).abs() < 1e-4 && (g("gap_weak_ada") - 1.435).abs() < 1e-4);
    // The solver's fit: 10 of 100 pairs 0.2 off τ*, so a mean gap of 0.02 and 10% off.
    assert!((g("solver_gap") - 0.02).abs() < 1e-6 && (g("solver_off") - 0.10).abs() < 1e-9, "{f}");
    assert!((g("solver_off_max") - 0.10).abs() < 1e-9);
    // τ spans its whole range across the bins (0.1 to 1).
    assert!((g("tau_spread") - 1.0).abs() < 1e-6, "{}", g("tau_spread"));
    let verdicts = |c: &str| f.column(c).unwrap().str().unwrap().get(0).unwrap().to_string();
    assert_eq!(
        (verdicts("tau_verdict"), verdicts("gap_verdict")),
        ("reproduced".into(), "reproduced".into())
    );
    // Swap the two methods' gaps: the gap claim reverses.
    let swapped = pairs_changed(|m, d| {
        let l: Vec<f32> =
            f32s(d, "true_diff").iter().map(|&x| if m == "pref" { x * x / 100.0 } else { x }).collect();
        d.with_column(Column::new("learned_diff".into(), l)).unwrap();
    });
    let f = tau_claims_frame(&swapped, "seg1").unwrap();
    assert_eq!(f.column("gap_verdict").unwrap().str().unwrap().get(0), Some("reversed"));
    assert!(tau_claims_table(&f).unwrap().markdown().contains("| reversed |"));
}

#[test]
fn a_tau_pinned_at_tau0_is_flat_in_strength_though_its_ranks_rise() {
    // τ at τ0 on every pair but the strongest, 0.005 above it: every seed's bin means are
    // 0.1, 0.1, 0.1, 0.1, 0.10025, so ρ = 0.71 on each seed (an interval above 0), for a spread
    // of 0.00025 / 0.9 of the τ range.
    let df = pairs_changed(|m, d| {
        if m == "ada-pref" {
            let tau: Vec<f32> =
                f32s(d, "true_diff").iter().map(|&x| if x == 100.0 { 0.105 } else { 0.1 }).collect();
            for c in ["tau", "tau_exact"] {
                d.with_column(Column::new(c.into(), tau.clone())).unwrap();
            }
        }
    });
    let f = tau_claims_frame(&df, "seg1").unwrap();
    let g = |c: &str| f.column(c).unwrap().f64().unwrap().get(0).unwrap();
    assert!((g("spearman") - 0.5f64.sqrt()).abs() < 1e-9 && g("spearman_lo") > 0.0, "{f}");
    assert!((g("tau_spread") - 0.00025 / 0.9).abs() < 1e-6, "{}", g("tau_spread"));
    assert_eq!(f.column("tau_verdict").unwrap().str().unwrap().get(0), Some("flat"));
    assert!(
        tau_claims_table(&f)
            .unwrap()
            .markdown()
            .contains("| 0.0% | +0.71 [+0.71, +0.71] | <0.001 (<0.001) | 0 of 4 | flat |")
    );
}

#[test]
fn the_quadratic_form_has_no_share_at_tau_max_and_its_own_tau_range() {
    // The same pairs labelled Ada-Pref-Quad: no τmax, so no share at it; τ0's share stands.
    let df = pairs_changed(|m, d| {
        if m == "ada-pref" {
            d.with_column(Column::new("method".into(), vec!["ada-pref-quad"; d.height()])).unwrap();
            // Unbounded above: the strongest 40 pairs reach τ = τ* = 30.
            for c in ["tau", "tau_exact"] {
                let lifted: Vec<f32> = f32s(d, c).iter().map(|&t| if t == 1.0 { 30.0 } else { t }).collect();
                d.with_column(Column::new(c.into(), lifted)).unwrap();
            }
        }
    });
    let f = tau_claims_frame(&df, "seg1").unwrap();
    assert_eq!(f.column("method").unwrap().str().unwrap().get(0), Some("ada-pref-quad"));
    let g = |c: &str| f.column(c).unwrap().f64().unwrap().get(0).unwrap();
    assert!(g("at_tau_max").is_nan() && (g("at_tau0") - 0.20).abs() < 1e-9, "{f}");
    // Its τ range is the largest τ* less τ0 (29.9, not τmax − τ0 = 0.9): the 10 pairs 0.2 off τ*
    // are within 1% of it, so none counts as off; the mean distance is unchanged.
    assert!(g("solver_off") == 0.0 && (g("solver_gap") - 0.02).abs() < 1e-6, "{f}");
    assert!(
        tau_claims_table(&f)
            .unwrap()
            .markdown()
            .contains("| ant | Ada-Pref-Quad | 4 | 20.0% [20.0, 20.0] | – | – |")
    );
}
