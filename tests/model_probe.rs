//! A candidate robot model tried with our loop: each stack's runs are cut at the authors'
//! budget, the gap Ada-Pref − Pref is tested within each stack, and a change of the gap is
//! called `differs` only where its interval excludes zero.

use adapref::analysis::model_probe::{QUANTITIES, model_probe_frame};
use adapref::analysis::peer_authors::authors_curves_frame;
use adapref::figures::tables::model_probe::model_probe_doc;
use adapref::store::str_column;
use std::path::Path;

mod common;
use common::stack;

#[test]
fn a_candidate_model_that_restores_the_authors_gap_differs_from_the_old_model_only() {
    let root = tempfile::tempdir().unwrap();
    // The authors on PyBullet: Pref 1000 + 10 s, Ada-Pref 1200 + 10 s (gap +200), 100k steps.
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
    // The old model reversed (Ada-Pref 600: gap −400); the candidate has the authors' levels.
    let old = stack(vec![
        common::ours_curves("seg1", "pref", 1000.0),
        common::ours_curves("seg1", "ada-pref", 600.0),
    ]);
    let new = stack(vec![
        common::ours_curves("100k", "pref", 1000.0),
        common::ours_curves("100k", "ada-pref", 1200.0),
    ]);
    let f = model_probe_frame(&authors, &old, &new, "100k").unwrap();
    assert_eq!(str_column(&f, "quantity").unwrap(), QUANTITIES.map(String::from));
    let col = |c: &str| -> Vec<f64> { f.column(c).unwrap().f64().unwrap().into_no_null_iter().collect() };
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
    assert_eq!(va, ["undecided at this n", "undecided at this n", "undecided at this n"]);
    assert_eq!(vo, ["undecided at this n", "differs (higher)", "differs (higher)"]);
    let md = model_probe_doc(&f, "cheetah-iterations-8", "100k", Path::new("p"), root.path(), Path::new("d"))
        .unwrap()
        .markdown();
    assert!(md.contains("| half-cheetah | Ada-Pref − Pref | 5; 5; 5 | +200 ["), "{md}");
}
