//! TRL's conversational preference format: `prompt`, `chosen` and `rejected` as lists of
//! messages `{"role": …, "content": …}`, with an explicit prompt
//!
//! ```json
//! {"prompt":   [{"role": "user", "content": "What color is the sky?"}],
//!  "chosen":   [{"role": "assistant", "content": "It is blue."}],
//!  "rejected": [{"role": "assistant", "content": "It is green."}]}
//! ```
//!
//! or with an implicit one (no `prompt`: both sides are the whole conversation, and the prompt
//! is the messages they share from the start, as TRL's `extract_prompt` takes it).
//!
//! A message's `content` is a string or a list of parts `{"type": "text", "text": …}` (other
//! part types, such as images, are refused by name). The messages become text by one fixed
//! template, HH-RLHF's, so that a conversational file and HH-RLHF's raw dialogues read alike:
//! each message is `"\n\n{Role}: {content}"` with `user` → `Human`, `assistant` → `Assistant`
//! and any other role capitalised (`system` → `System`); when both responses begin with an
//! assistant message, the prompt ends with the generation cue `"\n\nAssistant:"` and that
//! message is `" " + content` (HH-RLHF's split), later messages keep the turn layout. A model with its own chat template (a
//! pretrained one) should be given files rendered with that template instead: this one is
//! adapref's, for its own tokenizers.

use serde_json::{Map, Value};

use super::record::RecordError;

/// One message of a conversation.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Message {
    /// `user`, `assistant`, `system`, …
    pub role: String,
    /// Its text (the text parts, joined).
    pub content: String,
}

/// Whether a record's `chosen` is a list of messages (the conversational format).
pub fn is_conversational(obj: &Map<String, Value>) -> bool {
    obj.get("chosen").is_some_and(Value::is_array)
}

/// The messages of field `field`, or what is wrong with them, naming the field and the message.
pub fn messages(field: &str, v: &Value) -> Result<Vec<Message>, String> {
    let list =
        v.as_array().ok_or_else(|| format!("field '{field}' = {} is not a list of messages", short(v)))?;
    list.iter()
        .enumerate()
        .map(|(i, m)| {
            let at = format!("{field}[{i}]");
            let o = m.as_object().ok_or_else(|| format!("{at} = {} is not a message object", short(m)))?;
            let role = match o.get("role") {
                Some(Value::String(r)) if !r.trim().is_empty() => r.clone(),
                Some(other) => return Err(format!("{at}.role = {} is not a non-empty string", short(other))),
                None => return Err(format!("{at} has no 'role'")),
            };
            let content = match o.get("content") {
                Some(Value::String(s)) => s.clone(),
                Some(Value::Array(parts)) => text_parts(&at, parts)?,
                Some(other) => {
                    return Err(format!(
                        "{at}.content = {} is not a string or a list of text parts",
                        short(other)
                    ));
                }
                None => return Err(format!("{at} has no 'content'")),
            };
            Ok(Message { role, content })
        })
        .collect()
}

/// The text of a multi-part content, its text parts joined by nothing (as chat templates do).
fn text_parts(at: &str, parts: &[Value]) -> Result<String, String> {
    let mut s = String::new();
    for (j, p) in parts.iter().enumerate() {
        match (p.get("type").and_then(Value::as_str), p.get("text").and_then(Value::as_str)) {
            (Some("text"), Some(t)) => s.push_str(t),
            (Some(kind), _) if kind != "text" => {
                return Err(format!("{at}.content[{j}] is a '{kind}' part: only text parts can be read"));
            }
            _ => {
                return Err(format!(
                    "{at}.content[{j}] = {} is not a text part {{\"type\": \"text\", \"text\": …}}",
                    short(p)
                ));
            }
        }
    }
    Ok(s)
}

/// A value for an error message: its JSON, cut to 60 characters.
fn short(v: &Value) -> String {
    let s = v.to_string();
    if s.chars().count() <= 60 { s } else { s.chars().take(57).collect::<String>() + "..." }
}

/// The template's name of a role.
fn speaker(role: &str) -> String {
    match role {
        "user" => "Human".into(),
        "assistant" => "Assistant".into(),
        other => {
            let mut c = other.chars();
            c.next().map_or_else(String::new, |f| f.to_uppercase().collect::<String>() + c.as_str())
        }
    }
}

/// The prompt's text: every message as `"\n\n{Role}: {content}"`, then, with `cue`, the
/// generation cue `"\n\nAssistant:"`.
pub fn render_prompt(prompt: &[Message], cue: bool) -> String {
    let mut s: String = prompt.iter().map(|m| format!("\n\n{}: {}", speaker(&m.role), m.content)).collect();
    if cue {
        s.push_str("\n\nAssistant:");
    }
    s
}

/// A response's text: `" " + content` for its first (assistant) message when the prompt ended
/// with the generation cue (`""` for an empty one, as HH-RLHF's dialogues end at the cue);
/// every other message in the template's turn layout.
pub fn render_response(response: &[Message], after_cue: bool) -> String {
    let mut s = String::new();
    for (i, m) in response.iter().enumerate() {
        if i == 0 && after_cue && m.role == "assistant" {
            if !m.content.is_empty() {
                s.push(' ');
                s.push_str(&m.content);
            }
        } else {
            s.push_str(&format!("\n\n{}: {}", speaker(&m.role), m.content));
        }
    }
    s
}

/// The prompt, chosen and rejected texts of a conversational record (explicit or implicit
/// prompt), or what is wrong, naming the field.
pub fn conversational_texts(
    line: usize,
    obj: &Map<String, Value>,
) -> Result<(String, String, String), RecordError> {
    let err = |message: String| RecordError { line, message };
    let field = |k: &str| -> Result<Vec<Message>, RecordError> {
        let v =
            obj.get(k).ok_or_else(|| err(format!("field '{k}' is missing (expected a list of messages)")))?;
        messages(k, v).map_err(&err)
    };
    let (mut chosen, mut rejected) = (field("chosen")?, field("rejected")?);
    let prompt = match obj.get("prompt") {
        Some(Value::Null) | None => {
            // Implicit prompt: the messages both sides share from the start.
            let shared = chosen.iter().zip(&rejected).take_while(|(a, b)| a == b).count();
            if shared == 0 {
                return Err(err(
                    "field 'prompt' is missing and 'chosen'/'rejected' share no first message to take it from".into(),
                ));
            }
            let prompt: Vec<Message> = chosen.drain(..shared).collect();
            rejected.drain(..shared);
            prompt
        }
        Some(v) => {
            let p = messages("prompt", v).map_err(&err)?;
            if p.is_empty() {
                return Err(err("field 'prompt' is an empty list (expected at least one message)".into()));
            }
            p
        }
    };
    for (k, side) in [("chosen", &chosen), ("rejected", &rejected)] {
        if side.is_empty() {
            return Err(err(format!("field '{k}' has no message after the prompt (expected the response)")));
        }
    }
    let cue = chosen[0].role == "assistant" && rejected[0].role == "assistant";
    Ok((render_prompt(&prompt, cue), render_response(&chosen, cue), render_response(&rejected, cue)))
}
