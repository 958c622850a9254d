//! The layout of a run directory: every file name ([`file`]) and column name ([`col`]), and
//! when a run is finished.
//!
//! A training run writes its files (each atomically) and then, last, the completion marker
//! [`file::DONE`] ([`mark_done`]); a run is finished exactly when the marker exists
//! ([`is_done`]). A job killed between two writes therefore never counts as finished, and a
//! rerun completes it.

use std::fs;
use std::path::{Path, PathBuf};

use super::atomic::{StoreError, io_err, write_atomic};

/// File names inside a run directory (and a sweep's folder).
pub mod file {
    /// The run's whole configuration (TOML; it round-trips through `--config`).
    pub const CONFIG: &str = "config.toml";
    /// A planned run's job: which trainer runs it (TOML; `adapref job` executes it).
    pub const JOB: &str = "job.toml";
    /// The completion marker, written last: the list of the run's files.
    pub const DONE: &str = "done.json";
    /// The claim of the process writing the run (`store::Claim`), removed when it ends.
    pub const CLAIM: &str = "claim.json";
    /// PPO's per-update metrics (CleanRL's names: [`super::col::update`]).
    pub const UPDATES: &str = "updates.parquet";
    /// Evaluations: PPO's deterministic episodes, or the language model's held-out metrics.
    pub const EVALS: &str = "evals.parquet";
    /// The reward model's per-stage metrics ([`super::col::stage`]).
    pub const STAGES: &str = "stages.parquet";
    /// Test pairs with their τ: the RLHF reward model's recorded stages or the language run's.
    pub const PAIRS: &str = "pairs.parquet";
    /// The final policy (JSON weights of the actor-critic).
    pub const POLICY: &str = "policy.json";
    /// PPO's (and RLHF's) checkpoint, rewritten every few updates.
    pub const CHECKPOINT: &str = "checkpoint.json";
    /// The language run's checkpoint folder (`model.bpk`, `optim.bpk`, [`STATE`], [`CONFIG`]).
    pub const CHECKPOINT_DIR: &str = "checkpoint";
    /// The language run's training state inside [`CHECKPOINT_DIR`].
    pub const STATE: &str = "state.json";
    /// A model's weights (burnpack) inside a checkpoint or the SFT cache.
    pub const MODEL: &str = "model.bpk";
    /// An optimiser's state (burnpack) inside a checkpoint.
    pub const OPTIM: &str = "optim.bpk";

    /// `name` tagged with a checkpoint's step (`model.bpk` → `model-50.bpk`): a checkpoint's
    /// files are written under their step and its state (naming the step) last, so a kill between
    /// two of its writes leaves the previous checkpoint whole.
    pub fn at_step(name: &str, step: usize) -> String {
        match name.rsplit_once('.') {
            Some((stem, ext)) => format!("{stem}-{step}.{ext}"),
            None => format!("{name}-{step}"),
        }
    }
    /// The language run's per-step training metrics (TRL's names).
    pub const STEPS: &str = "steps.parquet";
    /// The language run's policy and SFT samples on held-out prompts, with gold rewards.
    pub const SAMPLES: &str = "samples.parquet";
    /// The SFT reference's training log.
    pub const SFT: &str = "sft.parquet";
    /// A PPO run's extra evaluation of its final policy (`ppo.final_eval_episodes`).
    pub const FINAL_EVAL: &str = "final_eval.json";
    /// A language run's pairwise requests for an external judge (a user's data: no gold reward).
    pub const JUDGE_REQUESTS: &str = "judge_requests.jsonl";
    /// The external judge's verdicts, resolved to the policy's side (`adapref judge-import`).
    pub const JUDGMENTS: &str = "judgments.parquet";
    /// The external judge's win rates per split, as markdown.
    pub const JUDGE_TABLE: &str = "judge_table.md";
    /// A sweep's grid (JSON), in the sweep's folder.
    pub const GRID: &str = "grid.json";
    /// A sweep's table as markdown, HTML ([`TABLE_HTML`]) and parquet, in the sweep's folder.
    pub const TABLE_MD: &str = "table.md";
    /// See [`TABLE_MD`].
    pub const TABLE_PARQUET: &str = "table.parquet";
    /// A sweep's table as the HTML fragment the report embeds, in the sweep's folder.
    pub const TABLE_HTML: &str = "table.html";
    /// A sweep's folder of job run directories (`<sweep>/jobs/<id>/`).
    pub const JOBS_DIR: &str = "jobs";
    /// The prefix of an SFT reference's cache folder (`sft-<key>/`, beside the language runs).
    pub const SFT_CACHE_PREFIX: &str = "sft-";
    /// A pooled job's log (its standard error).
    pub const LOG: &str = "log.txt";
}

/// Column names of the run directory's frames, by file.
pub mod col {
    /// The environment timesteps done when the row was recorded (updates, evals, stages).
    pub const TIMESTEPS: &str = "timesteps";

    /// `updates.parquet` (CleanRL's metric names).
    pub mod update {
        pub const EPISODIC_RETURN: &str = "charts/episodic_return";
        pub const EPISODIC_LENGTH: &str = "charts/episodic_length";
        pub const POLICY_LOSS: &str = "losses/policy_loss";
        pub const VALUE_LOSS: &str = "losses/value_loss";
        pub const ENTROPY: &str = "losses/entropy";
        pub const APPROX_KL: &str = "losses/approx_kl";
        pub const CLIPFRAC: &str = "losses/clipfrac";
        pub const EXPLAINED_VARIANCE: &str = "losses/explained_variance";
        pub const LEARNING_RATE: &str = "charts/learning_rate";
        pub const SPS: &str = "charts/SPS";
    }

    /// PPO's `evals.parquet`: deterministic episodes on the true reward.
    pub mod eval {
        pub const MEAN_RETURN: &str = "eval/mean_return";
        pub const STD_RETURN: &str = "eval/std_return";
        pub const MEAN_LENGTH: &str = "eval/mean_length";
        pub const SECONDS: &str = "eval/seconds";
    }

    /// `stages.parquet`: one row per reward-model stage.
    pub mod stage {
        pub const TRAIN_LOSS: &str = "rm/train_loss";
        pub const TEST_ACCURACY: &str = "rm/test_accuracy";
        pub const TEST_ECE: &str = "rm/test_ece";
        pub const TAU_MEAN: &str = "rm/tau_mean";
        pub const TAU_AT_MIN: &str = "rm/tau_at_min";
        pub const TAU_AT_MAX: &str = "rm/tau_at_max";
        pub const TEST_PAIRS: &str = "rm/test_pairs";
        pub const SLOPE: &str = "rhat/slope";
        pub const INTERCEPT: &str = "rhat/intercept";
        pub const OFFSET: &str = "rhat/offset";
        pub const LIVE_MEAN: &str = "rhat/live_mean";
        pub const TERMINAL_MEAN: &str = "rhat/terminal_mean";
        pub const LIVE_TRUE_MEAN: &str = "rhat/live_true_mean";
        pub const TERMINAL_STEPS: &str = "rhat/terminal_steps";
    }

    /// The RLHF run's `pairs.parquet`: test pairs of the recorded stages.
    pub mod rlhf_pair {
        pub const STAGE: &str = "stage";
        pub const TRUE_DIFF: &str = "true_diff";
        pub const LEARNED_DIFF: &str = "learned_diff";
        pub const TAU: &str = "tau";
    }

    /// The language run's frames: `steps.parquet`, `evals.parquet`, `pairs.parquet`,
    /// `samples.parquet`, `sft.parquet`.
    pub mod lang {
        pub const STEP: &str = "step";
        pub const EPOCH: &str = "epoch";
        pub const LR: &str = "learning_rate";
        pub const LOSS: &str = "loss";
        pub const LOSS_FIT: &str = "loss/fit";
        pub const NLL: &str = "nll";
        pub const REWARDS_CHOSEN: &str = "rewards/chosen";
        pub const REWARDS_REJECTED: &str = "rewards/rejected";
        pub const REWARDS_MARGINS: &str = "rewards/margins";
        pub const REWARDS_ACCURACIES: &str = "rewards/accuracies";
        pub const LOGPS_CHOSEN: &str = "logps/chosen";
        pub const LOGPS_REJECTED: &str = "logps/rejected";
        pub const LOGITS_CHOSEN: &str = "logits/chosen";
        pub const LOGITS_REJECTED: &str = "logits/rejected";
        pub const GRAD_NORM: &str = "grad_norm";
        pub const TAU_MEAN: &str = "tau_mean";
        pub const SPLIT: &str = "split";
        pub const ACCURACY: &str = "accuracy";
        pub const GOLD_ACCURACY: &str = "gold_accuracy";
        pub const BAYES_ACCURACY: &str = "bayes_accuracy";
        pub const MARGIN_MEAN: &str = "margin_mean";
        pub const WIN_RATE: &str = "win_rate";
        pub const WINS: &str = "wins";
        pub const TIES: &str = "ties";
        pub const LOSSES: &str = "losses";
        pub const GOLD: &str = "gold";
        pub const GOLD_DIFF: &str = "gold_diff";
        pub const GOLD_DIFF_SE: &str = "gold_diff_se";
        pub const VALID_WORDS: &str = "valid_words";
        pub const EOS_RATE: &str = "eos_rate";
        pub const REPEAT_RATE: &str = "repeat_rate";
        pub const KL: &str = "kl";
        pub const KL_SE: &str = "kl_se";
        pub const SFT_VALID_WORDS: &str = "sft_valid_words";
        pub const SFT_EOS_RATE: &str = "sft_eos_rate";
        pub const SFT_REPEAT_RATE: &str = "sft_repeat_rate";
        pub const INDEX: &str = "index";
        pub const CONFIDENCE: &str = "confidence";
        pub const P_TRUE: &str = "p_true";
        pub const BETA_TRUE: &str = "beta_true";
        pub const MARGIN: &str = "margin";
        pub const TAU: &str = "tau";
        pub const PROMPT: &str = "prompt";
        pub const CHOSEN: &str = "chosen";
        pub const REJECTED: &str = "rejected";
        pub const POLICY: &str = "policy";
        pub const SFT: &str = "sft";
        pub const POLICY_GOLD: &str = "policy_gold";
        pub const SFT_GOLD: &str = "sft_gold";
        pub const POLICY_ENDED: &str = "policy_ended";
        pub const SFT_ENDED: &str = "sft_ended";
    }
}

/// Whether the run in `dir` is finished: its completion marker exists.
pub fn is_done(dir: &Path) -> bool {
    dir.join(file::DONE).is_file()
}

/// Writes the completion marker of the run in `dir`, listing `files` (written before it);
/// call it after the run's last file. Returns the marker's path.
///
/// # Errors
/// A failed write.
pub fn mark_done(dir: &Path, files: &[PathBuf]) -> Result<PathBuf, StoreError> {
    let names: Vec<String> =
        files.iter().filter_map(|f| f.file_name()).map(|n| n.to_string_lossy().into_owned()).collect();
    let path = dir.join(file::DONE);
    let text = serde_json::to_string_pretty(&serde_json::json!({ "files": names })).expect("names serialise");
    write_atomic(&path, format!("{text}\n").as_bytes())?;
    Ok(path)
}

/// Removes the completion marker of the run in `dir`, if any: call it before (re)writing a
/// run's files, so that a rewrite killed halfway does not keep the old marker over new files.
///
/// # Errors
/// The marker exists and cannot be removed.
pub fn clear_done(dir: &Path) -> Result<(), StoreError> {
    let path = dir.join(file::DONE);
    match fs::remove_file(&path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(StoreError::Io { path, source: e }),
        _ => Ok(()),
    }
}

/// Every entry of `root` (files and folders), sorted by name.
///
/// # Errors
/// `root` cannot be listed.
pub fn entries(root: &Path) -> Result<Vec<PathBuf>, StoreError> {
    let mut v: Vec<PathBuf> =
        fs::read_dir(root).map_err(io_err(root))?.filter_map(|e| e.ok()).map(|e| e.path()).collect();
    v.sort();
    Ok(v)
}

/// The subfolders of `root` that contain `file`, sorted by name.
///
/// # Errors
/// `root` cannot be listed.
pub fn run_dirs(root: &Path, file: &str) -> Result<Vec<PathBuf>, StoreError> {
    Ok(entries(root)?.into_iter().filter(|p| p.join(file).exists()).collect())
}

/// The finished runs under `root` ([`is_done`]), sorted by name.
///
/// # Errors
/// `root` cannot be listed.
pub fn finished_runs(root: &Path) -> Result<Vec<PathBuf>, StoreError> {
    run_dirs(root, file::DONE)
}

/// The budgets `b` of the frames `<stem>_<b>.parquet` saved directly under `dir`
/// (`table_peer_authors_1m.parquet` gives `1m`), sorted; none when `dir` cannot be listed.
pub fn saved_budgets(dir: &Path, stem: &str) -> Vec<String> {
    let prefix = format!("{stem}_");
    let mut budgets: Vec<String> = fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| {
                let name = e.ok()?.file_name().into_string().ok()?;
                Some(name.strip_prefix(&prefix)?.strip_suffix(".parquet")?.to_string())
            })
            .collect()
        })
        .unwrap_or_default();
    budgets.sort();
    budgets
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_is_done_only_once_its_marker_is_written() {
        let dir = tempfile::tempdir().unwrap();
        let run = dir.path().join("r");
        let evals = run.join(file::EVALS);
        write_atomic(&evals, b"x").unwrap();
        assert!(!is_done(&run), "files without the marker: not finished");
        assert!(finished_runs(dir.path()).unwrap().is_empty());
        mark_done(&run, &[evals]).unwrap();
        assert!(is_done(&run));
        assert_eq!(finished_runs(dir.path()).unwrap(), vec![run.clone()]);
        let listed: serde_json::Value =
            serde_json::from_str(&fs::read_to_string(run.join(file::DONE)).unwrap()).unwrap();
        assert_eq!(listed["files"], serde_json::json!([file::EVALS]));
        clear_done(&run).unwrap();
        assert!(!is_done(&run), "a rewrite starts by withdrawing the marker");
        clear_done(&run).unwrap();
    }
}
