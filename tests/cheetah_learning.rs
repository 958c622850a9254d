//! HalfCheetah's learner comparison (issue 31): adapref PPO's and SB3's finals on the same env are
//! read from their run files, compared by the house's permutation test, and called equivalent
//! only by two one-sided tests with the margin fixed in code.

use adapref::analysis::cheetah_learning::{
    MARGIN, cheetah_comparison_frame, cheetah_learning_frame, cheetah_stacks_frame,
};
use adapref::ppo::FinalEval;
use adapref::stats::{Claim, compare_means, mean};
use adapref::store::{num_column, str_column};

fn study(dir: &std::path::Path, ours: &[f64], sb3: &[f64]) {
    for (s, &r) in ours.iter().enumerate() {
        let run = dir.join(format!("adapref-half-cheetah-s{s}"));
        std::fs::create_dir_all(&run).unwrap();
        let f = FinalEval {
            timesteps: 301_056,
            seed: 7,
            lengths: vec![1000; 2],
            returns: vec![r - 3.0, r + 3.0],
            mean_return: r,
        };
        let path = run.join("final_eval.json");
        std::fs::write(&path, serde_json::to_string(&f).unwrap()).unwrap();
        adapref::store::mark_done(&run, &[path]).unwrap();
    }
    for (s, &r) in sb3.iter().enumerate() {
        let v = serde_json::json!({"env": "half-cheetah", "seed": s, "timesteps": 300000, "evaluations": [],
            "final": {"returns": [r - 10.0, r + 10.0], "lengths": [1000, 1000], "mean_return": r}});
        std::fs::write(dir.join(format!("sb3-adapref-half-cheetah-s{s}.json")), v.to_string()).unwrap();
    }
}

#[test]
fn sb3_minus_adapref_is_the_permutation_test_on_the_finals_read() {
    let dir = tempfile::tempdir().unwrap();
    let ours: Vec<f64> = (0..16).map(|i| 700.0 + 15.0 * f64::from(i)).collect();
    let sb3 = [1100.0, 1180.0, 1050.0, 1240.0, 1120.0, 1160.0, 1090.0, 1200.0];
    study(dir.path(), &ours, &sb3);
    // Another task's run in the folder is not HalfCheetah's.
    std::fs::create_dir_all(dir.path().join("adapref-hopper-s0")).unwrap();
    let runs = cheetah_learning_frame(dir.path()).unwrap();
    assert_eq!(runs.height(), 24);
    assert_eq!(num_column(&runs, "final_return").unwrap()[..16], ours[..]);

    let stacks = cheetah_stacks_frame(&runs).unwrap();
    assert_eq!(num_column(&stacks, "seeds").unwrap(), [16.0, 8.0]);
    assert_eq!(num_column(&stacks, "mean").unwrap()[1], mean(&sb3));

    let c = cheetah_comparison_frame(&runs).unwrap();
    let want = compare_means(&sb3, &ours, Claim::direction(true), false, 63);
    assert_eq!(num_column(&c, "diff").unwrap()[0], want.diff);
    assert_eq!(num_column(&c, "p").unwrap()[0], want.p);
    assert!(want.p < 0.05, "{}", want.p);
    assert_eq!(str_column(&c, "verdict").unwrap()[0], "differs (SB3 higher)");
    assert_eq!(num_column(&c, "margin").unwrap()[0], MARGIN * mean(&sb3));
}

#[test]
fn equal_levels_are_equivalent_only_when_the_spread_allows_it() {
    let tight: Vec<f64> = (0..16).map(|i| 1000.0 + f64::from(i % 4)).collect();
    let dir = tempfile::tempdir().unwrap();
    study(dir.path(), &tight, &tight[..8]);
    let c = cheetah_comparison_frame(&cheetah_learning_frame(dir.path()).unwrap()).unwrap();
    assert_eq!(str_column(&c, "verdict").unwrap()[0], "equivalent within ±100");

    let wide: Vec<f64> = (0..16).map(|i| 400.0 + 100.0 * f64::from(i % 12)).collect();
    let dir = tempfile::tempdir().unwrap();
    study(dir.path(), &wide, &wide[..8]);
    let c = cheetah_comparison_frame(&cheetah_learning_frame(dir.path()).unwrap()).unwrap();
    assert_eq!(str_column(&c, "verdict").unwrap()[0], "undecided at this n");
}

#[test]
fn a_study_without_sb3_runs_says_so() {
    let dir = tempfile::tempdir().unwrap();
    study(dir.path(), &[900.0, 950.0], &[]);
    let c = cheetah_comparison_frame(&cheetah_learning_frame(dir.path()).unwrap()).unwrap();
    assert_eq!(str_column(&c, "verdict").unwrap()[0], "no runs yet");
    assert!(num_column(&c, "margin").unwrap()[0].is_nan());
}

#[test]
fn adapref_parity_writes_the_cheetah_table_and_the_notebook_shows_the_same() {
    let learning = tempfile::tempdir().unwrap();
    let dir = learning.path().join("cheetah");
    std::fs::create_dir_all(&dir).unwrap();
    study(&dir, &[900.0, 950.0, 1000.0, 1050.0], &[1500.0, 1550.0, 1600.0]);
    let out = tempfile::tempdir().unwrap();
    let outputs = adapref::figures::Outputs {
        data_dir: out.path().join("data"),
        figure_dir: out.path().join("figures"),
    };
    let files = adapref::figures::learning_parity::write_learning_parity(&outputs, learning.path()).unwrap();
    // Only the study whose folder exists is drawn: its two frames and its table (markdown, html).
    assert_eq!(files.len(), 4, "{files:?}");
    assert!(files.iter().all(|f| f.to_string_lossy().contains("parity_cheetah")), "{files:?}");
    let md = std::fs::read_to_string(out.path().join("figures/table_parity_cheetah.md")).unwrap();
    assert!(md.contains("SB3 − adapref PPO: +575 ["), "{md}");
    assert!(md.contains("| adapref PPO | 4 | 975 ["), "{md}");
    let table =
        adapref::store::read_parquet(&out.path().join("data/table_parity_cheetah.parquet")).unwrap().0;
    assert_eq!(num_column(&table, "diff").unwrap()[0], 575.0);

    let doc = adapref::figures::learning_parity::learning_parity_doc(learning.path()).unwrap().markdown();
    assert!(doc.contains("PPO's level on HalfCheetah") && doc.contains("SB3 − adapref PPO: +575 ["), "{doc}");
    assert!(!doc.contains("hop"), "{doc}");
}
