//! A language run's directory: `config.toml`, the frames (steps, evaluations, pairs, samples,
//! the SFT log when SFT ran here) and, last, the completion marker.

use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::config::{LangConfig, LangError};
use super::external_judge::judge_requests;
use super::result::{LangResult, PairOutcome, PrefEval, PrefStep};
use super::sft::sft_frame;
use super::synthetic::gold_reward;
use crate::store::{col, file, write_atomic, write_parquet};

/// Preference steps as a frame, TRL's metric names.
pub fn steps_frame(steps: &[PrefStep]) -> DataFrame {
    use col::lang as L;
    let col = |f: fn(&PrefStep) -> f64| steps.iter().map(f).collect::<Vec<f64>>();
    df!(
        L::STEP => steps.iter().map(|s| s.step as u64).collect::<Vec<_>>(),
        L::EPOCH => steps.iter().map(|s| s.epoch as u64).collect::<Vec<_>>(),
        L::LR => col(|s| s.lr),
        L::LOSS => col(|s| s.loss),
        L::LOSS_FIT => col(|s| s.loss_fit),
        L::REWARDS_CHOSEN => col(|s| s.rewards_chosen),
        L::REWARDS_REJECTED => col(|s| s.rewards_rejected),
        L::REWARDS_MARGINS => col(|s| s.rewards_margins),
        L::REWARDS_ACCURACIES => col(|s| s.rewards_accuracies),
        L::LOGPS_CHOSEN => col(|s| s.logps_chosen),
        L::LOGPS_REJECTED => col(|s| s.logps_rejected),
        L::LOGITS_CHOSEN => col(|s| s.logits_chosen),
        L::LOGITS_REJECTED => col(|s| s.logits_rejected),
        L::GRAD_NORM => col(|s| s.grad_norm),
        L::TAU_MEAN => col(|s| s.tau_mean),
    )
    .expect("equal lengths")
}

/// Evaluations as a frame, one row per (step, split).
pub fn evals_frame(evals: &[PrefEval]) -> DataFrame {
    use col::lang as L;
    let u = |f: fn(&PrefEval) -> usize| evals.iter().map(|e| f(e) as u64).collect::<Vec<_>>();
    let x = |f: fn(&PrefEval) -> f64| evals.iter().map(f).collect::<Vec<f64>>();
    df!(
        L::STEP => u(|e| e.step),
        L::SPLIT => evals.iter().map(|e| e.split.clone()).collect::<Vec<_>>(),
        L::ACCURACY => x(|e| e.accuracy),
        L::GOLD_ACCURACY => x(|e| e.gold_accuracy),
        L::BAYES_ACCURACY => x(|e| e.bayes_accuracy),
        L::MARGIN_MEAN => x(|e| e.margin),
        L::WIN_RATE => x(|e| e.win_rate),
        L::WINS => u(|e| e.wins),
        L::TIES => u(|e| e.ties),
        L::LOSSES => u(|e| e.losses),
        L::GOLD => x(|e| e.gold),
        L::GOLD_DIFF => x(|e| e.gold_diff),
        L::GOLD_DIFF_SE => x(|e| e.gold_diff_se),
        L::VALID_WORDS => x(|e| e.valid_words),
        L::EOS_RATE => x(|e| e.eos_rate),
        L::REPEAT_RATE => x(|e| e.repeat_rate),
        L::KL => x(|e| e.kl),
        L::KL_SE => x(|e| e.kl_se),
        L::SFT_VALID_WORDS => x(|e| e.sft_valid_words),
        L::SFT_EOS_RATE => x(|e| e.sft_eos_rate),
        L::SFT_REPEAT_RATE => x(|e| e.sft_repeat_rate),
    )
    .expect("equal lengths")
}

/// Pairs as a frame: `index, split, confidence, p_true, beta_true, margin, tau, prompt, chosen,
/// rejected` (confidence 0 and p_true, beta_true NaN when the data has none).
pub fn pairs_frame(result: &LangResult) -> DataFrame {
    use col::lang as L;
    let p = &result.pairs;
    let rec = |o: &PairOutcome| &result.records[o.index];
    df!(
        L::INDEX => p.iter().map(|o| o.index as u64).collect::<Vec<_>>(),
        L::SPLIT => p.iter().map(|o| o.split.clone()).collect::<Vec<_>>(),
        L::CONFIDENCE => p.iter().map(|o| u32::from(rec(o).confidence.unwrap_or(0))).collect::<Vec<_>>(),
        L::P_TRUE => p.iter().map(|o| rec(o).p_true.unwrap_or(f64::NAN)).collect::<Vec<_>>(),
        L::BETA_TRUE => p.iter().map(|o| rec(o).beta_true.unwrap_or(f64::NAN)).collect::<Vec<_>>(),
        L::MARGIN => p.iter().map(|o| o.margin).collect::<Vec<_>>(),
        L::TAU => p.iter().map(|o| o.tau).collect::<Vec<_>>(),
        L::PROMPT => p.iter().map(|o| rec(o).prompt.clone()).collect::<Vec<_>>(),
        L::CHOSEN => p.iter().map(|o| rec(o).chosen.clone()).collect::<Vec<_>>(),
        L::REJECTED => p.iter().map(|o| rec(o).rejected.clone()).collect::<Vec<_>>(),
    )
    .expect("equal lengths")
}

/// Samples as a frame: `split, prompt, policy, sft, policy_ended, sft_ended, policy_gold,
/// sft_gold`.
pub fn samples_frame(result: &LangResult) -> DataFrame {
    use col::lang as L;
    let s = &result.samples;
    let gold = |prompt: &str, x: &super::eval::Sample| {
        if result.gold { gold_reward(prompt, &x.text, x.ended) } else { f64::NAN }
    };
    df!(
        L::SPLIT => s.iter().map(|x| x.split).collect::<Vec<_>>(),
        L::PROMPT => s.iter().map(|x| x.prompt.clone()).collect::<Vec<_>>(),
        L::POLICY => s.iter().map(|x| x.policy.text.clone()).collect::<Vec<_>>(),
        L::SFT => s.iter().map(|x| x.sft.text.clone()).collect::<Vec<_>>(),
        L::POLICY_ENDED => s.iter().map(|x| x.policy.ended).collect::<Vec<_>>(),
        L::SFT_ENDED => s.iter().map(|x| x.sft.ended).collect::<Vec<_>>(),
        L::POLICY_GOLD => s.iter().map(|x| gold(&x.prompt, &x.policy)).collect::<Vec<_>>(),
        L::SFT_GOLD => s.iter().map(|x| gold(&x.prompt, &x.sft)).collect::<Vec<_>>(),
    )
    .expect("equal lengths")
}

/// Writes `config.toml`, `steps.parquet`, `evals.parquet`, `pairs.parquet`, `samples.parquet`
/// (and `sft.parquet` when SFT ran here), then the completion marker `done.json`; the checkpoint
/// folder is removed. The data counts (truncated and skipped pairs) go into every frame's
/// provenance.
///
/// # Errors
/// A failed write.
pub fn write_run(dir: &Path, config: &LangConfig, result: &LangResult) -> Result<Vec<PathBuf>, LangError> {
    crate::store::clear_done(dir)?;
    let mut prov = crate::store::provenance("dpo", config);
    prov["data"] = serde_json::json!({ "truncated": result.truncated, "skipped": result.skipped });
    let cfg = dir.join(file::CONFIG);
    write_atomic(&cfg, toml::to_string(config).expect("config serialises").as_bytes())?;
    let mut files = vec![cfg];
    let mut frames = vec![
        (file::STEPS, steps_frame(&result.steps)),
        (file::EVALS, evals_frame(&result.evals)),
        (file::PAIRS, pairs_frame(result)),
        (file::SAMPLES, samples_frame(result)),
    ];
    if !result.sft.is_empty() {
        frames.push((file::SFT, sft_frame(&result.sft)));
    }
    if !result.gold {
        let requests = dir.join(file::JUDGE_REQUESTS);
        crate::store::write_json_lines(&requests, &judge_requests(result, config.eval.samples_per_prompt))?;
        files.push(requests);
    }
    for (name, mut df) in frames {
        let path = dir.join(name);
        write_parquet(&mut df, &path, &prov)?;
        files.push(path);
    }
    files.push(crate::store::mark_done(dir, &files)?);
    let _ = std::fs::remove_dir_all(dir.join(file::CHECKPOINT_DIR));
    Ok(files)
}
