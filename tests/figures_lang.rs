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
