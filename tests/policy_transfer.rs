//! Trained policies moved between the simulators (issue 31's Ant placement): the cross-evaluation
//! files of `benches/pybullet/cross_eval.py` are read per policy and simulator, and "retained" is
//! always the other simulator's return over the one the policy was trained on.

use adapref::analysis::policy_transfer::{transfer_frame, transfer_table_frame};
use adapref::store::{num_column, str_column};

/// A cross-evaluation file as `cross_eval.py` writes it: `(policy, engine, mean return)` rows.
fn cross_eval(dir: &std::path::Path, name: &str, task: &str, rows: &[(&str, &str, f64)]) {
    let rows: Vec<_> = rows
        .iter()
        .map(|&(policy, engine, r)| {
            serde_json::json!({"policy": policy, "engine": engine, "returns": [r - 1.0, r + 1.0],
                "lengths": [1000, 1000], "mean_return": r})
        })
        .collect();
    let v = serde_json::json!({"task": task, "episodes": 2, "seed": 3000, "rows": rows, "versions": {}});
    std::fs::write(dir.join(name), v.to_string()).unwrap();
}

#[test]
fn retained_is_the_other_simulators_return_over_the_training_ones() {
    let dir = tempfile::tempdir().unwrap();
    cross_eval(
        dir.path(),
        "ant-mixed.json",
        "ant",
        &[
            ("../../data/x/sb3-pybullet-ant-s2.policy.pt", "adapref", 1500.0),
            ("../../data/x/sb3-pybullet-ant-s2.policy.pt", "pybullet", 3000.0),
            ("../../data/x/adapref-ant-s0/policy.json", "pybullet-16", 2000.0),
            ("../../data/x/adapref-ant-s0/policy.json", "pybullet", 1000.0),
            ("../../data/x/adapref-ant-s0/policy.json", "adapref", 2500.0),
        ],
    );
    // gait_terms.py's files sit in the same folder and are not cross-evaluations.
    std::fs::write(dir.path().join("ant-x-terms-pybullet.json"), "{\"rows\": 3}").unwrap();
    let runs = transfer_frame(dir.path()).unwrap();
    assert_eq!(runs.height(), 5);
    // Sorted by stack, seed, then adapref, pybullet, pybullet-16.
    assert_eq!(
        str_column(&runs, "engine").unwrap(),
        ["adapref", "pybullet", "pybullet-16", "adapref", "pybullet"]
    );
    assert_eq!(str_column(&runs, "trained_on").unwrap()[3], "pybullet");

    let t = transfer_table_frame(&runs).unwrap();
    assert_eq!(str_column(&t, "stack").unwrap(), ["adapref", "sb3-pybullet"]);
    assert_eq!(num_column(&t, "seed").unwrap(), [0.0, 2.0]);
    assert_eq!(num_column(&t, "return_pybullet-16").unwrap()[0], 2000.0);
    assert!(num_column(&t, "return_pybullet-16").unwrap()[1].is_nan());
    // adapref's policy keeps 1000 / 2500 on PyBullet; PyBullet's keeps 1500 / 3000 on adapref's.
    assert_eq!(num_column(&t, "retained").unwrap(), [0.4, 0.5]);
}

#[test]
fn a_policy_not_named_by_its_run_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    cross_eval(dir.path(), "ant-odd.json", "ant", &[("weights/final.pt", "pybullet", 10.0)]);
    let e = transfer_frame(dir.path()).unwrap_err().to_string();
    assert!(e.contains("weights/final.pt") && e.contains("ant-odd.json"), "{e}");
}

#[test]
fn adapref_parity_writes_the_transfer_table_and_the_notebook_shows_it() {
    let learning = tempfile::tempdir().unwrap();
    let dir = learning.path().join("transfer");
    std::fs::create_dir_all(&dir).unwrap();
    cross_eval(
        &dir,
        "hopper-adapref-policies.json",
        "hopper",
        &[
            ("a/adapref-hopper-s1/policy.json", "pybullet", 524.0),
            ("a/adapref-hopper-s1/policy.json", "adapref", 2096.0),
        ],
    );
    let out = tempfile::tempdir().unwrap();
    let outputs = adapref::figures::Outputs {
        data_dir: out.path().join("data"),
        figure_dir: out.path().join("figures"),
    };
    let files = adapref::figures::learning_parity::write_learning_parity(&outputs, learning.path()).unwrap();
    assert!(files.iter().all(|f| f.to_string_lossy().contains("parity_transfer")), "{files:?}");
    let md = std::fs::read_to_string(out.path().join("figures/table_parity_transfer.md")).unwrap();
    // No policy ran at 16 substeps, so that column is left out.
    assert!(md.contains("| hopper | adapref PPO, seed 1 | adapref's env | 2096 | 524 | 25% |"), "{md}");
    assert!(!md.contains("16 substeps a step |"), "{md}");
    let doc = adapref::figures::learning_parity::learning_parity_doc(learning.path()).unwrap().markdown();
    assert!(doc.contains("Trained policies on the other simulator") && doc.contains("| 25% |"), "{doc}");
}
