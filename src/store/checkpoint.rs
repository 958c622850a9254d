//! JSON documents on disk (checkpoints, grids, policies, JSON lines): written atomically, read with an
//! error that names the file; and the periodic checkpoint writer of a training run.

use std::path::{Path, PathBuf};

use super::atomic::{StoreError, io_err, write_atomic};
use super::layout::file;

/// Writes `value` as JSON to `path`, atomically.
///
/// # Errors
/// A failed write.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<(), StoreError> {
    write_atomic(path, serde_json::to_string(value).expect("the value serialises to JSON").as_bytes())
}

/// Writes `rows` as JSON lines (one document per line) to `path`, atomically.
///
/// # Errors
/// A failed write.
pub fn write_json_lines<T: serde::Serialize>(path: &Path, rows: &[T]) -> Result<(), StoreError> {
    use std::io::Write;
    super::atomic::with_atomic_path(path, |tmp| {
        let mut w = std::io::BufWriter::new(std::fs::File::create(tmp).map_err(io_err(tmp))?);
        for r in rows {
            serde_json::to_writer(&mut w, r).expect("a row serialises to JSON");
            w.write_all(b"\n").map_err(io_err(tmp))?;
        }
        w.flush().map_err(io_err(tmp))
    })
}

/// Reads a JSON document of type `T` from `path`; `what` names it in the error
/// ("a checkpoint", "a sweep grid").
///
/// # Errors
/// The file cannot be read, or does not hold a `T`.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path, what: &str) -> Result<T, StoreError> {
    let text = std::fs::read_to_string(path).map_err(io_err(path))?;
    serde_json::from_str(&text)
        .map_err(|e| StoreError::Invalid { path: path.to_path_buf(), message: format!("not {what}: {e}") })
}

/// Writes a run's checkpoint ([`file::CHECKPOINT`] in the run directory) atomically every
/// `every` calls of [`CheckpointWriter::save`] (0: never); the first error is kept and
/// reported by [`CheckpointWriter::finish`], so training is not interrupted by a full disk.
pub struct CheckpointWriter {
    path: PathBuf,
    every: usize,
    calls: usize,
    error: Option<StoreError>,
}

impl CheckpointWriter {
    /// A writer for the run directory `dir`.
    pub fn new(dir: &Path, every: usize) -> Self {
        CheckpointWriter { path: dir.join(file::CHECKPOINT), every, calls: 0, error: None }
    }

    /// The checkpoint's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Counts one update and writes `checkpoint` if it is the `every`-th.
    pub fn save(&mut self, checkpoint: &impl serde::Serialize) {
        self.calls += 1;
        if self.every > 0 && self.calls.is_multiple_of(self.every) && self.error.is_none() {
            self.error = write_json(&self.path, checkpoint).err();
        }
    }

    /// The first failed write, if any.
    ///
    /// # Errors
    /// That failure.
    pub fn finish(self) -> Result<(), StoreError> {
        self.error.map_or(Ok(()), Err)
    }
}
