//! Provenance: what made a result, with which config, by which version and commit; and writing
//! a derived frame only when its content changed, so regenerating unchanged data leaves the
//! tree clean.

use std::path::Path;

use polars::prelude::*;

use super::atomic::{StoreError, io_err};
use super::frame::{PROVENANCE_KEY, read_provenance, write_parquet};

/// The provenance stored with a result: `{"result": what, "config", "adapref_version",
/// "commit"}`, where the commit is [`commit`]: the one the running library was built from.
pub fn provenance(what: &str, config: &impl serde::Serialize) -> serde_json::Value {
    serde_json::json!({
        "result": what,
        "config": config,
        "adapref_version": env!("CARGO_PKG_VERSION"),
        "commit": commit(),
    })
}

/// `git describe --always --dirty --abbrev=12` of the tree this library was built from
/// (recorded by `build.rs`); `None` for a build outside a git checkout.
pub fn commit() -> Option<&'static str> {
    option_env!("ADAPREF_BUILD_COMMIT")
}

/// Writes a frame derived from other results (a figure's or a table's data) unless `path`
/// already holds the same rows and the same provenance but for its commit: then the file is
/// left as it is, stamped with the commit that first produced these numbers. Returns whether
/// it wrote.
///
/// An existing file that cannot be read is simply replaced.
///
/// # Errors
/// A failed encoding or write.
pub fn write_derived(
    df: &mut DataFrame,
    path: &Path,
    provenance: &serde_json::Value,
) -> Result<bool, StoreError> {
    if path.exists()
        && let Ok(old) = read_provenance(path)
        && without_commit(&old) == without_commit(provenance)
    {
        let mut encoded = Vec::new();
        let meta = KeyValueMetadata::from_static(vec![(PROVENANCE_KEY.to_string(), old.to_string())]);
        ParquetWriter::new(&mut encoded)
            .with_key_value_metadata(Some(meta))
            .finish(df)
            .map_err(|source| StoreError::Polars { path: path.to_path_buf(), source })?;
        if std::fs::read(path).map_err(io_err(path))? == encoded {
            return Ok(false);
        }
    }
    write_parquet(df, path, provenance)?;
    Ok(true)
}

fn without_commit(p: &serde_json::Value) -> serde_json::Value {
    let mut p = p.clone();
    if let Some(o) = p.as_object_mut() {
        o.remove("commit");
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::store::read_parquet;

    #[test]
    fn unchanged_derived_frame_is_not_rewritten_but_a_changed_one_is() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.parquet");
        let mut df = df!("x" => [1.0, f64::NAN]).unwrap();
        let old = serde_json::json!({"result": "f", "config": 1, "commit": "aaaa"});
        write_parquet(&mut df, &path, &old).unwrap();
        let new = serde_json::json!({"result": "f", "config": 1, "commit": "bbbb"});
        assert!(!write_derived(&mut df, &path, &new).unwrap(), "same rows: kept");
        assert_eq!(read_parquet(&path).unwrap().1["commit"], "aaaa");
        let mut changed = df!("x" => [1.0, 2.0]).unwrap();
        assert!(write_derived(&mut changed, &path, &new).unwrap(), "other rows: written");
        assert_eq!(read_parquet(&path).unwrap().1["commit"], "bbbb");
        let other_config = serde_json::json!({"result": "f", "config": 2, "commit": "cccc"});
        assert!(write_derived(&mut changed, &path, &other_config).unwrap(), "other config: written");
    }
}
