//! The crate's layers point down only (ARCHITECTURE.md, "Layers"): a module may use modules on
//! lower floors and never one on its own floor or above, so training never imports plotting
//! and no two modules import each other. Reads every file under `src/` and fails on any
//! `crate::` path (outside comments) that points sideways or up, and on a top-level module
//! that has not been given a floor.

use std::path::Path;

/// Floors, lowest first. Shared plumbing (random streams, the on-disk format) is the ground.
const FLOORS: &[(&str, u32)] = &[
    ("rng", 0),
    ("store", 0),
    ("ident", 0),
    ("loss", 1),
    ("stats", 1),
    ("dpo", 2),
    ("envs", 2),
    ("nn", 2),
    ("ppo", 3),
    ("lang", 4),
    ("rlhf", 4),
    ("experiments", 5),
    ("figures", 6),
    ("report", 7),
    ("cli", 8),
];

fn floor(module: &str) -> Option<u32> {
    FLOORS.iter().find(|(m, _)| *m == module).map(|(_, f)| *f)
}

/// The imports of `text` (a file of module `own`) that break the rule, as `own → target`.
fn violations(own: &str, text: &str) -> Vec<String> {
    let Some(own_floor) = floor(own) else { return vec![format!("{own}: a module without a floor")] };
    let mut out = vec![];
    for line in text.lines() {
        let code = line.split("//").next().unwrap_or("");
        for (i, _) in code.match_indices("crate::") {
            let rest = &code[i + "crate::".len()..];
            // `crate::{a, b::c}` names several modules at once.
            let targets: Vec<String> = match rest.strip_prefix('{') {
                Some(group) => group
                    .split('}')
                    .next()
                    .unwrap_or("")
                    .split(',')
                    .map(|t| t.trim().split("::").next().unwrap_or("").to_string())
                    .filter(|t| !t.is_empty())
                    .collect(),
                None => vec![rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect()],
            };
            for target in targets {
                if target == own || target.is_empty() {
                    continue;
                }
                match floor(&target) {
                    Some(f) if f < own_floor => {}
                    Some(f) => {
                        out.push(format!("{own} (floor {own_floor}) → {target} (floor {f}): {}", line.trim()))
                    }
                    // `crate::polars`, `crate::burn` re-exports and the like are not modules of ours.
                    None if ["polars", "burn"].contains(&target.as_str()) => {}
                    None => out.push(format!("{own} → {target}: a module without a floor")),
                }
            }
        }
    }
    out
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn every_crate_import_points_down() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = vec![];
    rust_files(&src, &mut files);
    files.sort();
    let mut bad = vec![];
    for path in &files {
        let rel = path.strip_prefix(&src).unwrap();
        let own = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy()
            .trim_end_matches(".rs")
            .to_string();
        if own == "lib" || own == "main" {
            continue;
        }
        let text = std::fs::read_to_string(path).unwrap();
        bad.extend(violations(&own, &text).into_iter().map(|v| format!("{}: {v}", rel.display())));
    }
    assert!(files.len() > 40, "the scan found the sources ({} files)", files.len());
    assert!(bad.is_empty(), "imports against the layer rule:\n{}", bad.join("\n"));
}

#[test]
fn the_checker_catches_an_upward_a_sideways_and_an_unplaced_import() {
    assert!(violations("ppo", "use crate::nn::Adam;\nuse crate::store::file; // crate::figures").is_empty());
    assert_eq!(violations("ppo", "use crate::figures::style;").len(), 1, "up");
    assert_eq!(violations("rlhf", "let s = crate::lang::plan::Scale::Quick;").len(), 1, "sideways");
    assert_eq!(violations("envs", "crate::newthing::f()").len(), 1, "no floor");
    assert_eq!(violations("newthing", "").len(), 1, "a file of a module without a floor");
    assert_eq!(violations("ppo", "use crate::{nn::Adam, figures::style};").len(), 1, "inside a group");
}
