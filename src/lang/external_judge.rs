//! An external judge's win rate (the paper's headline metric is a judge model's): a run's final
//! samples, the policy's and the SFT reference's for each held-out prompt, written as pairwise
//! requests, and the judge's verdicts read back into a win rate with its interval.
//!
//! The request layout is the pairwise one judge tools take, one JSON object per line:
//!
//! ```json
//! {"id": "test-17-2-ba", "split": "test", "prompt": "…", "response_a": "…", "response_b": "…",
//!  "model_a": "sft", "model_b": "policy"}
//! ```
//!
//! As in the paper's judging (Appendix C.2: "the order of responses is switched and a response
//! only counts for win if it wins in both orders"), every comparison is asked in both orders
//! (`…-ab`: the policy's response first, `…-ba`: SFT's first); `model_a`/`model_b` say which is
//! which and need not be shown to the judge. The verdicts are one JSON object per line, `{"id":
//! …, "winner": "a" | "b" | "tie"}`, every request judged once.
//!
//! A comparison is the policy's win when it wins in both orders, its loss when SFT wins in
//! both, a tie otherwise. The win rate of the policy over SFT is `(wins + ties / 2) / n` over
//! every (prompt, sample) comparison; its 95% interval is Student's t over the prompts' mean
//! scores (the samples of one prompt are not independent, so the prompt is the unit).

use std::collections::BTreeMap;
use std::io::BufRead;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::result::LangResult;
use crate::store::StoreError;

/// One pairwise request.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JudgeRequest {
    /// `<split>-<prompt index in the split>-<sample>`.
    pub id: String,
    /// `"val"` or `"test"`.
    pub split: String,
    /// The prompt both responses answer.
    pub prompt: String,
    /// The response shown first.
    pub response_a: String,
    /// The response shown second.
    pub response_b: String,
    /// `"policy"` or `"sft"`: whose response `a` is.
    pub model_a: String,
    /// The other.
    pub model_b: String,
}

/// The requests for `result`'s final samples, each comparison in both orders; each held-out
/// prompt was sampled `samples_per_prompt` times in a row (`<split>-<i>-<k>-ab|ba`: the
/// split's i-th prompt, its k-th sample, the order).
pub fn judge_requests(result: &LangResult, samples_per_prompt: usize) -> Vec<JudgeRequest> {
    let mut position: BTreeMap<&str, usize> = BTreeMap::new();
    let per = samples_per_prompt.max(1);
    let mut out = Vec::with_capacity(2 * result.samples.len());
    for s in &result.samples {
        let at = position.entry(s.split).or_insert(0);
        let (prompt_i, sample_k) = (*at / per, *at % per);
        *at += 1;
        for (order, (a, b), (ma, mb)) in
            [("ab", (&s.policy, &s.sft), ("policy", "sft")), ("ba", (&s.sft, &s.policy), ("sft", "policy"))]
        {
            out.push(JudgeRequest {
                id: format!("{}-{prompt_i}-{sample_k}-{order}", s.split),
                split: s.split.to_string(),
                prompt: s.prompt.clone(),
                response_a: a.text.clone(),
                response_b: b.text.clone(),
                model_a: ma.into(),
                model_b: mb.into(),
            });
        }
    }
    out
}

/// What went wrong reading requests or verdicts.
#[derive(Debug, thiserror::Error)]
pub enum JudgeError {
    /// Filesystem failure.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// A line that is not what the layout says.
    #[error("{path}: line {line}: {message}")]
    Line { path: String, line: usize, message: String },
    /// The verdicts do not answer the requests one to one.
    #[error("{0}")]
    Mismatch(String),
}

/// One verdict.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Verdict {
    /// The request's id.
    pub id: String,
    /// `"a"`, `"b"` or `"tie"`.
    pub winner: String,
}

fn read_lines<T: serde::de::DeserializeOwned>(
    path: &Path,
    check: impl Fn(&T) -> Result<(), String>,
) -> Result<Vec<T>, JudgeError> {
    let io = |source| StoreError::Io { path: path.to_path_buf(), source };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut rows = vec![];
    for (i, line) in std::io::BufReader::new(file).lines().enumerate() {
        let line = line.map_err(io)?;
        if line.trim().is_empty() {
            continue;
        }
        let bad =
            |message: String| JudgeError::Line { path: path.display().to_string(), line: i + 1, message };
        let row: T = serde_json::from_str(&line).map_err(|e| bad(e.to_string()))?;
        check(&row).map_err(bad)?;
        rows.push(row);
    }
    Ok(rows)
}

/// Reads requests written by [`write_lines`] of [`judge_requests`].
///
/// # Errors
/// An unreadable file or a line not in the request layout, named by line.
pub fn read_requests(path: &Path) -> Result<Vec<JudgeRequest>, JudgeError> {
    read_lines(path, |r: &JudgeRequest| {
        let models = [r.model_a.as_str(), r.model_b.as_str()];
        if models == ["policy", "sft"] || models == ["sft", "policy"] {
            Ok(())
        } else {
            Err(format!("model_a/model_b = {models:?}: expected \"policy\" and \"sft\""))
        }
    })
}

/// Reads verdicts `{"id", "winner"}`.
///
/// # Errors
/// An unreadable file, a line that is not a verdict, or a winner other than `a`, `b`, `tie`,
/// named by line and value.
pub fn read_verdicts(path: &Path) -> Result<Vec<Verdict>, JudgeError> {
    read_lines(path, |v: &Verdict| match v.winner.as_str() {
        "a" | "b" | "tie" => Ok(()),
        w => Err(format!("winner = {w:?}: expected \"a\", \"b\" or \"tie\"")),
    })
}

/// One comparison, its two orders resolved to the policy's side.
#[derive(Clone, Debug, PartialEq)]
pub struct Judged {
    /// `<split>-<i>-<k>`.
    pub id: String,
    /// `"val"` or `"test"`.
    pub split: String,
    /// The prompt.
    pub prompt: String,
    /// Whether the policy's response won with its response first and with it second.
    pub policy_won: [bool; 2],
    /// Whether SFT's response won in each order.
    pub sft_won: [bool; 2],
    /// The policy's score: 1 a win in both orders, 0 a loss in both, ½ otherwise.
    pub policy_score: f64,
}

/// Each comparison with its two verdicts.
///
/// # Errors
/// A verdict for an unknown id, two for one id, or requests left without one, named (the first
/// few ids).
pub fn resolve(requests: &[JudgeRequest], verdicts: &[Verdict]) -> Result<Vec<Judged>, JudgeError> {
    let mut by_id: BTreeMap<&str, &Verdict> = BTreeMap::new();
    let known: std::collections::BTreeSet<&str> = requests.iter().map(|r| r.id.as_str()).collect();
    for v in verdicts {
        if !known.contains(v.id.as_str()) {
            return Err(JudgeError::Mismatch(format!("verdict for id {:?}, which no request has", v.id)));
        }
        if by_id.insert(v.id.as_str(), v).is_some() {
            return Err(JudgeError::Mismatch(format!("two verdicts for id {:?}", v.id)));
        }
    }
    let missing: Vec<&str> =
        requests.iter().map(|r| r.id.as_str()).filter(|id| !by_id.contains_key(id)).collect();
    if !missing.is_empty() {
        let first: Vec<&str> = missing.iter().take(3).copied().collect();
        return Err(JudgeError::Mismatch(format!(
            "{} of {} requests have no verdict (first: {})",
            missing.len(),
            requests.len(),
            first.join(", ")
        )));
    }
    let mut out: Vec<Judged> = vec![];
    let mut index: BTreeMap<String, usize> = BTreeMap::new();
    for r in requests {
        let id = r.id.rsplit_once('-').map_or(r.id.as_str(), |(c, _)| c).to_string();
        let policy_first = r.model_a == "policy";
        let order = usize::from(!policy_first);
        let winner = by_id[r.id.as_str()].winner.as_str();
        let i = *index.entry(id.clone()).or_insert_with(|| {
            out.push(Judged {
                id,
                split: r.split.clone(),
                prompt: r.prompt.clone(),
                policy_won: [false; 2],
                sft_won: [false; 2],
                policy_score: 0.5,
            });
            out.len() - 1
        });
        let (first_won, second_won) = (winner == "a", winner == "b");
        let j = &mut out[i];
        j.policy_won[order] = if policy_first { first_won } else { second_won };
        j.sft_won[order] = if policy_first { second_won } else { first_won };
    }
    for j in &mut out {
        j.policy_score = if j.policy_won == [true; 2] {
            1.0
        } else if j.sft_won == [true; 2] {
            0.0
        } else {
            0.5
        };
    }
    Ok(out)
}

/// The judge's win rate on one split.
#[derive(Clone, Debug, PartialEq)]
pub struct JudgeWinRate {
    /// `"val"` or `"test"`.
    pub split: String,
    /// Prompts judged.
    pub prompts: usize,
    /// Comparisons.
    pub n: usize,
    /// The policy's wins, ties and losses.
    pub wins: usize,
    /// Ties.
    pub ties: usize,
    /// Losses.
    pub losses: usize,
    /// `(wins + ties / 2) / n`.
    pub win_rate: f64,
    /// 95% Student-t interval over the prompts' mean scores (NaN with fewer than 2 prompts).
    pub lo: f64,
    /// Its upper end.
    pub hi: f64,
}

/// Per split (in order of first appearance), the win rate and its interval.
pub fn win_rates(judged: &[Judged]) -> Vec<JudgeWinRate> {
    let mut splits: Vec<&str> = vec![];
    for j in judged {
        if !splits.contains(&j.split.as_str()) {
            splits.push(&j.split);
        }
    }
    splits
        .into_iter()
        .map(|split| {
            let rows: Vec<&Judged> = judged.iter().filter(|j| j.split == split).collect();
            let mut per_prompt: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
            for j in &rows {
                let prompt = j.id.rsplit_once('-').map_or(j.id.as_str(), |(p, _)| p);
                per_prompt.entry(prompt).or_default().push(j.policy_score);
            }
            let means: Vec<f64> =
                per_prompt.values().map(|v| v.iter().sum::<f64>() / v.len() as f64).collect();
            let count = |s: f64| rows.iter().filter(|j| j.policy_score == s).count();
            let n = rows.len();
            let win_rate = rows.iter().map(|j| j.policy_score).sum::<f64>() / n.max(1) as f64;
            let ci = crate::stats::t_interval(&means, 0.95);
            JudgeWinRate {
                split: split.to_string(),
                prompts: means.len(),
                n,
                wins: count(1.0),
                ties: count(0.5),
                losses: count(0.0),
                win_rate,
                lo: ci.lo,
                hi: ci.hi,
            }
        })
        .collect()
}

/// The resolved comparisons as a frame: `id, split, prompt, policy_won_first,
/// policy_won_second, sft_won_first, sft_won_second, policy_score` (first/second: the order
/// with the policy's response first, then second).
pub fn judgments_frame(judged: &[Judged]) -> polars::prelude::DataFrame {
    use polars::prelude::*;
    let b = |f: fn(&Judged) -> bool| judged.iter().map(f).collect::<Vec<_>>();
    df!(
        "id" => judged.iter().map(|j| j.id.clone()).collect::<Vec<_>>(),
        "split" => judged.iter().map(|j| j.split.clone()).collect::<Vec<_>>(),
        "prompt" => judged.iter().map(|j| j.prompt.clone()).collect::<Vec<_>>(),
        "policy_won_first" => b(|j| j.policy_won[0]),
        "policy_won_second" => b(|j| j.policy_won[1]),
        "sft_won_first" => b(|j| j.sft_won[0]),
        "sft_won_second" => b(|j| j.sft_won[1]),
        "policy_score" => judged.iter().map(|j| j.policy_score).collect::<Vec<_>>(),
    )
    .expect("equal lengths")
}
