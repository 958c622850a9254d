//! Results as polars frames in parquet, written atomically, each carrying the config that made it.
//!
//! The provenance (a JSON document: the config, the crate version) is stored in the parquet
//! file's key-value metadata under the key [`PROVENANCE_KEY`].

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use polars::prelude::*;

/// Parquet key-value metadata key holding a result's provenance JSON.
pub const PROVENANCE_KEY: &str = "adapref";

/// A failure to write or read a result file.
#[derive(Debug, thiserror::Error)]
pub enum ResultsError {
    /// Filesystem error on a named path.
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    /// Polars failed to encode or decode a frame.
    #[error("{path}: {source}")]
    Polars { path: PathBuf, source: PolarsError },
    /// A plot backend failed.
    #[error("{path}: plotting failed: {message}")]
    Plot { path: PathBuf, message: String },
    /// A file's content is not what was expected.
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
}

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> ResultsError + '_ {
    move |source| ResultsError::Io { path: path.to_path_buf(), source }
}

/// Writes `bytes` to `path` atomically: a sibling temporary file, fsync, then rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ResultsError> {
    with_atomic_path(path, |tmp| {
        let mut f = fs::File::create(tmp).map_err(io_err(tmp))?;
        f.write_all(bytes).map_err(io_err(tmp))?;
        f.sync_all().map_err(io_err(tmp))
    })
}

/// Runs `write` on a temporary sibling of `path` (same extension), then renames it over `path`.
/// On error the temporary file is removed and `path` is left as it was.
pub fn with_atomic_path(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), ResultsError>,
) -> Result<(), ResultsError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        fs::create_dir_all(dir).map_err(io_err(dir))?;
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = path.with_file_name(format!(".{}.partial.{name}", std::process::id()));
    let result = write(&tmp).and_then(|()| fs::rename(&tmp, path).map_err(io_err(path)));
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Writes `df` to `path` as parquet, atomically, with `provenance` (JSON) in its metadata.
pub fn write_parquet(
    df: &mut DataFrame,
    path: &Path,
    provenance: &serde_json::Value,
) -> Result<(), ResultsError> {
    with_atomic_path(path, |tmp| {
        let file = fs::File::create(tmp).map_err(io_err(tmp))?;
        let meta = KeyValueMetadata::from_static(vec![(PROVENANCE_KEY.to_string(), provenance.to_string())]);
        ParquetWriter::new(file)
            .with_key_value_metadata(Some(meta))
            .finish(df)
            .map_err(|source| ResultsError::Polars { path: tmp.to_path_buf(), source })?;
        Ok(())
    })
}

/// Reads a parquet result and its provenance (`Null` if it has none).
pub fn read_parquet(path: &Path) -> Result<(DataFrame, serde_json::Value), ResultsError> {
    let pol = |source| ResultsError::Polars { path: path.to_path_buf(), source };
    let file = fs::File::open(path).map_err(io_err(path))?;
    let mut reader = ParquetReader::new(file);
    let provenance = reader
        .get_metadata()
        .map_err(pol)?
        .key_value_metadata()
        .iter()
        .flatten()
        .find(|kv| kv.key == PROVENANCE_KEY)
        .and_then(|kv| kv.value.as_deref())
        .and_then(|v| serde_json::from_str(v).ok())
        .unwrap_or(serde_json::Value::Null);
    let df = reader.finish().map_err(pol)?;
    Ok((df, provenance))
}

/// The subfolders of `root` that contain `file`, sorted by name (run directories).
pub fn run_dirs(root: &Path, file: &str) -> Result<Vec<PathBuf>, ResultsError> {
    let entries = fs::read_dir(root).map_err(io_err(root))?;
    let mut dirs: Vec<PathBuf> =
        entries.filter_map(|e| e.ok()).map(|e| e.path()).filter(|p| p.join(file).exists()).collect();
    dirs.sort();
    Ok(dirs)
}

/// The values of a string column.
pub fn str_column(df: &DataFrame, name: &str) -> PolarsResult<Vec<String>> {
    Ok(df.column(name)?.str()?.iter().map(|s| s.unwrap_or_default().to_string()).collect())
}

/// The values of any numeric column as `f64` (cast), for plotting.
pub fn num_column(df: &DataFrame, name: &str) -> PolarsResult<Vec<f64>> {
    Ok(df.column(name)?.cast(&DataType::Float64)?.f64()?.into_no_null_iter().collect())
}

/// [`num_column`] of each of `names`, in order.
pub fn num_columns(df: &DataFrame, names: &[&str]) -> PolarsResult<Vec<Vec<f64>>> {
    names.iter().map(|n| num_column(df, n)).collect()
}

/// The values of a float column, for plotting.
pub fn f64_column(df: &DataFrame, name: &str) -> PolarsResult<Vec<f64>> {
    Ok(df.column(name)?.f64()?.into_no_null_iter().collect())
}

/// The provenance stored with a result: what made it, with which config, by which version
/// and commit. The commit is `git describe --always --dirty` of the working directory when the
/// result is written (when it is a checkout): the checkout's state, not necessarily the one the
/// running binary was built from.
pub fn provenance(what: &str, config: &impl serde::Serialize) -> serde_json::Value {
    serde_json::json!({
        "result": what,
        "config": config,
        "adapref_version": env!("CARGO_PKG_VERSION"),
        "commit": commit(),
    })
}

/// The checkout's `git describe --always --dirty --abbrev=12`, looked up once.
pub fn commit() -> Option<&'static str> {
    static COMMIT: std::sync::OnceLock<Option<String>> = std::sync::OnceLock::new();
    COMMIT
        .get_or_init(|| {
            let out = std::process::Command::new("git")
                .args(["describe", "--always", "--dirty", "--abbrev=12"])
                .stderr(std::process::Stdio::null())
                .output()
                .ok()?;
            let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
            (out.status.success() && !s.is_empty()).then_some(s)
        })
        .as_deref()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parquet_round_trips_frame_and_provenance() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub/x.parquet");
        let mut df = df!("a" => [1.0, 2.5], "b" => ["p", "q"]).unwrap();
        let prov = serde_json::json!({"config": {"rho0": 0.1}});
        write_parquet(&mut df, &path, &prov).unwrap();
        let (back, p) = read_parquet(&path).unwrap();
        assert!(back.equals(&df));
        assert_eq!(p, prov);
        assert_eq!(fs::read_dir(path.parent().unwrap()).unwrap().count(), 1, "no temporary left behind");
    }

    #[test]
    fn failed_write_leaves_previous_file_intact() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("y.txt");
        write_atomic(&path, b"old").unwrap();
        let err = with_atomic_path(&path, |tmp| {
            fs::write(tmp, b"half").unwrap();
            Err(ResultsError::Plot { path: tmp.to_path_buf(), message: "boom".into() })
        });
        assert!(err.is_err());
        assert_eq!(fs::read(&path).unwrap(), b"old");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}

/// Serde for an `f64` that may be NaN: JSON has no NaN, so it is written as `null` and read
/// back as NaN (`#[serde(with = "crate::results::nan_as_null")]`).
pub mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    /// Writes NaN as `null`, any other value as a number.
    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        if x.is_nan() { s.serialize_none() } else { s.serialize_f64(*x) }
    }

    /// Reads `null` as NaN.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}
