//! What a notebook keeps from cell to cell.
//!
//! evcxr compiles every cell as its own library. A polars frame made in one cell and used in a
//! later one fails a column lookup by name (`ColumnNotFound("set")`, seen in
//! `notebooks/run.sh`) even though `shape()` works; most likely its cached schema's name index
//! was hashed with the first cell's process-wide seed and the later cell hashes with its own. A [`Session`] therefore carries only
//! plain Rust values across cells (where the data is) and hands each cell freshly read frames,
//! which takes milliseconds.

use std::path::PathBuf;

use super::{FigureError, LangFrames, RlhfFrames};

/// A notebook's session: declare it once with its type so that evcxr keeps it
/// (`let session: adapref::figures::Session = Session::new("../data");`), then read frames in
/// any later cell (`let f = session.rlhf()?;`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Session {
    /// The folder the main command writes frames to (`data/`).
    pub data_dir: PathBuf,
}

impl Session {
    /// A session on the frames under `data_dir`.
    pub fn new(data_dir: impl Into<PathBuf>) -> Self {
        Session { data_dir: data_dir.into() }
    }

    /// The robotic-control frames (curves, stages, pairs) of the study
    /// [`super::robotic_outputs`] finds under `data_dir` (the paper-scale study in
    /// `<data>/paper/`), read now; built from its runs on first use when the main command has
    /// not saved them yet.
    ///
    /// # Errors
    /// A frame that exists but cannot be read.
    pub fn rlhf(&self) -> Result<RlhfFrames, FigureError> {
        Ok(RlhfFrames::read_or_build(self.robotic_dir())?)
    }

    /// The data folder of the robotic study the session reads (`<data>/paper` for `data/`).
    pub fn robotic_dir(&self) -> PathBuf {
        let out = super::Outputs { data_dir: self.data_dir.clone(), figure_dir: PathBuf::new() };
        super::robotic_outputs(&out).data_dir
    }

    /// The language frames (runs, evaluations, pairs, case study), read now.
    ///
    /// # Errors
    /// A frame that exists but cannot be read.
    pub fn lang(&self) -> Result<LangFrames, FigureError> {
        Ok(LangFrames::read(&self.data_dir)?)
    }
}
