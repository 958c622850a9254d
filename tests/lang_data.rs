//! The committed synthetic preference file is exactly what its generator config makes, and it
//! reads back through the same reader users point at their HH-RLHF / TL;DR files.

use adapref::lang::read_jsonl;
use adapref::lang::{SyntheticConfig, generate};

#[test]
fn committed_synthetic_preferences_regenerate_from_their_config() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/lang");
    for name in ["summarize", "summarize_mixed"] {
        let config: SyntheticConfig =
            toml::from_str(&std::fs::read_to_string(dir.join(format!("{name}.config.toml"))).unwrap())
                .unwrap();
        let read = read_jsonl(&dir.join(format!("{name}.jsonl")), false).unwrap();
        assert!(read.skipped.is_empty());
        assert!(read.records == generate(&config), "{name}.jsonl differs from what its config makes");
        assert!(read.records.iter().all(|r| r.beta_true.is_some()), "{name}: every pair's rationality");
    }
}
