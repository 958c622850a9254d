//! The `openai/summarize_from_feedback` comparisons (Stiennon et al., 2020), the TL;DR data of the
//! paper's summarisation study, read from its JSON lines as published:
//!
//! ```json
//! {"info": {"id": "t3_x", "post": "…", "title": "…", "subreddit": "relationships"},
//!  "summaries": [{"text": " one summary", "policy": "…", "note": null},
//!                {"text": " another", "policy": "…", "note": null}],
//!  "choice": 1, "worker": "w", "batch": "batch3", "split": "train",
//!  "extra": {"confidence": 8}}
//! ```
//!
//! - the prompt is OpenAI's TL;DR format, `SUBREDDIT: r/{subreddit}\n\nTITLE: {title}\n\nPOST:
//!   {post}\n\nTL;DR:`; a CNN/DM record (an `article` instead of a `post`) becomes
//!   `TITLE: {title}\n\n{article}\n\nTL;DR:` as in TRL's `tldr_preference.py`;
//! - chosen is `summaries[choice]`, rejected the other (texts kept as published, leading space
//!   included);
//! - the labeller's `extra.confidence` is kept on **its own scale**, an integer 1–9
//!   ([`CONFIDENCE_SCALE`]; recorded as the record's `confidence_scale`), not mapped onto the
//!   1–4 of the TRL layout: how it relates to `choice` is not documented with the data set, so
//!   adapref does not reinterpret it.

use serde_json::{Map, Value};

use super::record::{PreferenceRecord, RecordError};

/// The top of the data set's confidence scale (1 to 9).
pub const CONFIDENCE_SCALE: u8 = 9;

/// Whether a JSON object is in this layout (it has `summaries` and `choice`).
pub fn is_summarize(obj: &Map<String, Value>) -> bool {
    obj.contains_key("summaries") && obj.contains_key("choice")
}

/// One comparison as a preference record, or what is wrong with it (naming the field).
pub fn summarize_record(line: usize, obj: &Map<String, Value>) -> Result<PreferenceRecord, RecordError> {
    let err = |message: String| RecordError { line, message };
    let info = obj
        .get("info")
        .and_then(Value::as_object)
        .ok_or_else(|| err("field 'info' is missing (expected an object)".into()))?;
    let text = |o: &Map<String, Value>, k: &str| o.get(k).and_then(Value::as_str).map(str::to_string);
    let title = text(info, "title").unwrap_or_default();
    let prompt = match (text(info, "post"), text(info, "article")) {
        (Some(post), _) => {
            let sub = text(info, "subreddit").unwrap_or_default();
            format!("SUBREDDIT: r/{sub}\n\nTITLE: {title}\n\nPOST: {post}\n\nTL;DR:")
        }
        (None, Some(article)) => format!("TITLE: {title}\n\n{article}\n\nTL;DR:"),
        (None, None) => return Err(err("field 'info' has neither 'post' nor 'article'".into())),
    };
    let summaries = obj
        .get("summaries")
        .and_then(Value::as_array)
        .filter(|s| s.len() == 2)
        .ok_or_else(|| err("field 'summaries' is not a list of two summaries".into()))?;
    let summary = |i: usize| {
        summaries[i]
            .get("text")
            .and_then(Value::as_str)
            .map(str::to_string)
            .ok_or_else(|| err(format!("field 'summaries[{i}].text' is missing (expected a string)")))
    };
    let choice = match obj.get("choice").and_then(Value::as_u64) {
        Some(c @ (0 | 1)) => c as usize,
        _ => {
            return Err(err(format!(
                "field 'choice' = {} is not 0 or 1",
                obj.get("choice").unwrap_or(&Value::Null)
            )));
        }
    };
    let confidence = match obj.get("extra").and_then(|e| e.get("confidence")) {
        None | Some(Value::Null) => None,
        Some(Value::Number(n))
            if n.as_u64().is_some_and(|c| (1..=u64::from(CONFIDENCE_SCALE)).contains(&c)) =>
        {
            n.as_u64().map(|c| c as u8)
        }
        Some(other) => {
            return Err(err(format!(
                "field 'extra.confidence' = {other} is outside 1..={CONFIDENCE_SCALE} (expected an integer)"
            )));
        }
    };
    Ok(PreferenceRecord {
        prompt,
        chosen: summary(choice)?,
        rejected: summary(1 - choice)?,
        confidence,
        confidence_scale: confidence.map(|_| CONFIDENCE_SCALE),
        p_true: None,
        beta_true: None,
    })
}
