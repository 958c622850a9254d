//! ARCHITECTURE.md lists every module that exists: each file under `src/` by name, and each
//! folder (`name/`) whose `mod.rs` makes it a module, so a newcomer's map has no blank spots.

use std::path::Path;

mod common;

#[test]
fn architecture_md_names_every_source_file_and_module_folder() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let doc = std::fs::read_to_string(root.join("ARCHITECTURE.md")).unwrap();
    let files = common::rust_files(&root.join("src"));
    assert!(files.len() > 50, "found the sources ({})", files.len());
    let listed = |word: &str| {
        doc.split(|c: char| c.is_whitespace() || c == '`' || c == ',' || c == '(' || c == ')')
            .any(|w| w == word)
    };
    let mut missing = vec![];
    for f in &files {
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        let folder = f.parent().unwrap().file_name().unwrap().to_string_lossy().into_owned();
        let want = if name == "mod.rs" { format!("{folder}/") } else { name };
        if !listed(&want) {
            missing.push(f.strip_prefix(root).unwrap().display().to_string());
        }
    }
    assert!(missing.is_empty(), "ARCHITECTURE.md does not list: {missing:?}");
}
