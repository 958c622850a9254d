//! Preference data for the language study (Section 5.2): the TRL / HH-RLHF layout users already
//! have (`prompt`, `chosen`, `rejected`, optional `confidence` 1–4, or on the scale named by
//! `confidence_scale`), read from JSON lines or parquet, and written back in the same layout;
//! JSON lines of `openai/summarize_from_feedback` comparisons are recognised and read by
//! [`super::summarize`].
//!
//! HH-RLHF files carry no `prompt`: each side is the whole dialogue. Such a record is split at
//! the last `"\n\nAssistant:"` the two sides share ([`split_hh`]); other text without a prompt
//! by TRL's implicit-prompt rule ([`split_implicit`]). TRL's conversational format (lists of
//! `{role, content}` messages, explicit or implicit prompt) is read by
//! [`super::conversation`]; gzipped JSON lines (`.jsonl.gz`, HH-RLHF's published files) are
//! read as they are.

use std::io::BufRead;

use std::path::Path;

use polars::prelude::*;

pub use super::record::{PreferenceRecord, RecordError};
use crate::store::StoreError;

/// What a read gave.
#[derive(Clone, Debug, PartialEq)]
pub struct ReadReport {
    /// The records read.
    pub records: Vec<PreferenceRecord>,
    /// The records skipped (only when skipping was asked for), with why.
    pub skipped: Vec<RecordError>,
}

/// A read failure.
#[derive(Debug, thiserror::Error)]
pub enum DataError {
    /// Filesystem or parquet failure.
    #[error(transparent)]
    Results(#[from] StoreError),
    /// A malformed record (reading was strict).
    #[error("{path}: {error}")]
    Record { path: String, error: RecordError },
}

/// A record without a prompt: HH-RLHF's dialogue split ([`split_hh`]) when both sides share a
/// `"\n\nAssistant:"` turn, else TRL's implicit-prompt rule for standard text: the prompt is
/// the characters both sides share from the start, a space just before the first difference
/// left to the responses (`"The sky is blue."` / `"The sky is green."` → `"The sky is"`,
/// `" blue."`, `" green."`).
///
/// # Errors
/// Sides that share no first character, or where one side is the other's start (no response
/// would be left), named.
pub fn split_implicit(chosen: &str, rejected: &str) -> Result<(String, String, String), String> {
    if let Some(split) = split_hh(chosen, rejected) {
        return Ok(split);
    }
    let first_diff =
        chosen.char_indices().zip(rejected.chars()).find(|((_, a), b)| a != b).map(|((i, _), _)| i);
    let Some(mut cut) = first_diff else {
        return Err(
            "field 'prompt' is missing and 'chosen' and 'rejected' are equal or one begins the other: \
                    no response is left to compare"
                .into(),
        );
    };
    if cut > 0 && chosen[..cut].ends_with(' ') {
        cut -= 1;
    }
    if cut == 0 {
        return Err(
            "field 'prompt' is missing and 'chosen'/'rejected' share no beginning to take it from".into()
        );
    }
    Ok((chosen[..cut].to_string(), chosen[cut..].to_string(), rejected[cut..].to_string()))
}

/// HH-RLHF's dialogue layout: splits `chosen` and `rejected` into the shared prompt (up to and
/// including the last `"\n\nAssistant:"` they share) and the two responses.
pub fn split_hh(chosen: &str, rejected: &str) -> Option<(String, String, String)> {
    const TAG: &str = "\n\nAssistant:";
    let common = chosen.bytes().zip(rejected.bytes()).take_while(|(a, b)| a == b).count();
    let shared = &chosen[..chosen.floor_char_boundary(common)];
    let cut = shared.rfind(TAG)? + TAG.len();
    Some((chosen[..cut].to_string(), chosen[cut..].to_string(), rejected[cut..].to_string()))
}

/// A record's fields as read, before validation.
#[derive(Default)]
struct Fields {
    prompt: Option<String>,
    chosen: Option<String>,
    rejected: Option<String>,
    confidence: Option<f64>,
    confidence_scale: Option<f64>,
    p_true: Option<f64>,
    beta_true: Option<f64>,
}

/// Validates and builds a record from its fields.
fn record(line: usize, f: Fields) -> Result<PreferenceRecord, RecordError> {
    let Fields { prompt, chosen, rejected, confidence, confidence_scale, p_true, beta_true } = f;
    let err = |message: String| RecordError { line, message };
    let chosen = chosen.ok_or_else(|| err("field 'chosen' is missing (expected a string)".into()))?;
    let rejected = rejected.ok_or_else(|| err("field 'rejected' is missing (expected a string)".into()))?;
    let (prompt, chosen, rejected) = match prompt {
        Some(p) => (p, chosen, rejected),
        None => split_implicit(&chosen, &rejected).map_err(err)?,
    };
    let scale = match confidence_scale {
        None => None,
        Some(s) if s.fract() == 0.0 && (2.0..=255.0).contains(&s) => Some(s as u8),
        Some(s) => return Err(err(format!("field 'confidence_scale' = {s} is not an integer in 2..=255"))),
    };
    let top = scale.map_or(4.0, f64::from);
    let confidence = match confidence {
        None => None,
        Some(c) if c.fract() == 0.0 && (1.0..=top).contains(&c) => Some(c as u8),
        Some(c) => {
            return Err(err(format!("field 'confidence' = {c} is outside 1..={top} (expected an integer)")));
        }
    };
    if let Some(p) = p_true
        && !(0.0..=1.0).contains(&p)
    {
        return Err(err(format!("field 'p_true' = {p} is not a probability in [0, 1]")));
    }
    if let Some(b) = beta_true
        && !(b.is_finite() && b >= 0.0)
    {
        return Err(err(format!("field 'beta_true' = {b} is not a rationality (a finite number ≥ 0)")));
    }
    Ok(PreferenceRecord { prompt, chosen, rejected, confidence, confidence_scale: scale, p_true, beta_true })
}

fn json_record(line: usize, text: &str) -> Result<PreferenceRecord, RecordError> {
    let err = |message: String| RecordError { line, message };
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| err(format!("not JSON: {e}")))?;
    object_record(line, v.as_object().ok_or_else(|| err("not a JSON object".into()))?)
}

/// A record from its JSON object, in any of the layouts read here.
fn object_record(
    line: usize,
    obj: &serde_json::Map<String, serde_json::Value>,
) -> Result<PreferenceRecord, RecordError> {
    let err = |message: String| RecordError { line, message };
    if super::summarize::is_summarize(obj) {
        return super::summarize::summarize_record(line, obj);
    }
    let conversation = if super::conversation::is_conversational(obj) {
        Some(super::conversation::conversational_texts(line, obj)?)
    } else {
        None
    };
    let string = |k: &str| -> Result<Option<String>, RecordError> {
        match obj.get(k) {
            None | Some(serde_json::Value::Null) => Ok(None),
            Some(serde_json::Value::String(s)) => Ok(Some(s.clone())),
            Some(other) => Err(err(format!("field '{k}' = {other} is not a string"))),
        }
    };
    let number = |k: &str| -> Result<Option<f64>, RecordError> {
        match obj.get(k) {
            None | Some(serde_json::Value::Null) => Ok(None),
            Some(serde_json::Value::Number(n)) => Ok(n.as_f64()),
            Some(other) => Err(err(format!("field '{k}' = {other} is not a number"))),
        }
    };
    let (prompt, chosen, rejected) = match conversation {
        Some((p, c, r)) => (Some(p), Some(c), Some(r)),
        None => (string("prompt")?, string("chosen")?, string("rejected")?),
    };
    record(
        line,
        Fields {
            prompt,
            chosen,
            rejected,
            confidence: number("confidence")?,
            confidence_scale: number("confidence_scale")?,
            p_true: number("p_true")?,
            beta_true: number("beta_true")?,
        },
    )
}

/// Reads JSON lines (blank lines ignored; gzipped when the name ends in `.gz`). A malformed line is an error naming the line and the
/// field, unless `skip_bad`, which skips it and reports it in [`ReadReport::skipped`].
pub fn read_jsonl(path: &Path, skip_bad: bool) -> Result<ReadReport, DataError> {
    let io = |source| StoreError::Io { path: path.to_path_buf(), source };
    let file = std::fs::File::open(path).map_err(io)?;
    let reader: Box<dyn BufRead> = if path.extension().is_some_and(|e| e == "gz") {
        Box::new(std::io::BufReader::new(flate2::read::MultiGzDecoder::new(file)))
    } else {
        Box::new(std::io::BufReader::new(file))
    };
    let (mut records, mut skipped) = (vec![], vec![]);
    for (i, line) in reader.lines().enumerate() {
        let line = line.map_err(io)?;
        if line.trim().is_empty() {
            continue;
        }
        match json_record(i + 1, &line) {
            Ok(r) => records.push(r),
            Err(e) if skip_bad => skipped.push(e),
            Err(error) => return Err(DataError::Record { path: path.display().to_string(), error }),
        }
    }
    Ok(ReadReport { records, skipped })
}

/// Reads `path` by its extension: parquet, or JSON lines otherwise.
///
/// # Errors
/// As [`read_jsonl`] and [`read_parquet_records`].
pub fn read_records(path: &Path, skip_bad: bool) -> Result<ReadReport, DataError> {
    if path.extension().is_some_and(|e| e == "parquet") {
        read_parquet_records(path, skip_bad)
    } else {
        read_jsonl(path, skip_bad)
    }
}

/// Writes JSON lines, atomically.
pub fn write_jsonl(path: &Path, records: &[PreferenceRecord]) -> Result<(), StoreError> {
    crate::store::write_json_lines(path, records)
}

/// The records as a frame `prompt, chosen, rejected, confidence, confidence_scale, p_true,
/// beta_true` (nulls where absent).
pub fn records_frame(records: &[PreferenceRecord]) -> DataFrame {
    df!(
        "prompt" => records.iter().map(|r| r.prompt.as_str()).collect::<Vec<_>>(),
        "chosen" => records.iter().map(|r| r.chosen.as_str()).collect::<Vec<_>>(),
        "rejected" => records.iter().map(|r| r.rejected.as_str()).collect::<Vec<_>>(),
        "confidence" => records.iter().map(|r| r.confidence.map(u32::from)).collect::<Vec<_>>(),
        "confidence_scale" => records.iter().map(|r| r.confidence_scale.map(u32::from)).collect::<Vec<_>>(),
        "p_true" => records.iter().map(|r| r.p_true).collect::<Vec<_>>(),
        "beta_true" => records.iter().map(|r| r.beta_true).collect::<Vec<_>>(),
    )
    .expect("equal lengths")
}

/// Reads the parquet layout of [`records_frame`] (`prompt` may be absent: HH-RLHF dialogues;
/// `confidence`, `p_true`, `beta_true` optional), with the same errors and skipping as [`read_jsonl`].
pub fn read_parquet_records(path: &Path, skip_bad: bool) -> Result<ReadReport, DataError> {
    let (df, _) = crate::store::read_parquet(path)?;
    let pol = |source| StoreError::Polars { path: path.to_path_buf(), source };
    if let Ok(c) = df.column("chosen")
        && matches!(c.dtype(), DataType::List(_))
    {
        return Err(DataError::Record {
            path: path.display().to_string(),
            error: RecordError {
                line: 1,
                message: format!(
                    "column 'chosen' is a list ({}): TRL's conversational format is read from JSON lines \
                     (write it with `datasets`: `Dataset.to_json(\"prefs.jsonl\")`)",
                    c.dtype()
                ),
            },
        });
    }
    let opt_str = |name: &str| -> Result<Option<Vec<Option<String>>>, StoreError> {
        if df.column(name).is_err() {
            return Ok(None);
        }
        let c = df.column(name).map_err(pol)?.str().map_err(pol)?.clone();
        Ok(Some(c.iter().map(|s| s.map(str::to_string)).collect()))
    };
    let opt_num = |name: &str| -> Result<Option<Vec<Option<f64>>>, StoreError> {
        if df.column(name).is_err() {
            return Ok(None);
        }
        let c = df.column(name).map_err(pol)?.cast(&DataType::Float64).map_err(pol)?;
        Ok(Some(c.f64().map_err(pol)?.iter().collect()))
    };
    let (prompt, chosen, rejected) = (opt_str("prompt")?, opt_str("chosen")?, opt_str("rejected")?);
    let (confidence, scale) = (opt_num("confidence")?, opt_num("confidence_scale")?);
    let (p_true, beta_true) = (opt_num("p_true")?, opt_num("beta_true")?);
    let get = |v: &Option<Vec<Option<String>>>, i: usize| v.as_ref().and_then(|v| v[i].clone());
    let getn = |v: &Option<Vec<Option<f64>>>, i: usize| v.as_ref().and_then(|v| v[i]);
    let (mut records, mut skipped) = (vec![], vec![]);
    for i in 0..df.height() {
        match record(
            i + 1,
            Fields {
                prompt: get(&prompt, i),
                chosen: get(&chosen, i),
                rejected: get(&rejected, i),
                confidence: getn(&confidence, i),
                confidence_scale: getn(&scale, i),
                p_true: getn(&p_true, i),
                beta_true: getn(&beta_true, i),
            },
        ) {
            Ok(r) => records.push(r),
            Err(e) if skip_bad => skipped.push(e),
            Err(error) => return Err(DataError::Record { path: path.display().to_string(), error }),
        }
    }
    Ok(ReadReport { records, skipped })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Vec<PreferenceRecord> {
        vec![
            PreferenceRecord {
                prompt: "p1".into(),
                chosen: "a".into(),
                rejected: "b".into(),
                confidence: Some(3),
                confidence_scale: None,
                p_true: Some(0.8),
                beta_true: Some(1.0),
            },
            PreferenceRecord {
                prompt: "p2".into(),
                chosen: "c".into(),
                rejected: "d".into(),
                confidence: Some(7),
                confidence_scale: Some(9),
                p_true: None,
                beta_true: None,
            },
        ]
    }

    #[test]
    fn jsonl_and_parquet_round_trip_with_and_without_confidence() {
        let dir = tempfile::tempdir().unwrap();
        let jl = dir.path().join("d.jsonl");
        write_jsonl(&jl, &sample()).unwrap();
        let back = read_jsonl(&jl, false).unwrap();
        assert_eq!(back.records, sample());
        assert!(back.skipped.is_empty());
        let pq = dir.path().join("d.parquet");
        crate::store::write_parquet(&mut records_frame(&sample()), &pq, &serde_json::json!({})).unwrap();
        assert_eq!(read_parquet_records(&pq, false).unwrap().records, sample());
    }

    #[test]
    fn malformed_lines_name_the_line_and_field_or_are_skipped_and_counted() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.jsonl");
        std::fs::write(
            &p,
            "{\"prompt\":\"p\",\"chosen\":\"a\",\"rejected\":\"b\"}\n{\"prompt\":\"p\",\"chosen\":\"a\"}\n\nnot json\n\
             {\"prompt\":\"p\",\"chosen\":\"a\",\"rejected\":\"b\",\"confidence\":7}\n",
        )
        .unwrap();
        let e = read_jsonl(&p, false).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("'rejected'"), "{e}");
        let r = read_jsonl(&p, true).unwrap();
        assert_eq!(r.records.len(), 1);
        let lines: Vec<usize> = r.skipped.iter().map(|s| s.line).collect();
        assert_eq!(lines, vec![2, 4, 5]);
        assert!(r.skipped[2].message.contains("'confidence' = 7"), "{}", r.skipped[2].message);
    }

    /// The published layout of `openai/summarize_from_feedback`: the TL;DR prompt from `info`,
    /// chosen = `summaries[choice]`, the 1–9 confidence kept on its own scale, a CNN/DM article
    /// prompt, and a bad `choice` or confidence named.
    #[test]
    fn summarize_from_feedback_comparisons_are_read_as_published() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("comparisons.jsonl");
        let reddit = serde_json::json!({
            "info": {"id": "t3_a", "post": "I adopted a cat.", "title": "Cat?", "subreddit": "pets", "site": null},
            "summaries": [{"text": " got a cat", "policy": "sup1", "note": null},
                          {"text": " adopted a cat, happy", "policy": "ref", "note": null}],
            "choice": 1, "worker": "w1", "batch": "batch3", "split": "train", "extra": {"confidence": 8}
        });
        let news = serde_json::json!({
            "info": {"id": "c_b", "article": "Rain fell.", "title": "Weather", "site": "cnn"},
            "summaries": [{"text": " rain", "policy": "a"}, {"text": " sun", "policy": "b"}],
            "choice": 0, "extra": {}
        });
        let bad_choice = serde_json::json!({"info": {"post": "x"}, "summaries": [{"text": "a"}, {"text": "b"}], "choice": 2});
        let bad_conf = serde_json::json!({"info": {"post": "x"}, "summaries": [{"text": "a"}, {"text": "b"}],
            "choice": 0, "extra": {"confidence": 10}});
        std::fs::write(&p, format!("{reddit}\n{news}\n{bad_choice}\n{bad_conf}\n")).unwrap();
        let r = read_jsonl(&p, true).unwrap();
        assert_eq!(r.records.len(), 2);
        let a = &r.records[0];
        assert_eq!(a.prompt, "SUBREDDIT: r/pets\n\nTITLE: Cat?\n\nPOST: I adopted a cat.\n\nTL;DR:");
        assert_eq!((a.chosen.as_str(), a.rejected.as_str()), (" adopted a cat, happy", " got a cat"));
        assert_eq!((a.confidence, a.confidence_scale), (Some(8), Some(9)));
        let b = &r.records[1];
        assert_eq!(b.prompt, "TITLE: Weather\n\nRain fell.\n\nTL;DR:");
        assert_eq!((b.chosen.as_str(), b.confidence), (" rain", None));
        assert!(r.skipped[0].message.contains("'choice' = 2"), "{}", r.skipped[0]);
        assert!(r.skipped[1].message.contains("'extra.confidence' = 10"), "{}", r.skipped[1]);
        // The records round-trip through the TRL layout with their scale.
        let back = dir.path().join("back.jsonl");
        write_jsonl(&back, &r.records).unwrap();
        assert_eq!(read_jsonl(&back, false).unwrap().records, r.records);
    }

    #[test]
    fn hh_dialogues_split_at_the_last_shared_assistant_turn() {
        let c = "\n\nHuman: hi\n\nAssistant: hello\n\nHuman: name a fruit\n\nAssistant: apple";
        let r = "\n\nHuman: hi\n\nAssistant: hello\n\nHuman: name a fruit\n\nAssistant: a rock";
        let (p, a, b) = split_hh(c, r).unwrap();
        assert!(p.ends_with("name a fruit\n\nAssistant:"));
        assert_eq!((a.as_str(), b.as_str()), (" apple", " a rock"));
        let line = serde_json::json!({ "chosen": c, "rejected": r }).to_string();
        assert_eq!(json_record(1, &line).unwrap().chosen, " apple");
        assert!(split_hh("abc", "abd").is_none());
    }
}
