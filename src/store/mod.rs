//! The on-disk format, owned once: every file and column name of a run directory ([`file`],
//! [`col`]), atomic writes, parquet frames carrying their provenance, when a run is finished
//! ([`is_done`], the completion marker written last), one writer per run ([`Claim`]), and
//! checkpoints.
//!
//! The lowest floor of the crate (beside `rng` and `ident`): training, experiments, figures,
//! the report and the CLI read and write run directories through this module, by the names it
//! gives (the columns of the figures' own derived frames are the figures' business).

mod atomic;
mod checkpoint;
mod claim;
mod columns;
mod frame;
mod layout;
mod provenance;

pub use atomic::{StoreError, with_atomic_path, write_atomic};
pub use checkpoint::{CheckpointWriter, read_json, write_json, write_json_lines};
pub use claim::{Claim, Claimant, claimed_by, host};
pub use columns::NumColumns;
pub use frame::{
    PROVENANCE_KEY, f64_column, nan_as_null, num_column, num_columns, read_parquet, read_provenance,
    str_column, write_parquet,
};
pub use layout::{
    clear_done, col, entries, file, finished_runs, is_done, mark_done, run_dirs, saved_budgets,
};
pub use provenance::{commit, provenance, write_derived};
