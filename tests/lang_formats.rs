//! The preference reader on files in the published layouts users have: TRL's conversational
//! format (explicit and implicit prompt, multi-turn, multi-part content), TRL's standard
//! implicit-prompt text, and HH-RLHF's raw gzipped dialogues. The fixtures under
//! `tests/fixtures/prefs/` are a handful of rows written here in those layouts (not copied
//! from the data sets), with Unicode, an empty response, a 10,000-character one, and one
//! malformed row per fault.

use std::path::PathBuf;

use adapref::lang::{PreferenceRecord, read_jsonl, read_records, write_jsonl};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/prefs").join(name)
}

fn triple(r: &PreferenceRecord) -> (&str, &str, &str) {
    (r.prompt.as_str(), r.chosen.as_str(), r.rejected.as_str())
}

#[test]
fn trl_conversational_records_render_in_the_hh_turn_layout() {
    let r = read_records(&fixture("trl_conversational.jsonl"), false).unwrap();
    assert!(r.skipped.is_empty());
    assert_eq!(r.records.len(), 4);
    assert_eq!(
        triple(&r.records[0]),
        ("\n\nHuman: What color is the sky?\n\nAssistant:", " It is blue.", " It is green.")
    );
    // Multi-turn with a system message and Unicode.
    assert_eq!(
        triple(&r.records[1]),
        (
            "\n\nSystem: Answer briefly.\n\nHuman: Name a prime.\n\nAssistant: Seven.\n\nHuman: Another, in Japanese?\n\nAssistant:",
            " 五 (go) — five.",
            " 四 (yon)."
        )
    );
    // Multi-part text content is joined; an empty response is a valid (empty) response.
    assert_eq!(triple(&r.records[2]), ("\n\nHuman: Say hi.\n\nAssistant:", " hi", ""));
    // A 10,000-character response is read whole (truncation is the tokenizer's, later).
    assert_eq!(r.records[3].chosen.len(), 1 + 10_000);
    // Written back in the plain TRL layout, the records read back the same.
    let dir = tempfile::tempdir().unwrap();
    let back = dir.path().join("back.jsonl");
    write_jsonl(&back, &r.records).unwrap();
    assert_eq!(read_jsonl(&back, false).unwrap().records, r.records);
}

#[test]
fn trl_implicit_prompts_are_the_shared_messages_or_characters() {
    let r = read_records(&fixture("trl_conversational_implicit.jsonl"), false).unwrap();
    assert_eq!(
        triple(&r.records[0]),
        ("\n\nHuman: What color is the sky?\n\nAssistant:", " It is blue.", " It is green.")
    );
    assert_eq!(
        triple(&r.records[1]),
        ("\n\nHuman: Hi\n\nAssistant: Hello!\n\nHuman: Café or thé?\n\nAssistant:", " Café ☕", " Neither.")
    );
    // TRL's standard implicit prompt: the shared characters, the space before the first
    // difference left to the responses.
    let s = read_records(&fixture("trl_standard_implicit.jsonl"), false).unwrap();
    assert_eq!(triple(&s.records[0]), ("The sky is", " blue.", " green."));
    assert_eq!(triple(&s.records[1]), ("Über alles:", " ja", " nein"));
}

#[test]
fn hh_rlhf_raw_gzipped_dialogues_split_at_the_last_shared_assistant_turn() {
    let r = read_records(&fixture("hh_rlhf_train.jsonl.gz"), false).unwrap();
    assert_eq!(r.records.len(), 3);
    assert_eq!(
        triple(&r.records[0]),
        (
            "\n\nHuman: What is a good name for a cat?\n\nAssistant:",
            " Miso is a nice one.",
            " Cats do not need names."
        )
    );
    let multi = &r.records[1];
    assert!(multi.prompt.ends_with("\n\nHuman: Translate 'merci'.\n\nAssistant:"), "{:?}", multi.prompt);
    assert_eq!((multi.chosen.as_str(), multi.rejected.as_str()), (" It means “thank you”.", " No."));
    // An empty chosen response (the dialogue ends at the assistant's cue).
    assert_eq!((r.records[2].chosen.as_str(), r.records[2].rejected.as_str()), ("", " Knock knock."));
}

/// One fault per row, each named with its line and field; the good row reads, and skipping
/// counts every bad one.
#[test]
fn malformed_conversational_rows_are_named_by_line_and_field() {
    let path = fixture("trl_conversational_bad.jsonl");
    let strict = read_jsonl(&path, false).unwrap_err().to_string();
    assert!(strict.contains("line 2") && strict.contains("chosen[0] has no 'role'"), "{strict}");
    let r = read_jsonl(&path, true).unwrap();
    assert_eq!(r.records.len(), 1);
    let msg: Vec<(usize, &str)> = r.skipped.iter().map(|e| (e.line, e.message.as_str())).collect();
    let want = [
        (2, "chosen[0] has no 'role'"),
        (3, "chosen[0].content = 3 is not a string or a list of text parts"),
        (4, "chosen[0].content[0] is a 'image' part: only text parts can be read"),
        (5, "'chosen'/'rejected' share no first message"),
        (6, "field 'rejected' = \"b\" is not a list of messages"),
        (7, "field 'prompt' is an empty list"),
        (8, "field 'chosen' has no message after the prompt"),
    ];
    assert_eq!(msg.len(), want.len(), "{msg:?}");
    for ((line, m), (wl, wm)) in msg.iter().zip(want) {
        assert_eq!(*line, wl);
        assert!(m.contains(wm), "line {line}: {m:?} lacks {wm:?}");
    }
}

#[test]
fn standard_text_without_a_shared_beginning_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("x.jsonl");
    std::fs::write(
        &p,
        "{\"chosen\": \"yes\", \"rejected\": \"no\"}\n{\"chosen\": \"same\", \"rejected\": \"same\"}\n",
    )
    .unwrap();
    let r = read_jsonl(&p, true).unwrap();
    assert!(r.records.is_empty());
    assert!(r.skipped[0].message.contains("share no beginning"), "{}", r.skipped[0]);
    assert!(r.skipped[1].message.contains("equal or one begins the other"), "{}", r.skipped[1]);
}

/// `openai/summarize_from_feedback` comparisons in their published layout: a Reddit post with
/// Unicode and paragraphs, a CNN/DM article, an empty summary, a 20,000-character post, and a
/// `choice` written as a string (refused by name).
#[test]
fn summarize_from_feedback_comparisons_read_in_their_published_layout() {
    let path = fixture("summarize_comparisons.jsonl");
    let strict = read_jsonl(&path, false).unwrap_err().to_string();
    assert!(strict.contains("line 5") && strict.contains("field 'choice' = \"1\" is not 0 or 1"), "{strict}");
    let r = read_jsonl(&path, true).unwrap();
    assert_eq!((r.records.len(), r.skipped.len()), (4, 1));
    let a = &r.records[0];
    assert_eq!(
        a.prompt,
        "SUBREDDIT: r/relationships\n\nTITLE: Flatmate eats my food (22F)\n\nPOST: My flatmate keeps eating my food.\n\nI've labelled it — still gone. Ideas?\n\nTL;DR:"
    );
    assert_eq!(
        (a.chosen.as_str(), a.confidence, a.confidence_scale),
        (" flatmate eats my labelled food, what do I do?", Some(7), Some(9))
    );
    let b = &r.records[1];
    assert_eq!(
        b.prompt,
        "TITLE: Snow closes Zürich airport\n\nZürich (CNN) — Snow closed the airport for six hours on Tuesday.\n\nTL;DR:"
    );
    assert_eq!(
        (b.chosen.as_str(), b.rejected.as_str(), b.confidence),
        (" snow shut Zürich's airport for six hours", " airport open", None)
    );
    assert_eq!((r.records[2].rejected.as_str(), r.records[2].confidence), ("", None));
    assert!(r.records[3].prompt.len() > 20_000);
}
