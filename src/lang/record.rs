//! One preference pair as every reader gives it ([`PreferenceRecord`]), and a record that could
//! not be read ([`RecordError`]).

use serde::{Deserialize, Serialize};

/// One preference pair.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PreferenceRecord {
    /// The prompt (context) both responses answer.
    pub prompt: String,
    /// The preferred response.
    pub chosen: String,
    /// The other response.
    pub rejected: String,
    /// The labeller's confidence, 1 (barely) to 4 (certain) unless `confidence_scale` names
    /// another top, when the data has it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub confidence: Option<u8>,
    /// The top of the confidence scale when it is not 1–4 (`openai/summarize_from_feedback`:
    /// 9).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub confidence_scale: Option<u8>,
    /// The true preference probability `P(chosen ≻ rejected)`, when known (synthetic data).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p_true: Option<f64>,
    /// The rationality βᵢ of the annotator who labelled the pair, when known (synthetic data).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub beta_true: Option<f64>,
}

/// A record that could not be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct RecordError {
    /// 1-based line (JSON lines) or row (parquet).
    pub line: usize,
    /// What is wrong, naming the field.
    pub message: String,
}
