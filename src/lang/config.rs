//! The language study's settings (Section 5.2, Appendix C.2): the data, SFT, preference
//! training and evaluation configs, the whole-run [`LangConfig`] (validated into its DPO loss),
//! the study's error type, and the compute device.

use std::path::PathBuf;

use burn::prelude::*;
use serde::{Deserialize, Serialize};

use super::data::DataError;
use super::model::LmConfig;
use super::synthetic::SyntheticConfig;
use super::tokenize::TooLong;
use crate::dpo::{DpoConfig, DpoConfigError, DpoLoss};
use crate::store::StoreError;

/// Where the preference pairs come from.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DataConfig {
    /// A JSON-lines or parquet file in the TRL / HH-RLHF layout. Default none: the synthetic task.
    pub path: Option<PathBuf>,
    /// Skip (and count) malformed records instead of failing. Default false.
    pub skip_malformed: bool,
    /// The synthetic task, used when `path` is not set.
    pub synthetic: SyntheticConfig,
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

/// Preference optimisation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PrefConfig {
    /// Passes over the training pairs. Default 2.
    pub epochs: usize,
    /// Pairs per step. Default 32.
    pub batch_size: usize,
    /// Adam learning rate. Default 3e-4.
    pub lr: f64,
}

impl Default for PrefConfig {
    fn default() -> Self {
        PrefConfig { epochs: 2, batch_size: 32, lr: 3e-4 }
    }
}

/// Evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvalConfig {
    /// Held-out accuracy every this many steps (and at the end). Default 25.
    pub every: usize,
    /// Held-out prompts for the win rate (at most the test split). Default 400.
    pub win_prompts: usize,
    /// Longest sampled response, in bytes. Default 72.
    pub max_new_tokens: usize,
    /// Sampling temperature. Default 1.
    pub temperature: f64,
}

impl Default for EvalConfig {
    fn default() -> Self {
        EvalConfig { every: 25, win_prompts: 400, max_new_tokens: 72, temperature: 1.0 }
    }
}

/// One language run: data, model, SFT, the loss and its training, evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LangConfig {
    /// Seed of the split, the initialisation, the batch order and the sampling. Default 0.
    pub seed: u64,
    /// Share of the pairs held out for evaluation, in (0, 1). Default 0.1.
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
    /// The loss's settings.
    #[error(transparent)]
    Loss(#[from] DpoConfigError),
    /// The data could not be read.
    #[error(transparent)]
    Data(#[from] DataError),
    /// A pair does not fit the model's context.
    #[error("pair {index} ({side}): {source}")]
    TooLong { index: usize, side: &'static str, source: TooLong },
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
        if !(self.test_fraction > 0.0 && self.test_fraction < 1.0) {
            return bad("test_fraction", self.test_fraction.to_string(), "expected a share in (0, 1)");
        }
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
        for (key, v) in [
            ("sft.batch_size", self.sft.batch_size),
            ("train.batch_size", self.train.batch_size),
            ("train.epochs", self.train.epochs),
            ("eval.every", self.eval.every),
            ("eval.max_new_tokens", self.eval.max_new_tokens),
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
        Ok(self.loss.build()?)
    }

    /// The part of the config the SFT reference depends on, as TOML (its cache key).
    pub fn sft_key(&self) -> String {
        #[derive(Serialize)]
        struct Key<'a> {
            seed: u64,
            test_fraction: f64,
            data: &'a DataConfig,
            model: &'a LmConfig,
            sft: &'a SftConfig,
        }
        toml::to_string(&Key {
            seed: self.seed,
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
