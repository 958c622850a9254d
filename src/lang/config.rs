//! The language study's settings (Section 5.2, Appendix C.2): the data, SFT, preference
//! training and evaluation configs, the whole-run [`LangConfig`] (validated into its DPO loss),
//! the study's error type, and the compute device.

use std::path::PathBuf;

use burn::prelude::*;
use serde::{Deserialize, Serialize};

use super::data::DataError;
use super::model::LmConfig;
use super::synthetic::SyntheticConfig;
use super::tokenize::{TokenizerKind, Truncation, TruncationMode};
use crate::dpo::{DpoConfig, DpoConfigError, DpoLoss};
use crate::ident::identity;
use crate::store::StoreError;

/// Where the preference pairs come from, and how they become tokens.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DataConfig {
    /// A JSON-lines or parquet file in the TRL / HH-RLHF layout, or the JSON lines of
    /// `openai/summarize_from_feedback`'s comparisons. Default none: the synthetic task.
    pub path: Option<PathBuf>,
    /// Skip (and count) malformed records instead of failing. Default false.
    pub skip_malformed: bool,
    /// The synthetic task, used when `path` is not set.
    pub synthetic: SyntheticConfig,
    /// The vocabulary. Default words (of the training split).
    pub tokenizer: TokenizerKind,
    /// Longest prompt, in tokens, when a pair must be truncated to fit `model.max_len` (TRL's
    /// `max_prompt_length`; TRL's `max_length` is `model.max_len`). Default 64.
    pub max_prompt_length: usize,
    /// Which end of an over-long prompt is kept (TRL's `truncation_mode`). Default keep_end.
    pub truncation_mode: TruncationMode,
}

impl Default for DataConfig {
    fn default() -> Self {
        DataConfig {
            path: None,
            skip_malformed: false,
            synthetic: SyntheticConfig::default(),
            tokenizer: TokenizerKind::Words,
            max_prompt_length: 64,
            truncation_mode: TruncationMode::KeepEnd,
        }
    }
}

/// Supervised fine-tuning on the chosen responses (the reference model).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SftConfig {
    /// Adam steps. Default 800.
    pub steps: usize,
    /// Sequences per step. Default 32.
    pub batch_size: usize,
    /// Adam learning rate. Default 1e-3.
    pub lr: f64,
}

impl Default for SftConfig {
    fn default() -> Self {
        SftConfig { steps: 800, batch_size: 32, lr: 1e-3 }
    }
}

identity! {
    /// The preference stage's optimiser.
    pub enum Optimizer: "optimizer" {
        /// Adam (β1 0.9, β2 0.999, ε 1e-5: burn's defaults).
        Adam = "adam",
        /// RMSprop as PyTorch's defaults: α 0.99, ε 1e-8, no momentum, not centred (the
        /// authors' language runs).
        RmsProp = "rmsprop",
    }
}

identity! {
    /// How the learning rate moves after the warm-up (Hugging Face's schedules).
    pub enum Schedule: "learning-rate schedule" {
        /// Held at `lr`.
        Constant = "constant",
        /// Linear decay to 0 at the last step.
        Linear = "linear",
        /// Half a cosine down to 0 at the last step.
        Cosine = "cosine",
    }
}

/// Preference optimisation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PrefConfig {
    /// Passes over the training pairs. Default 2.
    pub epochs: usize,
    /// Pairs per micro-batch (one forward and backward pass). Default 32.
    pub batch_size: usize,
    /// Peak learning rate. Default 3e-4.
    pub lr: f64,
    /// The optimiser. Default Adam.
    pub optimizer: Optimizer,
    /// Optimiser steps of linear warm-up from 0, Hugging Face's rule: step s (0-based) uses
    /// `lr · s / warmup_steps` while `s < warmup_steps`. Default 0.
    pub warmup_steps: usize,
    /// After the warm-up. Default constant.
    pub schedule: Schedule,
    /// Clip the gradient to this global L2 norm over all parameters (`max_grad_norm`, as
    /// PyTorch's `clip_grad_norm_`); none when absent. Default none.
    pub max_grad_norm: Option<f64>,
    /// Micro-batches whose gradients are summed (each loss divided by their number) into one
    /// optimiser step (`gradient_accumulation_steps`). Default 1.
    pub grad_accumulation: usize,
}

impl Default for PrefConfig {
    fn default() -> Self {
        PrefConfig {
            epochs: 2,
            batch_size: 32,
            lr: 3e-4,
            optimizer: Optimizer::Adam,
            warmup_steps: 0,
            schedule: Schedule::Constant,
            max_grad_norm: None,
            grad_accumulation: 1,
        }
    }
}

impl PrefConfig {
    /// The authors' optimiser setting for the language runs (Appendix C.2): RMSprop, peak
    /// learning rate 5e-5, 150 warm-up steps, then constant.
    pub fn authors() -> Self {
        PrefConfig { lr: 5e-5, optimizer: Optimizer::RmsProp, warmup_steps: 150, ..PrefConfig::default() }
    }
}

/// Evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvalConfig {
    /// Held-out accuracy every this many steps (and at the end). Default 25.
    pub every: usize,
    /// Held-out prompts judged for the win rate, per held-out split (at most the split).
    /// Default 200.
    pub win_prompts: usize,
    /// Responses sampled per judged prompt, from the policy and from SFT alike; the win rate
    /// is over every (prompt, sample) comparison. Default 4 (one sample per prompt
    /// left the win rate's within-prompt noise in every run).
    pub samples_per_prompt: usize,
    /// Longest sampled response, in tokens (a response that has not ended by then is judged as
    /// not ended). Default 24 (the data's responses have at most 11 word tokens).
    pub max_new_tokens: usize,
    /// Sampling temperature. Default 1.
    pub temperature: f64,
}

impl Default for EvalConfig {
    fn default() -> Self {
        EvalConfig {
            every: 25,
            win_prompts: 200,
            samples_per_prompt: 4,
            max_new_tokens: 24,
            temperature: 1.0,
        }
    }
}

/// One language run: data, model, SFT, the loss and its training, evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LangConfig {
    /// Seed of the split, the initialisation, the batch order and the sampling. Default 0.
    pub seed: u64,
    /// Share of the pairs held out for choosing among runs (validation). Default 0.1.
    pub val_fraction: f64,
    /// Share of the pairs held out for reporting the chosen runs (test). Default 0.1; the two
    /// held-out shares sum to less than 1.
    pub test_fraction: f64,
    /// Checkpoint every this many preference steps when a run directory is given (0: never).
    /// Default 50.
    pub checkpoint_every: usize,
    /// The pairs.
    pub data: DataConfig,
    /// The transformer.
    pub model: LmConfig,
    /// The reference model's training.
    pub sft: SftConfig,
    /// The loss (method, β, τ0, ρ0, Newton steps).
    pub loss: DpoConfig,
    /// The policy's training.
    pub train: PrefConfig,
    /// Evaluation.
    pub eval: EvalConfig,
}

impl Default for LangConfig {
    fn default() -> Self {
        LangConfig {
            seed: 0,
            val_fraction: 0.1,
            test_fraction: 0.1,
            checkpoint_every: 50,
            data: DataConfig::default(),
            model: LmConfig::default(),
            sft: SftConfig::default(),
            loss: DpoConfig::default(),
            train: PrefConfig::default(),
            eval: EvalConfig::default(),
        }
    }
}

/// A language run that could not start or finish.
#[derive(Debug, thiserror::Error)]
pub enum LangError {
    /// A setting out of range, named.
    #[error("{key} = {value}: {expected}")]
    Config { key: &'static str, value: String, expected: &'static str },
    /// The synthetic task's settings (the message names the value).
    #[error("{0}")]
    Synthetic(String),
    /// The loss's settings.
    #[error(transparent)]
    Loss(#[from] DpoConfigError),
    /// The data could not be read.
    #[error(transparent)]
    Data(#[from] DataError),
    /// Writing or reading results.
    #[error(transparent)]
    Results(#[from] StoreError),
    /// A checkpoint or model file.
    #[error("{path}: {message}")]
    Record { path: PathBuf, message: String },
}

impl LangConfig {
    /// Checks every range.
    ///
    /// # Errors
    /// [`LangError::Config`] naming the first bad value, or the loss's own error.
    pub fn validate(&self) -> Result<DpoLoss, LangError> {
        let bad = |key, value: String, expected| Err(LangError::Config { key, value, expected });
        for (key, v) in [("val_fraction", self.val_fraction), ("test_fraction", self.test_fraction)] {
            if !(v > 0.0 && v < 1.0) {
                return bad(key, v.to_string(), "expected a share in (0, 1)");
            }
        }
        if self.val_fraction + self.test_fraction >= 1.0 {
            return bad(
                "val_fraction",
                format!("{} (+ test_fraction {})", self.val_fraction, self.test_fraction),
                "expected the held-out shares to leave pairs to train on (sum < 1)",
            );
        }
        self.data.synthetic.validate().map_err(LangError::Synthetic)?;
        let m = &self.model;
        if m.d_model == 0 || m.n_heads == 0 || !m.d_model.is_multiple_of(m.n_heads) {
            return bad(
                "model.d_model",
                m.d_model.to_string(),
                "expected a positive multiple of model.n_heads",
            );
        }
        if m.max_len < 8 {
            return bad("model.max_len", m.max_len.to_string(), "expected at least 8 tokens");
        }
        if self.data.max_prompt_length >= m.max_len {
            return bad(
                "data.max_prompt_length",
                self.data.max_prompt_length.to_string(),
                "expected fewer tokens than model.max_len (room for the response)",
            );
        }
        if self.eval.max_new_tokens >= m.max_len {
            return bad(
                "eval.max_new_tokens",
                self.eval.max_new_tokens.to_string(),
                "expected fewer tokens than model.max_len (room for the prompt)",
            );
        }
        for (key, v) in [
            ("sft.batch_size", self.sft.batch_size),
            ("train.batch_size", self.train.batch_size),
            ("train.epochs", self.train.epochs),
            ("train.grad_accumulation", self.train.grad_accumulation),
            ("eval.every", self.eval.every),
            ("eval.max_new_tokens", self.eval.max_new_tokens),
            ("eval.samples_per_prompt", self.eval.samples_per_prompt),
        ] {
            if v == 0 {
                return bad(key, "0".into(), "expected a positive integer");
            }
        }
        for (key, v) in [
            ("sft.lr", self.sft.lr),
            ("train.lr", self.train.lr),
            ("eval.temperature", self.eval.temperature),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(key, v.to_string(), "expected a finite number > 0");
            }
        }
        if let Some(n) = self.train.max_grad_norm
            && !(n.is_finite() && n > 0.0)
        {
            return bad("train.max_grad_norm", n.to_string(), "expected a finite norm > 0");
        }
        Ok(self.loss.build()?)
    }

    /// TRL's truncation of this config's pairs.
    pub fn truncation(&self) -> Truncation {
        Truncation {
            max_length: self.model.max_len,
            max_prompt_length: self.data.max_prompt_length,
            mode: self.data.truncation_mode,
        }
    }

    /// The part of the config the SFT reference depends on, as TOML (its cache key).
    pub fn sft_key(&self) -> String {
        #[derive(Serialize)]
        struct Key<'a> {
            seed: u64,
            val_fraction: f64,
            test_fraction: f64,
            data: &'a DataConfig,
            model: &'a LmConfig,
            sft: &'a SftConfig,
        }
        toml::to_string(&Key {
            seed: self.seed,
            val_fraction: self.val_fraction,
            test_fraction: self.test_fraction,
            data: &self.data,
            model: &self.model,
            sft: &self.sft,
        })
        .expect("configs serialise")
    }
}

/// The compute device: `"flex"` (CPU, the default), `"ndarray"` (burn's ndarray CPU backend,
/// with the `burn-ndarray` cargo feature; measured against flex in BENCHMARKS.md) or `"gpu"`
/// (the first GPU backend compiled in with the `wgpu` or `cuda` cargo feature).
///
/// # Errors
/// An unknown name, or a backend that was not compiled in.
pub fn device(name: &str) -> Result<Device, LangError> {
    match name {
        "flex" | "cpu" => Ok(Device::flex()),
        #[cfg(feature = "burn-ndarray")]
        #[allow(deprecated)] // burn 0.22 marks its ndarray backend deprecated; kept to measure it.
        "ndarray" => Ok(Device::ndarray()),
        #[cfg(not(feature = "burn-ndarray"))]
        "ndarray" => Err(LangError::Config {
            key: "device",
            value: name.into(),
            expected: "burn's ndarray backend: build with `--features burn-ndarray`",
        }),
        "gpu" if cfg!(any(feature = "wgpu", feature = "cuda")) => Ok(Device::default()),
        "gpu" => Err(LangError::Config {
            key: "device",
            value: name.into(),
            expected: "a GPU backend: build with `--features wgpu` or `--features cuda`",
        }),
        _ => Err(LangError::Config {
            key: "device",
            value: name.into(),
            expected: "one of flex, ndarray, gpu",
        }),
    }
}
