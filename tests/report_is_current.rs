//! The committed outputs are what the main job makes from the committed runs: `REPORT.md` and
//! every figure, table and derived frame under `figures/` and `data/` are regenerated in a
//! copy of the checkout and compared byte for byte, and no committed output is left that the
//! main job no longer writes (a superseded figure under a current name).
//!
//! One test per binary: it changes the working directory (the main job's paths are relative).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Every file under `dir`, relative to it.
fn files(dir: &Path) -> BTreeSet<PathBuf> {
    let mut out = BTreeSet::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.insert(p.strip_prefix(dir).unwrap().to_path_buf());
            }
        }
    }
    out
}

fn copy_tree(from: &Path, to: &Path) {
    for rel in files(from) {
        let dest = to.join(&rel);
        std::fs::create_dir_all(dest.parent().unwrap()).unwrap();
        std::fs::copy(from.join(&rel), dest).unwrap();
    }
}

/// Outputs other commands make, which the main job reads or leaves alone: PyBullet parity
/// (`adapref parity`) and the learning-parity figure (`adapref parity-learning`).
fn made_elsewhere(rel: &Path) -> bool {
    let name = rel.file_name().unwrap().to_string_lossy();
    name.starts_with("parity_") || name.starts_with("table_parity_")
}

#[test]
fn the_main_job_regenerates_every_committed_output_and_the_report_byte_for_byte() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let tmp = tempfile::tempdir().unwrap();
    copy_tree(&repo.join("data"), &tmp.path().join("data"));
    std::env::set_current_dir(tmp.path()).unwrap();
    let out = adapref::figures::Outputs::default();
    let outcomes = adapref::figures::regenerate(&out).unwrap();
    adapref::report::write_reproduction_report(Path::new("data"), Path::new(".")).unwrap();
    let missing: Vec<String> = outcomes
        .iter()
        .filter_map(|o| match o {
            adapref::figures::Outcome::Missing { name, needs } => Some(format!("{name}: {needs}")),
            _ => None,
        })
        .collect();
    assert!(missing.is_empty(), "the committed runs draw every figure: {missing:#?}");

    let report = std::fs::read_to_string("REPORT.md").unwrap();
    let committed = std::fs::read_to_string(repo.join("REPORT.md")).unwrap();
    assert!(report == committed, "REPORT.md is stale: run `cargo run --release` and commit it");

    let made = files(Path::new("figures"));
    let kept = files(&repo.join("figures"));
    let stale: Vec<_> = made
        .iter()
        .filter(|rel| {
            std::fs::read(Path::new("figures").join(rel)).ok()
                != std::fs::read(repo.join("figures").join(rel)).ok()
        })
        .collect();
    assert!(
        stale.is_empty(),
        "outputs the main job writes differently (or that are not committed): {stale:#?}"
    );
    let orphans: Vec<_> = kept.iter().filter(|rel| !made.contains(*rel) && !made_elsewhere(rel)).collect();
    assert!(orphans.is_empty(), "committed figures or tables the main job no longer writes: {orphans:#?}");

    // Derived frames: the copy of data/ must be unchanged, file for file (the stacked frames of
    // the paper study are not committed, so they are new in the copy and ignored here).
    let changed: Vec<_> = files(&repo.join("data"))
        .into_iter()
        .filter(|rel| {
            std::fs::read(Path::new("data").join(rel)).ok() != std::fs::read(repo.join("data").join(rel)).ok()
        })
        .collect();
    assert!(changed.is_empty(), "derived frames the main job rewrites: {changed:#?}");
}
