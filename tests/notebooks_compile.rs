//! The notebooks compile against the crate: `build.rs` turns every notebook's code cells into
//! one Rust function (cells in order, so a variable declared in one cell is seen by the next,
//! as in the kernel), and this file compiles them. A rename in the library's API that a
//! notebook uses fails `cargo test` here, not the CI report. The cells are not run: CI
//! executes the notebooks themselves (`notebooks/run.sh`).

mod cells {
    include!(concat!(env!("OUT_DIR"), "/notebook_cells.rs"));
}

#[test]
fn every_notebook_on_disk_is_compiled_by_cargo_test() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("notebooks");
    let mut on_disk: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".ipynb"))
        .collect();
    on_disk.sort();
    let compiled: Vec<&str> = cells::NOTEBOOKS.iter().map(|(name, _)| *name).collect();
    assert_eq!(compiled, on_disk, "build.rs compiled every notebook");
    assert!(compiled.len() >= 5);
}
