//! The language figures (3, 5, 6, 8 right) and the methods table are drawn from real (CI-sized)
//! runs laid out as `adapref dpo-study` lays them out, their frames round-trip through parquet,
//! and with no runs each figure is reported missing rather than drawn.

use adapref::dpo::DpoMethod;
use adapref::experiments::tiny;
use adapref::figures::{
    LangFrames, Outcome, Outputs, figure3, figure5, figure6, figure8_language, lang_methods_table,
};
use adapref::lang::train::{run, write_run};
use burn::prelude::Device;

fn wrote(o: Outcome) -> Vec<std::path::PathBuf> {
    match o {
        Outcome::Wrote(r) => r.files,
        Outcome::Missing { name, needs } => panic!("{name} missing: {needs}"),
    }
}

#[test]
fn language_figures_draw_from_runs_and_report_missing_without() {
    let root = tempfile::tempdir().unwrap();
    let out = Outputs { data_dir: root.path().join("data"), figure_dir: root.path().join("figures") };
    let empty = LangFrames::load(&out, &mut vec![]).unwrap();
    for o in
        [figure3(&out, &empty), figure5(&out, &empty), figure6(&out, &empty), figure8_language(&out, &empty)]
    {
        assert!(matches!(o.unwrap(), Outcome::Missing { .. }));
    }
    let runs = out.data_dir.join("lang/runs");
    let device = Device::flex().autodiff();
    for (name, method, rho0) in [
        ("dpo-s0", DpoMethod::Dpo, 0.1),
        ("ada-dpo-s0", DpoMethod::AdaDpo, 0.1),
        ("ada-dpo-r0.3-s0", DpoMethod::AdaDpo, 0.3),
    ] {
        let mut c = tiny(method, 0);
        c.loss.adaptive.rho0 = rho0;
        let dir = runs.join(name);
        let r = run(&c, Some(&dir), &device, |_| {}).unwrap();
        write_run(&dir, &c, &r).unwrap();
    }
    let mut files = vec![];
    let l = LangFrames::load(&out, &mut files).unwrap();
    assert_eq!(files.len(), 4, "runs, evals, pairs and cases frames: {files:?}");
    assert_eq!(l.runs.height(), 3);
    assert_eq!(l.pairs.height(), 3 * 300);
    assert_eq!(l.cases.height(), 8, "4 largest and 4 smallest τ");
    let back = LangFrames::read(&out.data_dir).unwrap();
    assert!(back.runs.equals_missing(&l.runs) && back.pairs.equals_missing(&l.pairs));
    let mut drawn = vec![];
    for o in [
        figure3(&out, &l),
        figure5(&out, &l),
        figure6(&out, &l),
        figure8_language(&out, &l),
        lang_methods_table(&out, &l),
    ] {
        drawn.extend(wrote(o.unwrap()));
    }
    assert!(drawn.iter().all(|f| f.exists() && std::fs::metadata(f).unwrap().len() > 0), "{drawn:?}");
    let table = std::fs::read_to_string(out.figure_dir.join("table_lang_methods.md")).unwrap();
    assert!(table.contains("| DPO | 1 |") && table.contains("| Ada-DPO | 1 |"), "{table}");
    let cases = std::fs::read_to_string(out.figure_dir.join("fig6_case_study_language.md")).unwrap();
    assert!(cases.contains("largest τ #1") && cases.contains("smallest τ #4"), "{cases}");
}

/// The language statistics on hand-made frames: a run's row is its last evaluation and the
/// mean τ of its training pairs only (held-out and NaN τ excluded); the criteria pick, among
/// seed-0 runs, DPO over β and Ada-DPO over ρ0 at the default β.
#[test]
fn lang_runs_and_criteria_frames_follow_their_definitions() {
    use adapref::figures::lang::{lang_criteria_frame, lang_runs_frame};
    use adapref::store::{num_column, str_column};
    use polars::prelude::*;
    let evals = df!(
        "run" => ["a", "a", "b"],
        "step" => [0u64, 10, 10],
        "test_accuracy" => [0.1, 0.7, 0.6],
    )
    .unwrap();
    let pairs = df!(
        "run" => ["a", "a", "a", "a", "b"],
        "test" => [false, false, true, false, false],
        "tau" => [0.2, 0.4, 9.0, f64::NAN, 1.5],
    )
    .unwrap();
    let rows = lang_runs_frame(&evals, &pairs).unwrap();
    assert_eq!(str_column(&rows, "run").unwrap(), ["a", "b"]);
    assert_eq!(num_column(&rows, "step").unwrap(), [10.0, 10.0], "the last evaluation");
    assert_eq!(num_column(&rows, "test_accuracy").unwrap(), [0.7, 0.6]);
    let tau = num_column(&rows, "train_tau_mean").unwrap();
    assert!((tau[0] - 0.3).abs() < 1e-12 && tau[1] == 1.5, "training pairs only: {tau:?}");

    let runs = df!(
        "run" => ["dpo-s0", "dpo-b0.2-s0", "dpo-s1", "ada-dpo-s0", "ada-dpo-r0.2-s0", "ada-dpo-b0.2-s0"],
        "method" => ["dpo", "dpo", "dpo", "ada-dpo", "ada-dpo", "ada-dpo"],
        "seed" => [0u64, 0, 1, 0, 0, 0],
        "beta" => [0.1, 0.2, 0.1, 0.1, 0.1, 0.2],
        "rho0" => [0.1, 0.1, 0.1, 0.1, 0.2, 0.1],
        "win_rate" => [0.55, 0.60, 0.99, 0.58, 0.50, 0.99],
        "test_accuracy" => [0.70, 0.68, 0.99, 0.72, 0.75, 0.99],
    )
    .unwrap();
    let c = lang_criteria_frame(&runs).unwrap();
    let picked: Vec<(String, String)> =
        str_column(&c, "criterion").unwrap().into_iter().zip(str_column(&c, "run").unwrap()).collect();
    let want = [
        ("best win rate", "dpo-b0.2-s0"),
        ("best accuracy", "dpo-s0"),
        ("best win rate", "ada-dpo-s0"),
        ("best accuracy", "ada-dpo-r0.2-s0"),
    ];
    assert_eq!(
        picked,
        want.map(|(a, b)| (a.to_string(), b.to_string())),
        "seed 1 and Ada-DPO at β = 0.2 are not candidates"
    );
}
