//! Polars frames in parquet, written atomically, each carrying the provenance that made it.
//!
//! The provenance (a JSON document: what, the config, the crate version, the commit) is stored
//! in the parquet file's key-value metadata under the key [`PROVENANCE_KEY`].

use std::fs;
use std::path::Path;

use polars::prelude::*;

use super::atomic::{StoreError, io_err, with_atomic_path};

/// Parquet key-value metadata key holding a result's provenance JSON.
pub const PROVENANCE_KEY: &str = "adapref";

/// Writes `df` to `path` as parquet, atomically, with `provenance` (JSON) in its metadata.
pub fn write_parquet(
    df: &mut DataFrame,
    path: &Path,
    provenance: &serde_json::Value,
) -> Result<(), StoreError> {
    with_atomic_path(path, |tmp| {
        let file = fs::File::create(tmp).map_err(io_err(tmp))?;
        let meta = KeyValueMetadata::from_static(vec![(PROVENANCE_KEY.to_string(), provenance.to_string())]);
        ParquetWriter::new(file)
            .with_key_value_metadata(Some(meta))
            .finish(df)
            .map_err(|source| StoreError::Polars { path: tmp.to_path_buf(), source })?;
        Ok(())
    })
}

/// Reads a parquet result and its provenance (`Null` if it has none).
pub fn read_parquet(path: &Path) -> Result<(DataFrame, serde_json::Value), StoreError> {
    let pol = |source| StoreError::Polars { path: path.to_path_buf(), source };
    let file = fs::File::open(path).map_err(io_err(path))?;
    let mut reader = ParquetReader::new(file);
    let provenance = provenance_of(&mut reader).map_err(pol)?;
    let df = reader.finish().map_err(pol)?;
    Ok((df, provenance))
}

/// Only the provenance of a parquet result (`Null` if it has none); the rows are not read.
///
/// # Errors
/// The file cannot be opened or its footer decoded.
pub fn read_provenance(path: &Path) -> Result<serde_json::Value, StoreError> {
    let file = fs::File::open(path).map_err(io_err(path))?;
    provenance_of(&mut ParquetReader::new(file))
        .map_err(|source| StoreError::Polars { path: path.to_path_buf(), source })
}

fn provenance_of(reader: &mut ParquetReader<fs::File>) -> PolarsResult<serde_json::Value> {
    Ok(reader
        .get_metadata()?
        .key_value_metadata()
        .iter()
        .flatten()
        .find(|kv| kv.key == PROVENANCE_KEY)
        .and_then(|kv| kv.value.as_deref())
        .and_then(|v| serde_json::from_str(v).ok())
        .unwrap_or(serde_json::Value::Null))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::store::write_atomic;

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
            Err(StoreError::Plot { path: tmp.to_path_buf(), message: "boom".into() })
        });
        assert!(err.is_err());
        assert_eq!(fs::read(&path).unwrap(), b"old");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}

/// Serde for an `f64` that may be NaN: JSON has no NaN, so it is written as `null` and read
/// back as NaN (`#[serde(with = "crate::store::nan_as_null")]`).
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
