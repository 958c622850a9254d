//! A candidate robot model tried with our loop: each stack's runs are cut at the authors'
//! budget, the gap Ada-Pref − Pref is tested within each stack, and a change of the gap is
//! called `differs` only where its interval excludes zero.

use adapref::analysis::model_probe::{QUANTITIES, model_probe_frame};
use adapref::analysis::peer_authors::authors_curves_frame;
use adapref::analysis::peer_swap::Stack;
use adapref::figures::tables::model_probe::model_probe_doc;
use adapref::store::str_column;
use polars::prelude::*;
use std::path::Path;

mod common;
use common::stack;

/// Reward-model stages of five seeds every 10,240 steps up to 204,800, as the loaders tag them:
/// seed `s` with mean τ `tau(t)` and test accuracy `accuracy + 0.001 s`.
fn stages(set: &str, method: &str, tau: impl Fn(f64) -> f64, accuracy: f64) -> DataFrame {
    let frames = (0..5u64)
        .map(|seed| {
            let t: Vec<f64> = (1..=20).map(|k| 10_240.0 * k as f64).collect();
            let n = t.len();
            df!(
                "set" => vec![set; n],
                "env" => vec!["half-cheetah"; n],
                "method" => vec![method; n],
                "seed" => vec![seed; n],
                "tau_mean" => t.iter().map(|&t| tau(t)).collect::<Vec<f64>>(),
                "test_accuracy" => vec![accuracy + 0.001 * seed as f64; n],
                "timesteps" => t,
            )
            .unwrap()
        })
        .collect();
    stack(frames)
}

/// The three stacks at the authors' 100k budget. Returns: the authors Pref 1000 + 10 s and
/// Ada-Pref 1200 + 10 s (gap +200); the old model reversed (Ada-Pref 600: gap −400); the
/// candidate with the authors' levels. τ leaves τ0 (mean τ above 1) at 30,720 steps for the
/// authors, never within the budget for the old model, at 51,200 for the candidate. Early accuracy (100k–200k):
/// Ada-Pref leads by 0.05 for the authors and the candidate, not at all for the old model.
fn probe() -> (tempfile::TempDir, DataFrame) {
    let root = tempfile::tempdir().unwrap();
    for seed in 0..5u64 {
        for (method, base) in [("pref", 1000.0), ("ada-pref", 1200.0)] {
            let r = [base + 10.0 * seed as f64; 10];
            common::authors_run(
                root.path(),
                "rlhf",
                "100k",
                ("half-cheetah", method, seed),
                &r,
                f64::NAN,
                &[],
            );
        }
    }
    let authors = authors_curves_frame(root.path()).unwrap();
    let leaves = |at: f64| move |t: f64| if t >= at { 2.0 } else { 0.5 };
    let authors_stages = stack(vec![
        stages("100k", "pref", |_| 1.0, 0.80),
        stages("100k", "ada-pref", leaves(30_720.0), 0.85),
    ]);
    let old = stack(vec![
        common::ours_curves("seg1", "pref", 1000.0),
        common::ours_curves("seg1", "ada-pref", 600.0),
    ]);
    let old_stages =
        stack(vec![stages("seg1", "pref", |_| 1.0, 0.80), stages("seg1", "ada-pref", |_| 0.5, 0.80)]);
    let new = stack(vec![
        common::ours_curves("100k", "pref", 1000.0),
        common::ours_curves("100k", "ada-pref", 1200.0),
    ]);
    let new_stages = stack(vec![
        stages("100k", "pref", |_| 1.0, 0.80),
        stages("100k", "ada-pref", leaves(51_200.0), 0.85),
    ]);
    let f = model_probe_frame(
        Stack { curves: &authors, stages: &authors_stages, set: "100k" },
        Stack { curves: &old, stages: &old_stages, set: "seg1" },
        Stack { curves: &new, stages: &new_stages, set: "100k" },
    )
    .unwrap();
    (root, f)
}

fn col(f: &DataFrame, c: &str) -> Vec<f64> {
    f.column(c).unwrap().f64().unwrap().into_no_null_iter().collect()
}

#[test]
fn a_candidate_model_that_restores_the_authors_gap_differs_from_the_old_model_only() {
    let (root, f) = probe();
    assert_eq!(str_column(&f, "quantity").unwrap(), QUANTITIES.map(String::from));
    let col = |c: &str| col(&f, c);
    // Levels within the budget only (1e4 past it): Pref 1020 in all three stacks.
    assert_eq!(col("new")[..2], [1020.0, 1220.0]);
    assert_eq!(col("old")[..2], [1020.0, 620.0]);
    // The gaps: +200, −400, +200; 5 + 5 seeds apart give the smallest two-sided p, 2/252.
    assert_eq!(col("authors")[2], 200.0);
    assert_eq!(col("old")[2], -400.0);
    assert_eq!(col("new")[2], 200.0);
    assert!((col("gap_p_old")[2] - 2.0 / 252.0).abs() < 1e-12);
    // Its changes: +600 against the old model (an interval above 0), 0 against the authors.
    assert_eq!(col("vs_old")[2], 600.0);
    assert!(col("vs_old_lo")[2] > 0.0, "{f}");
    assert_eq!(col("vs_authors")[2], 0.0);
    assert!(col("vs_authors_lo")[2] < 0.0 && col("vs_authors_hi")[2] > 0.0);
    let (va, vo) = (str_column(&f, "vs_authors_verdict").unwrap(), str_column(&f, "vs_old_verdict").unwrap());
    assert_eq!(va[..3], ["undecided at this n", "undecided at this n", "undecided at this n"]);
    assert_eq!(vo[..3], ["undecided at this n", "differs (higher)", "differs (higher)"]);
    let md = model_probe_doc(&f, "cheetah-iterations-8", "100k", Path::new("p"), root.path(), Path::new("d"))
        .unwrap()
        .markdown();
    assert!(md.contains("| half-cheetah | Ada-Pref − Pref | 5; 5; 5 | +200 ["), "{md}");
}

#[test]
fn the_candidate_is_read_for_when_tau_leaves_tau0_and_for_the_early_accuracy_gap() {
    let (root, f) = probe();
    let col = |c: &str| col(&f, c);
    let (va, vo) = (str_column(&f, "vs_authors_verdict").unwrap(), str_column(&f, "vs_old_verdict").unwrap());
    // τ leaves τ0 at 30,720 (authors), never (the old model: our budget, the first rollout
    // boundary past 100k, 49 × 2048 = 100,352), at 51,200 (the candidate).
    assert_eq!([col("authors")[3], col("old")[3], col("new")[3]], [30_720.0, 100_352.0, 51_200.0]);
    assert_eq!([col("vs_authors")[3], col("vs_old")[3]], [20_480.0, -49_152.0]);
    assert_eq!([&*va[3], &*vo[3]], ["differs (higher)", "differs (lower)"]);
    // Early accuracy over 100k–200k, past the return's budget: gaps +0.05, 0, +0.05.
    let near = |x: f64, y: f64| (x - y).abs() < 1e-9;
    assert!(near(col("authors")[4], 0.05) && near(col("old")[4], 0.0) && near(col("new")[4], 0.05), "{f}");
    assert!(near(col("vs_old")[4], 0.05) && col("vs_old_lo")[4] > 0.0, "{f}");
    assert!(
        near(col("vs_authors")[4], 0.0) && col("vs_authors_lo")[4] < 0.0 && col("vs_authors_hi")[4] > 0.0
    );
    assert_eq!([&*va[4], &*vo[4]], ["undecided at this n", "differs (higher)"]);
    // Shown with three decimals.
    let md = model_probe_doc(&f, "cheetah-iterations-8", "100k", Path::new("p"), root.path(), Path::new("d"))
        .unwrap()
        .markdown();
    assert!(
        md.contains("| half-cheetah | early accuracy (100k–200k), Ada-Pref − Pref | 5; 5; 5 | +0.050 ["),
        "{md}"
    );
    assert!(md.contains("| 30720 ["), "{md}");
}
