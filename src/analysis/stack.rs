//! Stacking run frames: one frame per run directory, its tag columns (which run: set, task,
//! method, seed, …) in front, stacked into one long frame ([`stack`]).

use std::path::{Path, PathBuf};

use polars::prelude::*;

use crate::store::{StoreError, read_parquet};

/// A run whose frames are stacked: where it is and the columns that say which run a row is from.
pub trait Tagged {
    /// The run directory.
    fn dir(&self) -> &Path;
    /// The tag columns for `rows` rows.
    fn tags(&self, rows: usize) -> Vec<Column>;
}

/// Stacks `file` of every run that has it: `pick` chooses the rows and columns kept of each
/// run's frame, then the run's tags go in front. No runs (or none with the file): an empty frame.
///
/// # Errors
/// A frame that cannot be read, or frames whose columns differ.
pub fn stack<R: Tagged>(
    runs: &[R],
    file: &str,
    mut pick: impl FnMut(&R, DataFrame) -> PolarsResult<DataFrame>,
) -> Result<DataFrame, StoreError> {
    let mut all: Option<DataFrame> = None;
    for run in runs {
        let path = run.dir().join(file);
        if !path.exists() {
            continue;
        }
        let pol = |source| StoreError::Polars { path: path.clone(), source };
        let (df, _) = read_parquet(&path)?;
        let body = pick(run, df).map_err(pol)?;
        let mut cols = run.tags(body.height());
        cols.extend(body.columns().iter().cloned());
        let df = DataFrame::new_infer_height(cols).map_err(pol)?;
        all = Some(match all {
            None => df,
            Some(mut acc) => {
                acc.vstack_mut_owned(df)
                    .map_err(|source| StoreError::Polars { path: PathBuf::from(file), source })?;
                acc
            }
        });
    }
    Ok(all.unwrap_or_default())
}
