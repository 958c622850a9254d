//! The committed notebooks are thin callers of the library: each opens with the `:dep` on this
//! crate, uses the Rust kernel, and carries no outputs (CI executes them fresh).

fn notebooks() -> Vec<(String, serde_json::Value)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("notebooks");
    let mut v: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "ipynb"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (p.file_name().unwrap().to_string_lossy().into_owned(), serde_json::from_str(&text).unwrap())
        })
        .collect();
    v.sort_by(|a, b| a.0.cmp(&b.0));
    v
}

fn source(cell: &serde_json::Value) -> String {
    match &cell["source"] {
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Array(a) => a.iter().filter_map(|l| l.as_str()).collect(),
        _ => String::new(),
    }
}

#[test]
fn every_theme_has_a_notebook_on_the_rust_kernel_depending_on_this_crate() {
    let nbs = notebooks();
    let names: Vec<&str> = nbs.iter().map(|(n, _)| n.as_str()).collect();
    for theme in ["loss_and_tau", "robotic_control", "tau_analysis", "language_dpo", "sensitivity"] {
        assert!(names.iter().any(|n| n.contains(theme)), "a notebook for {theme}: {names:?}");
    }
    for (name, nb) in &nbs {
        assert_eq!(nb["metadata"]["kernelspec"]["name"], "rust", "{name}");
        let cells = nb["cells"].as_array().unwrap();
        let first_code = cells.iter().find(|c| c["cell_type"] == "code").unwrap();
        assert!(
            source(first_code).contains(":dep adapref = { path = \"..\" }"),
            "{name} opens with the :dep"
        );
        assert!(cells.iter().any(|c| c["cell_type"] == "markdown"), "{name} explains itself");
    }
}

#[test]
fn committed_notebooks_carry_no_stale_outputs() {
    for (name, nb) in notebooks() {
        for cell in nb["cells"].as_array().unwrap() {
            if cell["cell_type"] == "code" {
                assert!(cell["outputs"].as_array().is_none_or(|o| o.is_empty()), "{name} has outputs");
                assert!(cell["execution_count"].is_null(), "{name} has an execution count");
            }
            assert!(!source(cell).contains("%%"), "{name} has an unfilled placeholder");
        }
    }
}
