//! The path to a real judge, end to end: `adapref dpo` on a user's file (TRL's conversational
//! format) writes its samples as pairwise requests; a scripted judge answers them; `adapref
//! judge-import` reads the verdicts back into a win rate that equals the one computed from the
//! requests directly, with its interval; verdicts that do not answer the requests are refused.

use std::path::Path;
use std::process::Command;

use adapref::lang::{JudgeRequest, read_requests};

const EXE: &str = env!("CARGO_BIN_EXE_adapref");

/// A small conversational preference file: the assistant should answer with the colour asked.
fn write_data(path: &Path) {
    let colours = ["red", "blue", "green", "black", "white", "pink", "gold", "grey"];
    let mut lines = String::new();
    for i in 0..120 {
        let (c, o) = (colours[i % 8], colours[(i + 3) % 8]);
        lines.push_str(
            &serde_json::json!({
                "prompt": [{"role": "user", "content": format!("say {c}")}],
                "chosen": [{"role": "assistant", "content": c}],
                "rejected": [{"role": "assistant", "content": o}],
            })
            .to_string(),
        );
        lines.push('\n');
    }
    std::fs::write(path, lines).unwrap();
}

/// `adapref judge-import --run RUN --verdicts FILE`.
fn judge_import(run: &Path, verdicts: &Path) -> std::process::Output {
    Command::new(EXE)
        .args(["judge-import", "--run"])
        .arg(run)
        .arg("--verdicts")
        .arg(verdicts)
        .output()
        .unwrap()
}

/// The scripted judge: the shorter response wins, equal lengths tie.
fn verdict(r: &JudgeRequest) -> &'static str {
    match r.response_a.len().cmp(&r.response_b.len()) {
        std::cmp::Ordering::Less => "a",
        std::cmp::Ordering::Greater => "b",
        std::cmp::Ordering::Equal => "tie",
    }
}

#[test]
fn samples_export_to_an_external_judge_and_its_verdicts_import_as_a_win_rate() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("prefs.jsonl");
    write_data(&data);
    let config = dir.path().join("c.toml");
    let mut c = adapref::experiments::tiny(adapref::dpo::DpoMethod::Dpo, 0);
    c.data.path = Some(data);
    c.data.tokenizer = adapref::lang::TokenizerKind::Bytes;
    c.eval.win_prompts = 6;
    c.eval.samples_per_prompt = 2;
    c.eval.max_new_tokens = 8;
    std::fs::write(&config, toml::to_string(&c).unwrap()).unwrap();
    let run = dir.path().join("runs/r");
    let out =
        Command::new(EXE).args(["dpo", "--config"]).arg(&config).arg("--out").arg(&run).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));

    let requests = read_requests(&run.join("judge_requests.jsonl")).unwrap();
    // Both held-out splits, 6 prompts × 2 samples each, every comparison in both orders.
    assert_eq!(requests.len(), 2 * 6 * 2 * 2);
    assert!(
        requests.iter().all(|r| r.prompt.starts_with("\n\nHuman: say ") && r.prompt.ends_with("Assistant:"))
    );
    let (ab, ba) = (&requests[2], &requests[3]);
    assert_eq!(
        (ab.id.clone(), ba.id.clone()),
        (format!("{}-0-1-ab", ab.split), format!("{}-0-1-ba", ab.split))
    );
    assert_eq!((ab.model_a.as_str(), ba.model_a.as_str()), ("policy", "sft"));
    assert_eq!(
        (ab.response_a.as_str(), ab.response_b.as_str()),
        (ba.response_b.as_str(), ba.response_a.as_str())
    );

    // The scripted judge's verdicts, and the win rate they imply on the test split.
    let verdicts: String = requests
        .iter()
        .map(|r| format!("{}\n", serde_json::json!({"id": r.id, "winner": verdict(r)})))
        .collect();
    let vpath = dir.path().join("verdicts.jsonl");
    std::fs::write(&vpath, &verdicts).unwrap();
    // Length is order-free, so each comparison is decided the same way in both orders: the
    // policy's win when its response is shorter, its loss when longer, a tie when as long.
    let test: Vec<&JudgeRequest> =
        requests.iter().filter(|r| r.split == "test" && r.model_a == "policy").collect();
    let score = |r: &JudgeRequest| match verdict(r) {
        "a" => 1.0,
        "b" => 0.0,
        _ => 0.5,
    };
    let want = test.iter().map(|r| score(r)).sum::<f64>() / test.len() as f64;

    let out = judge_import(&run, &vpath);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let table = std::fs::read_to_string(run.join("judge_table.md")).unwrap();
    assert_eq!(String::from_utf8_lossy(&out.stdout), table);
    let test_row = table.lines().find(|l| l.starts_with("| test")).unwrap();
    assert!(test_row.contains(&format!("{:.1}%", 100.0 * want)), "{test_row} lacks {want}");
    assert!(test_row.contains("| 6 | 12 |"), "{test_row}");
    let (frame, _) = adapref::store::read_parquet(&run.join("judgments.parquet")).unwrap();
    assert_eq!(frame.height(), requests.len() / 2);

    // Verdicts that do not answer the requests one to one are refused, by name.
    let mut lines: Vec<&str> = verdicts.lines().collect();
    lines.pop();
    std::fs::write(&vpath, lines.join("\n")).unwrap();
    let e = judge_import(&run, &vpath);
    assert!(!e.status.success());
    assert!(
        String::from_utf8_lossy(&e.stderr).contains("1 of 48 requests have no verdict"),
        "{}",
        String::from_utf8_lossy(&e.stderr)
    );
    std::fs::write(
        &vpath,
        format!("{}\n{{\"id\": \"{}\", \"winner\": \"left\"}}\n", lines.join("\n"), requests[47].id),
    )
    .unwrap();
    let e = judge_import(&run, &vpath);
    assert!(
        String::from_utf8_lossy(&e.stderr).contains("line 48: winner = \"left\""),
        "{}",
        String::from_utf8_lossy(&e.stderr)
    );
}

/// The paper's rule (Appendix C.2): a response wins only if it wins in both orders; a judge
/// that always picks the first response (pure position bias) gives every comparison a tie.
#[test]
fn a_win_needs_both_orders_and_position_bias_ties() {
    use adapref::lang::{Verdict, resolve, win_rates};
    let req = |id: &str, policy_first: bool| JudgeRequest {
        id: id.into(),
        split: "test".into(),
        prompt: "p".into(),
        response_a: if policy_first { "pol" } else { "sft" }.into(),
        response_b: if policy_first { "sft" } else { "pol" }.into(),
        model_a: if policy_first { "policy" } else { "sft" }.into(),
        model_b: if policy_first { "sft" } else { "policy" }.into(),
    };
    let requests: Vec<JudgeRequest> = (0..3)
        .flat_map(|i| [req(&format!("test-{i}-0-ab"), true), req(&format!("test-{i}-0-ba"), false)])
        .collect();
    let v = |id: &str, w: &str| Verdict { id: id.into(), winner: w.into() };
    // Prompt 0: the policy wins both orders; 1: SFT wins both; 2: the first response wins twice.
    let verdicts = vec![
        v("test-0-0-ab", "a"),
        v("test-0-0-ba", "b"),
        v("test-1-0-ab", "b"),
        v("test-1-0-ba", "a"),
        v("test-2-0-ab", "a"),
        v("test-2-0-ba", "a"),
    ];
    let judged = resolve(&requests, &verdicts).unwrap();
    assert_eq!(judged.iter().map(|j| j.policy_score).collect::<Vec<_>>(), vec![1.0, 0.0, 0.5]);
    let r = &win_rates(&judged)[0];
    assert_eq!((r.prompts, r.n, r.wins, r.ties, r.losses), (3, 3, 1, 1, 1));
    assert!((r.win_rate - 0.5).abs() < 1e-12 && r.lo < 0.5 && r.hi > 0.5);
    let biased: Vec<Verdict> = requests.iter().map(|q| v(&q.id, "a")).collect();
    assert!(resolve(&requests, &biased).unwrap().iter().all(|j| j.policy_score == 0.5));
    let mut twice = verdicts.clone();
    twice.push(v("test-0-0-ab", "b"));
    assert!(
        resolve(&requests, &twice).unwrap_err().to_string().contains("two verdicts for id \"test-0-0-ab\"")
    );
}
