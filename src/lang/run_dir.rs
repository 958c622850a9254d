//! A language run's directory: `config.toml`, the frames (steps, evaluations, pairs, samples,
//! the SFT log when SFT ran here) and, last, the completion marker.

use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::config::{LangConfig, LangError};
use super::sft::sft_frame;
use super::synthetic::gold_reward;
use super::train::{LangResult, PairOutcome, PrefEval, PrefStep};
use crate::store::{col, file, write_atomic, write_parquet};

/// Preference steps as a frame.
pub fn steps_frame(steps: &[PrefStep]) -> DataFrame {
    let col = |f: fn(&PrefStep) -> f64| steps.iter().map(f).collect::<Vec<f64>>();
    df!(
        col::lang::STEP => steps.iter().map(|s| s.step as u64).collect::<Vec<_>>(),
        col::lang::EPOCH => steps.iter().map(|s| s.epoch as u64).collect::<Vec<_>>(),
        col::lang::LOSS => col(|s| s.loss),
        col::lang::REWARDS_CHOSEN => col(|s| s.rewards_chosen),
        col::lang::REWARDS_REJECTED => col(|s| s.rewards_rejected),
        col::lang::REWARDS_ACCURACIES => col(|s| s.rewards_accuracies),
        col::lang::TAU_MEAN => col(|s| s.tau_mean),
    )
    .expect("equal lengths")
}

/// Evaluations as a frame.
pub fn evals_frame(evals: &[PrefEval]) -> DataFrame {
    let u = |f: fn(&PrefEval) -> usize| evals.iter().map(|e| f(e) as u64).collect::<Vec<_>>();
    df!(
        col::lang::STEP => u(|e| e.step),
        col::lang::TEST_ACCURACY => evals.iter().map(|e| e.test_accuracy).collect::<Vec<_>>(),
        col::lang::TEST_MARGIN => evals.iter().map(|e| e.test_margin).collect::<Vec<_>>(),
        col::lang::WIN_RATE => evals.iter().map(|e| e.win_rate).collect::<Vec<_>>(),
        col::lang::WINS => u(|e| e.wins),
        col::lang::TIES => u(|e| e.ties),
        col::lang::LOSSES => u(|e| e.losses),
    )
    .expect("equal lengths")
}

/// Pairs as a frame: `index, test, confidence, p_true, margin, tau, prompt, chosen, rejected`
/// (confidence 0 and p_true NaN when the data has none).
pub fn pairs_frame(result: &LangResult) -> DataFrame {
    let p = &result.pairs;
    let rec = |o: &PairOutcome| &result.records[o.index];
    df!(
        col::lang::INDEX => p.iter().map(|o| o.index as u64).collect::<Vec<_>>(),
        col::lang::TEST => p.iter().map(|o| o.test).collect::<Vec<_>>(),
        col::lang::CONFIDENCE => p.iter().map(|o| u32::from(rec(o).confidence.unwrap_or(0))).collect::<Vec<_>>(),
        col::lang::P_TRUE => p.iter().map(|o| rec(o).p_true.unwrap_or(f64::NAN)).collect::<Vec<_>>(),
        col::lang::MARGIN => p.iter().map(|o| o.margin).collect::<Vec<_>>(),
        col::lang::TAU => p.iter().map(|o| o.tau).collect::<Vec<_>>(),
        col::lang::PROMPT => p.iter().map(|o| rec(o).prompt.clone()).collect::<Vec<_>>(),
        col::lang::CHOSEN => p.iter().map(|o| rec(o).chosen.clone()).collect::<Vec<_>>(),
        col::lang::REJECTED => p.iter().map(|o| rec(o).rejected.clone()).collect::<Vec<_>>(),
    )
    .expect("equal lengths")
}

/// Samples as a frame: `prompt, policy, sft, policy_gold, sft_gold`.
pub fn samples_frame(result: &LangResult) -> DataFrame {
    let s = &result.samples;
    df!(
        col::lang::PROMPT => s.iter().map(|x| x.0.clone()).collect::<Vec<_>>(),
        col::lang::POLICY => s.iter().map(|x| x.1.clone()).collect::<Vec<_>>(),
        col::lang::SFT => s.iter().map(|x| x.2.clone()).collect::<Vec<_>>(),
        col::lang::POLICY_GOLD => s.iter().map(|x| gold_reward(&x.0, &x.1)).collect::<Vec<_>>(),
        col::lang::SFT_GOLD => s.iter().map(|x| gold_reward(&x.0, &x.2)).collect::<Vec<_>>(),
    )
    .expect("equal lengths")
}

/// Writes `config.toml`, `steps.parquet`, `evals.parquet`, `pairs.parquet`, `samples.parquet`
/// (and `sft.parquet` when SFT ran here), then the completion marker `done.json`; the checkpoint
/// folder is removed.
///
/// # Errors
/// A failed write.
pub fn write_run(dir: &Path, config: &LangConfig, result: &LangResult) -> Result<Vec<PathBuf>, LangError> {
    crate::store::clear_done(dir)?;
    let prov = crate::store::provenance("dpo", config);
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
    for (name, mut df) in frames {
        let path = dir.join(name);
        write_parquet(&mut df, &path, &prov)?;
        files.push(path);
    }
    files.push(crate::store::mark_done(dir, &files)?);
    let _ = std::fs::remove_dir_all(dir.join(file::CHECKPOINT_DIR));
    Ok(files)
}
