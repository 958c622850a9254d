//! The command line's error: what went wrong, naming the value, file or job.

use std::path::PathBuf;

/// Why a command failed. Printed as `adapref: error: <message>`.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A flag's value is out of range or malformed, or flags contradict each other.
    #[error("{0}")]
    Usage(String),
    /// An input file cannot be read or parsed.
    #[error("{path}: {message}")]
    Input {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        message: String,
    },
    /// Reading or writing results.
    #[error(transparent)]
    Store(#[from] crate::store::StoreError),
    /// The job pool.
    #[error(transparent)]
    Jobs(#[from] crate::experiments::JobsError),
    /// Drawing figures.
    #[error(transparent)]
    Figure(#[from] crate::figures::FigureError),
    /// The language study.
    #[error(transparent)]
    Lang(#[from] crate::lang::LangError),
    /// A preference file.
    #[error(transparent)]
    Data(#[from] crate::lang::DataError),
    /// The robots against PyBullet's recordings.
    #[error(transparent)]
    Parity(#[from] crate::envs::parity::ParityError),
    /// A checkpoint that does not belong to the run.
    #[error(transparent)]
    Resume(#[from] crate::ppo::ResumeError),
    /// An RLHF run that cannot start.
    #[error(transparent)]
    Rlhf(#[from] crate::rlhf::RlhfError),
    /// Writing to standard output or another stream.
    #[error("writing output: {0}")]
    Io(#[from] std::io::Error),
}

impl From<String> for CliError {
    fn from(message: String) -> Self {
        CliError::Usage(message)
    }
}

impl From<&str> for CliError {
    fn from(message: &str) -> Self {
        CliError::Usage(message.to_string())
    }
}
