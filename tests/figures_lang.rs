//! The language figures (3, 5 with its control and its mixed-labeller companion, 6, 8 right, the
//! reward–KL frontier) and the methods tables are drawn from real (CI-sized) runs laid out as
//! `adapref dpo-study` lays them out, their frames round-trip through parquet, and with no runs
//! each figure is reported missing rather than drawn.

use adapref::analysis::LangFrames;
use adapref::dpo::DpoMethod;
use adapref::experiments::tiny;
use adapref::figures::{
    ADAPTIVE, BASELINE, CriteriaPlot, FrontierPlot, Outcome, Outputs, Rho0WinPlot, figure_frontier, figure3,
    figure5, figure5_mixed, figure6, figure8_language, lang_methods_table, lang_mixed_table,
};
use adapref::lang::SyntheticConfig;
use adapref::lang::{run, write_run};
use burn::prelude::Device;

mod common;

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
    let empty = LangFrames::load(&out.data_dir, &mut vec![]).unwrap();
    for o in [
        figure3(&out, &empty),
        figure5(&out, &empty),
        figure5_mixed(&out, &empty),
        figure6(&out, &empty),
        figure8_language(&out, &empty),
        figure_frontier(&out, &empty),
        lang_methods_table(&out, &empty),
        lang_mixed_table(&out, &empty),
    ] {
        assert!(matches!(o.unwrap(), Outcome::Missing { .. }));
    }
    let runs = out.data_dir.join("lang/runs");
    let device = Device::flex().autodiff();
    for (name, method, rho0, mixed) in [
        ("dpo-s0", DpoMethod::Dpo, 0.1, false),
        ("ada-dpo-s0", DpoMethod::AdaDpo, 0.1, false),
        ("ada-dpo-r0.3-s0", DpoMethod::AdaDpo, 0.3, false),
        ("mix-dpo-s0", DpoMethod::Dpo, 0.1, true),
        ("mix-ada-dpo-s0", DpoMethod::AdaDpo, 0.1, true),
    ] {
        let mut c = tiny(method, 0);
        c.loss.adaptive.rho0 = rho0;
        if mixed {
            c.data.synthetic = SyntheticConfig { pairs: 300, ..SyntheticConfig::mixed_labellers() };
        }
        let dir = runs.join(name);
        let r = run(&c, Some(&dir), &device, |_| {}).unwrap();
        write_run(&dir, &c, &r).unwrap();
    }
    let mut files = vec![];
    let l = LangFrames::load(&out.data_dir, &mut files).unwrap();
    assert_eq!(files.len(), 4, "runs, evals, pairs and cases frames: {files:?}");
    assert_eq!(l.runs.height(), 5);
    assert_eq!(l.pairs.height(), 5 * 300);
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
        figure5_mixed(&out, &l),
        lang_mixed_table(&out, &l),
        figure_frontier(&out, &l),
    ] {
        drawn.extend(wrote(o.unwrap()));
    }
    assert!(drawn.iter().all(|f| f.exists() && std::fs::metadata(f).unwrap().len() > 0), "{drawn:?}");
    // What the plots show, read back from their SVG and bitmap: each method in its colour, with
    // its legend entry and the axes named.
    let criteria = adapref::analysis::lang_criteria_frame(&l.runs).unwrap();
    let d = common::drawn(&CriteriaPlot { criteria: &criteria, title: "criteria" }, (980, 460));
    // These runs sweep Ada-DPO's ρ0 only (one DPO β): each criterion's panel has Ada-DPO's bars
    // and legend swatch (14 × 10 px in its colour, twice) and both groups named.
    for text in [
        "criteria",
        "criterion: best win rate",
        "criterion: best accuracy",
        "win rate",
        "accuracy",
        "Ada-DPO",
    ] {
        assert!(d.has_text(text), "no {text:?} in {:?}", d.texts);
    }
    assert!(d.pixels_of(ADAPTIVE) >= 2 * 14 * 10, "Ada-DPO's swatches: {}", d.pixels_of(ADAPTIVE));
    assert!(d.ink() > 0.05, "the bars are drawn: {}", d.ink());
    let frontier = adapref::analysis::lang_frontier_frame(&l.runs).unwrap();
    let d = common::drawn(&FrontierPlot { frontier: &frontier, title: "frontier" }, (1100, 480));
    assert!(d.has_text("KL(π‖πref), nats") && d.has_text("gold reward − SFT's"), "{:?}", d.texts);
    assert!(d.pixels_of(ADAPTIVE) > 20 && d.pixels_of(BASELINE) > 20, "both methods' points");
    let d = common::drawn(&Rho0WinPlot { runs: &l.runs, title: "rho0" }, (900, 420));
    assert!(d.has_text("ρ0") && d.has_text("Ada-DPO") && d.has_text("DPO"), "{:?}", d.texts);
    assert!(d.ink() > 0.02 && d.pixels_of(ADAPTIVE) > 20, "drawn, Ada-DPO in its colour");
    let table = std::fs::read_to_string(out.figure_dir.join("table_lang_methods.md")).unwrap();
    assert!(table.contains("| DPO | 1 |") && table.contains("| Ada-DPO | 1 |"), "{table}");
    assert!(!table.contains("mix-"), "the mixed runs are not in the one-β table");
    let mixed = std::fs::read_to_string(out.figure_dir.join("table_lang_mixed.md")).unwrap();
    assert!(
        mixed.contains("| DPO | 1 |") && mixed.contains("| Ada-DPO | 1 |") && !mixed.contains("IPO"),
        "{mixed}"
    );
    let frontier = std::fs::read_to_string(out.figure_dir.join("table_frontier_language.md")).unwrap();
    assert!(frontier.contains("ρ0 = 0.3") && frontier.contains("mixed"), "{frontier}");
    let cases = std::fs::read_to_string(out.figure_dir.join("fig6_case_study_language.md")).unwrap();
    assert!(cases.contains("largest τ #1") && cases.contains("smallest τ #4"), "{cases}");
}

/// The language statistics on hand-made frames: a run's row carries the last evaluation of each
/// held-out split (`val_…`, `test_…`) and the mean τ of its training pairs only (held-out and
/// NaN τ excluded); the criteria choose a setting by its mean validation score over the seeds
/// every setting has, and report that setting's test numbers, Ada-DPO at the default β only.
#[test]
fn lang_runs_and_criteria_frames_follow_their_definitions() {
    use adapref::analysis::{SPLIT_METRICS, lang_criteria_frame, lang_runs_frame};
    use adapref::store::{num_column, str_column};
    use polars::prelude::*;
    let n = 5;
    let mut evals = df!(
        "run" => ["a", "a", "a", "a", "b"],
        "arm" => ["main"; 5],
        "condition" => ["one-beta"; 5],
        "method" => ["dpo"; 5],
        "seed" => [0u64; 5],
        "beta" => [0.1; 5],
        "rho0" => [0.1; 5],
        "lr" => [3e-4; 5],
        "label_smoothing" => [0.0; 5],
        "step" => [0u64, 10, 10, 10, 10],
        "split" => ["val", "val", "test", "val", "val"],
    )
    .unwrap();
    for (k, name) in SPLIT_METRICS.iter().enumerate() {
        let v: Vec<f64> = (0..n).map(|i| (10 * k + i) as f64).collect();
        evals.with_column(Column::new((*name).into(), v)).unwrap();
    }
    let pairs = df!(
        "run" => ["a", "a", "a", "a", "b"],
        "split" => ["train", "train", "test", "train", "train"],
        "tau" => [0.2, 0.4, 9.0, f64::NAN, 1.5],
    )
    .unwrap();
    let rows = lang_runs_frame(&evals, &pairs).unwrap();
    assert_eq!(str_column(&rows, "run").unwrap(), ["a"], "run b has no test evaluation");
    // The last validation row at step 10 is row 3, the test row is row 2.
    assert_eq!(num_column(&rows, "val_accuracy").unwrap(), [3.0]);
    assert_eq!(num_column(&rows, "test_accuracy").unwrap(), [2.0]);
    let kl = SPLIT_METRICS.iter().position(|m| *m == "kl").unwrap();
    assert_eq!(num_column(&rows, "test_kl").unwrap(), [(10 * kl + 2) as f64]);
    let tau = num_column(&rows, "train_tau_mean").unwrap();
    assert!((tau[0] - 0.3).abs() < 1e-12, "training pairs only: {tau:?}");

    // DPO at β 0.1 (seeds 0, 1, 2) and β 0.2 (seeds 0, 1): seeds 0 and 1 are common. Ada-DPO at
    // β 0.2 is not a candidate.
    let runs = df!(
        "run" => ["d1-0", "d1-1", "d1-2", "d2-0", "d2-1", "a1-0", "a2-0", "ab-0"],
        "condition" => ["one-beta"; 8],
        "method" => ["dpo", "dpo", "dpo", "dpo", "dpo", "ada-dpo", "ada-dpo", "ada-dpo"],
        "seed" => [0u64, 1, 2, 0, 1, 0, 0, 0],
        "beta" => [0.1, 0.1, 0.1, 0.2, 0.2, 0.1, 0.1, 0.2],
        "rho0" => [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.2, 0.1],
        "val_win_rate" => [0.50, 0.60, 0.99, 0.56, 0.56, 0.58, 0.50, 0.99],
        "val_accuracy" => [0.70, 0.70, 0.10, 0.60, 0.68, 0.72, 0.75, 0.99],
        "test_win_rate" => [0.40, 0.50, 0.00, 0.70, 0.80, 0.30, 0.20, 0.00],
        "test_accuracy" => [0.61, 0.63, 0.00, 0.50, 0.52, 0.40, 0.45, 0.00],
    )
    .unwrap();
    let c = lang_criteria_frame(&runs).unwrap();
    let picked: Vec<(String, String)> =
        str_column(&c, "criterion").unwrap().into_iter().zip(str_column(&c, "setting").unwrap()).collect();
    let want = [
        ("best win rate", "β = 0.2"),
        ("best accuracy", "β = 0.1"),
        ("best win rate", "ρ0 = 0.1"),
        ("best accuracy", "ρ0 = 0.2"),
    ];
    assert_eq!(
        picked,
        want.map(|(a, b)| (a.to_string(), b.to_string())),
        "seed 2 is not common; ab-0 is off-default β"
    );
    // Reported on test: β = 0.2's mean test win rate over seeds 0, 1, and β = 0.1's accuracy.
    let (w, a) = (num_column(&c, "test_win_rate").unwrap(), num_column(&c, "test_accuracy").unwrap());
    assert!((w[0] - 0.75).abs() < 1e-12 && (a[1] - 0.62).abs() < 1e-12, "{c}");
    assert_eq!(num_column(&c, "seeds").unwrap(), [2.0, 2.0, 1.0, 1.0]);
}
