//! What a language run records: each preference step's metrics ([`PrefStep`]), each held-out
//! evaluation ([`PrefEval`]), every pair's final margin and τ ([`PairOutcome`]), the final
//! samples ([`SampledPair`]), and the whole run ([`LangResult`]).

use serde::{Deserialize, Serialize};

use super::eval::Sample;
use super::record::PreferenceRecord;
use super::sft::SftStep;

/// One optimiser step's metrics, means over its pairs (TRL's names in the frame).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PrefStep {
    /// 1-based optimiser step.
    pub step: usize,
    /// 0-based epoch of its first micro-batch.
    pub epoch: usize,
    /// Its learning rate.
    pub lr: f64,
    /// The full objective (`loss`; for Ada-DPO with the τ regulariser).
    pub loss: f64,
    /// The fit term alone (`loss/fit`; equals `loss` for the non-adaptive methods).
    pub loss_fit: f64,
    /// `rewards/chosen`: mean `β (log π − log πref)` of the chosen responses.
    pub rewards_chosen: f64,
    /// `rewards/rejected`: same, rejected.
    pub rewards_rejected: f64,
    /// `rewards/margins`: mean `βh`.
    pub rewards_margins: f64,
    /// `rewards/accuracies`: share of pairs with a positive margin.
    pub rewards_accuracies: f64,
    /// `logps/chosen`: mean policy log-probability of the chosen responses (in the loss's
    /// units: summed, or averaged per token for IPO).
    pub logps_chosen: f64,
    /// `logps/rejected`: same, rejected.
    pub logps_rejected: f64,
    /// `logits/chosen`: mean logit over the vocabulary and the chosen responses' tokens.
    pub logits_chosen: f64,
    /// `logits/rejected`: same, rejected.
    pub logits_rejected: f64,
    /// `grad_norm`: the global gradient norm before clipping.
    pub grad_norm: f64,
    /// Mean τ of the pairs (1 for non-adaptive losses).
    pub tau_mean: f64,
}

impl Default for PrefStep {
    fn default() -> Self {
        PrefStep {
            step: 0,
            epoch: 0,
            lr: 0.0,
            loss: 0.0,
            loss_fit: 0.0,
            rewards_chosen: 0.0,
            rewards_rejected: 0.0,
            rewards_margins: 0.0,
            rewards_accuracies: 0.0,
            logps_chosen: 0.0,
            logps_rejected: 0.0,
            logits_chosen: 0.0,
            logits_rejected: 0.0,
            grad_norm: 0.0,
            tau_mean: 0.0,
        }
    }
}

/// An evaluation on one held-out split. Sample-based numbers are NaN (counts 0) when the
/// evaluation did not sample, or without a gold reward.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PrefEval {
    /// Optimiser steps done.
    pub step: usize,
    /// `"val"` or `"test"`.
    pub split: String,
    /// Share of the split's pairs with implicit reward margin `βh > 0` (label accuracy).
    pub accuracy: f64,
    /// Share whose margin agrees with the gold ordering.
    #[serde(with = "crate::store::nan_as_null")]
    pub gold_accuracy: f64,
    /// The Bayes ceiling of `accuracy` on this split (the gold reward's own label accuracy).
    #[serde(with = "crate::store::nan_as_null")]
    pub bayes_accuracy: f64,
    /// Mean margin `βh`.
    pub margin: f64,
    /// Win rate against SFT, `(wins + ties/2) / n`.
    #[serde(with = "crate::store::nan_as_null")]
    pub win_rate: f64,
    /// Wins.
    pub wins: usize,
    /// Ties.
    pub ties: usize,
    /// Losses.
    pub losses: usize,
    /// Mean gold reward of the policy's samples.
    #[serde(with = "crate::store::nan_as_null")]
    pub gold: f64,
    /// Mean paired gold-reward difference, policy − SFT.
    #[serde(with = "crate::store::nan_as_null")]
    pub gold_diff: f64,
    /// Its standard error.
    #[serde(with = "crate::store::nan_as_null")]
    pub gold_diff_se: f64,
    /// Share of valid words in the policy's samples.
    #[serde(with = "crate::store::nan_as_null")]
    pub valid_words: f64,
    /// Share of the policy's samples that ended with EOS.
    #[serde(with = "crate::store::nan_as_null")]
    pub eos_rate: f64,
    /// Share of the policy's samples that repeat a word ([`super::synthetic::repeats`] > 0).
    #[serde(with = "crate::store::nan_as_null")]
    pub repeat_rate: f64,
    /// Sequence-level KL(π‖πref) estimated on the policy's samples.
    #[serde(with = "crate::store::nan_as_null")]
    pub kl: f64,
    /// Its standard error.
    #[serde(with = "crate::store::nan_as_null")]
    pub kl_se: f64,
    /// The SFT model's valid-word share on the same prompts.
    #[serde(with = "crate::store::nan_as_null")]
    pub sft_valid_words: f64,
    /// The SFT model's EOS rate on the same prompts.
    #[serde(with = "crate::store::nan_as_null")]
    pub sft_eos_rate: f64,
    /// The SFT model's repeat rate on the same prompts.
    #[serde(with = "crate::store::nan_as_null")]
    pub sft_repeat_rate: f64,
}

/// A pair's final numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairOutcome {
    /// Index into the records.
    pub index: usize,
    /// `"train"`, `"val"` or `"test"`.
    pub split: String,
    /// Implicit reward margin `βh` under the final policy.
    pub margin: f64,
    /// τ the loss gave the pair: at its last training step (train) or at the final margin
    /// (held out).
    pub tau: f64,
}

/// A finished language run.
#[derive(Clone, Debug)]
pub struct LangResult {
    /// SFT log (empty when the reference was loaded from a cache).
    pub sft: Vec<SftStep>,
    /// Preference steps.
    pub steps: Vec<PrefStep>,
    /// Held-out evaluations, the last at the end.
    pub evals: Vec<PrefEval>,
    /// Every pair's final margin and τ.
    pub pairs: Vec<PairOutcome>,
    /// The records (for the case study's text).
    pub records: Vec<PreferenceRecord>,
    /// The final evaluation's sampled responses, validation then test.
    pub samples: Vec<SampledPair>,
    /// Pairs truncated to fit the context (TRL's rule).
    pub truncated: usize,
    /// Records skipped as malformed.
    pub skipped: usize,
    /// Whether the synthetic task's gold reward judged the samples (false for a user's file:
    /// its samples go to an external judge, [`super::external_judge`]).
    pub gold: bool,
}

/// One held-out prompt's final samples.
#[derive(Clone, Debug, PartialEq)]
pub struct SampledPair {
    /// `"val"` or `"test"`.
    pub split: &'static str,
    /// The prompt.
    pub prompt: String,
    /// The policy's response.
    pub policy: Sample,
    /// The SFT model's response.
    pub sft: Sample,
}
