//! The preference data as the model sees it: the records (a file or the synthetic task), encoded
//! and split into training and held-out pairs.

use super::config::{LangConfig, LangError};
use super::data::{PreferenceRecord, read_jsonl, read_parquet_records};
use super::synthetic::generate;
use super::tokenize::{Encoded, encode};
use crate::rng::Rng;

/// A pair ready for the model, with its split index into the records.
#[derive(Clone, Debug)]
pub struct EncodedPair {
    /// Index into the records.
    pub index: usize,
    /// `prompt + chosen`.
    pub chosen: Encoded,
    /// `prompt + rejected`.
    pub rejected: Encoded,
}

/// The records, split into train and test, encoded.
#[derive(Clone, Debug)]
pub struct Dataset {
    /// All records, in file order.
    pub records: Vec<PreferenceRecord>,
    /// Training pairs.
    pub train: Vec<EncodedPair>,
    /// Held-out pairs.
    pub test: Vec<EncodedPair>,
    /// Records skipped as malformed (when asked to skip).
    pub skipped: usize,
}

/// Reads or generates the pairs and splits them (a seeded shuffle; the last `test_fraction`
/// is held out).
///
/// # Errors
/// Unreadable data, or a response longer than the context.
pub fn load_dataset(config: &LangConfig) -> Result<Dataset, LangError> {
    let (records, skipped) = match &config.data.path {
        None => (generate(&config.data.synthetic), 0),
        Some(p) => {
            let skip = config.data.skip_malformed;
            let report = if p.extension().is_some_and(|e| e == "parquet") {
                read_parquet_records(p, skip)?
            } else {
                read_jsonl(p, skip)?
            };
            let n = report.skipped.len();
            (report.records, n)
        }
    };
    let mut order: Vec<usize> = (0..records.len()).collect();
    let mut rng = Rng::new(config.seed ^ 0x5_9117);
    for i in (1..order.len()).rev() {
        order.swap(i, rng.below(i + 1));
    }
    let n_test = ((records.len() as f64) * config.test_fraction).round().max(1.0) as usize;
    let n_test = n_test.min(records.len().saturating_sub(1));
    let enc = |i: usize| -> Result<EncodedPair, LangError> {
        let r = &records[i];
        let e = |side, resp: &str| {
            encode(&r.prompt, resp, config.model.max_len).map_err(|source| LangError::TooLong {
                index: i,
                side,
                source,
            })
        };
        Ok(EncodedPair { index: i, chosen: e("chosen", &r.chosen)?, rejected: e("rejected", &r.rejected)? })
    };
    let split = records.len() - n_test;
    let train = order[..split].iter().map(|&i| enc(i)).collect::<Result<Vec<_>, _>>()?;
    let test = order[split..].iter().map(|&i| enc(i)).collect::<Result<Vec<_>, _>>()?;
    Ok(Dataset { records, train, test, skipped })
}
