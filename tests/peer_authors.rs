//! The authors' code beside ours: their converted runs are read with the budget and tags their
//! provenance states, ours are cut at the same budget, and a verdict needs a test: `differs`
//! only where the permutation test rejects, `equivalent` only where both one-sided tests do, and
//! a difference the seeds cannot decide is `undecided`, never agreement.

use adapref::analysis::peer_authors::{EQUIVALENCE_MARGIN, authors_curves_frame, peer_frame};
use adapref::figures::tables::peer_authors::peer_doc;
use adapref::store::str_column;
use polars::prelude::*;

mod common;
use common::stack;

/// An authors' PyBullet run under `root/rlhf/<set>/` with evaluations `returns` at 10k, 20k, …
fn authors_run(root: &std::path::Path, set: &str, env: &str, method: &str, seed: u64, returns: &[f64]) {
    common::authors_run(root, "rlhf", set, (env, method, seed), returns, f64::NAN, &[]);
}

/// Our curves for `method` on HalfCheetah in set `seg1` ([`common::ours_curves`]).
fn ours(method: &str, base: f64) -> DataFrame {
    common::ours_curves("seg1", method, base)
}

#[test]
fn verdicts_need_a_test_and_our_runs_are_cut_at_the_authors_budget() {
    let root = tempfile::tempdir().unwrap();
    // The authors: Pref at 1000 + 10 s, Ada-Pref at 1500 + 10 s, 10 evaluations (100k steps).
    for seed in 0..5u64 {
        authors_run(root.path(), "100k", "half-cheetah", "pref", seed, &[1000.0 + 10.0 * seed as f64; 10]);
        authors_run(
            root.path(),
            "100k",
            "half-cheetah",
            "ada-pref",
            seed,
            &[1500.0 + 10.0 * seed as f64; 10],
        );
    }
    let authors = authors_curves_frame(root.path()).unwrap();
    assert_eq!(authors.height(), 100);
    // Ours: Pref exactly the authors' (equivalent), Ada-Pref 500 lower (differs).
    let ours = stack(vec![ours("pref", 1000.0), ours("ada-pref", 1000.0)]);
    let f = peer_frame(&authors, &ours, "100k").unwrap();
    let col = |c: &str| -> Vec<f64> { f.column(c).unwrap().f64().unwrap().into_no_null_iter().collect() };
    assert_eq!(col("budget"), [100_000.0, 100_000.0]);
    // Our evaluations past 102,400 (1e4) are outside the budget: the finals are 1020 each.
    assert_eq!(col("ours_final"), [1020.0, 1020.0]);
    assert_eq!(col("authors_final"), [1020.0, 1520.0]);
    let verdict = str_column(&f, "verdict").unwrap();
    let margin = EQUIVALENCE_MARGIN * 1020.0;
    assert_eq!(verdict[0], format!("equivalent within ±{margin:.0}"), "{f}");
    assert_eq!(verdict[1], "differs (ours lower)");
    // Each stack's own gap: +500 for the authors, 0 for ours; 5 + 5 seeds give p = 2/252.
    assert_eq!(col("authors_gap")[1], 500.0);
    assert!((col("authors_gap_p")[1] - 2.0 / 252.0).abs() < 1e-12);
    assert_eq!(col("ours_gap")[1], 0.0);
    assert!(col("authors_gap")[0].is_nan(), "no gap on the Pref row");
    let md = peer_doc(&f, "100k", root.path(), std::path::Path::new("data/paper")).unwrap().markdown();
    assert!(
        md.contains("| half-cheetah | Ada-Pref | 100k | 5, 5 |") && md.contains("differs (ours lower)"),
        "{md}"
    );
}

#[test]
fn a_difference_the_seeds_cannot_decide_is_undecided_with_what_it_rules_out() {
    let root = tempfile::tempdir().unwrap();
    // Two authors' seeds far apart: no test can reject anything, and nothing is equivalent.
    authors_run(root.path(), "100k", "half-cheetah", "pref", 0, &[500.0; 10]);
    authors_run(root.path(), "100k", "half-cheetah", "pref", 1, &[1500.0; 10]);
    let authors = authors_curves_frame(root.path()).unwrap();
    let f = peer_frame(&authors, &ours("pref", 1000.0), "100k").unwrap();
    let verdict = str_column(&f, "verdict").unwrap();
    assert_eq!(verdict[0], "undecided at this n", "{f}");
    let md = peer_doc(&f, "100k", root.path(), std::path::Path::new("data/paper")).unwrap().markdown();
    assert!(md.contains("undecided at this n"), "{md}");
}
