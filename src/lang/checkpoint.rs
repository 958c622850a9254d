//! The language run's checkpoint: the preference stage's state ([`TrainState`]) and, in
//! `<dir>/checkpoint/`, the model and optimiser of its step, written model first and the state
//! naming the step last, so that a kill between two writes leaves the previous checkpoint whole.
//! A checkpoint is taken up only by a run of the same config (its `config.toml` beside it).

use std::path::{Path, PathBuf};

use burn::optim::ModuleOptimizer;
use burn::prelude::*;
use serde::{Deserialize, Serialize};

use super::config::{LangConfig, LangError};
use super::model::Lm;
use super::result::{PrefEval, PrefStep};
use super::sft::{load_model, record_err, save_model};
use crate::store::{file, write_atomic};

/// The resumable state of the preference stage.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct TrainState {
    /// Optimiser steps done.
    pub step: usize,
    /// One entry per step.
    pub steps: Vec<PrefStep>,
    /// The evaluations so far.
    pub evals: Vec<PrefEval>,
    /// Train-pair τ at its last step, by position in `Dataset::train`.
    pub train_tau: Vec<Option<f64>>,
}

/// A run's checkpoint folder, for one config.
pub struct Checkpoints {
    dir: PathBuf,
    config_toml: String,
}

impl Checkpoints {
    /// The checkpoint folder of the run directory `run` for `config`.
    pub fn of(run: &Path, config: &LangConfig) -> Self {
        Checkpoints {
            dir: run.join(file::CHECKPOINT_DIR),
            config_toml: toml::to_string(config).expect("config serialises"),
        }
    }

    /// The state, the model and the optimiser (`config.train.optimizer()` with the saved
    /// state) of the last checkpoint, when one was taken by a run of the same config; `None`
    /// otherwise (a fresh start).
    ///
    /// # Errors
    /// A checkpoint of this config that cannot be read.
    pub fn restore(
        &self,
        config: &LangConfig,
        vocab_size: usize,
        device: &Device,
    ) -> Result<Option<(TrainState, Lm, ModuleOptimizer)>, LangError> {
        let c = &self.dir;
        if !c.join(file::STATE).exists()
            || std::fs::read_to_string(c.join(file::CONFIG)).ok().as_deref() != Some(&self.config_toml)
        {
            return Ok(None);
        }
        let read = |f: &str| {
            std::fs::read(c.join(f))
                .map_err(|e| LangError::Record { path: c.join(f), message: e.to_string() })
        };
        let state: TrainState = serde_json::from_slice(&read(file::STATE)?)
            .map_err(|e| LangError::Record { path: c.join(file::STATE), message: e.to_string() })?;
        // The state names its step; the model and optimiser files of that step were written
        // before it.
        let (model_f, optim_f) =
            (file::at_step(file::MODEL, state.step), file::at_step(file::OPTIM, state.step));
        let policy = load_model(&config.model, vocab_size, &c.join(&model_f), device)?;
        let optim = config
            .train
            .optimizer()
            .from_bytes(burn::tensor::Bytes::from_bytes_vec(read(&optim_f)?))
            .map_err(record_err(&c.join(&optim_f)))?;
        Ok(Some((state, policy, optim)))
    }

    /// Writes the checkpoint of `state`: the step's model and optimiser, the config, then the
    /// state that names the step, last; the older steps' files go after.
    ///
    /// # Errors
    /// A failed write.
    pub fn save(&self, state: &TrainState, policy: &Lm, optim: &ModuleOptimizer) -> Result<(), LangError> {
        let c = &self.dir;
        let (model_f, optim_f) =
            (file::at_step(file::MODEL, state.step), file::at_step(file::OPTIM, state.step));
        save_model(policy, &c.join(&model_f))?;
        write_atomic(&c.join(&optim_f), &optim.into_bytes().map_err(record_err(&c.join(&optim_f)))?)?;
        write_atomic(&c.join(file::CONFIG), self.config_toml.as_bytes())?;
        write_atomic(
            &c.join(file::STATE),
            serde_json::to_string(state).expect("state serialises").as_bytes(),
        )?;
        let keep = [model_f, optim_f, file::CONFIG.to_string(), file::STATE.to_string()];
        for entry in std::fs::read_dir(c).into_iter().flatten().flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            if !keep.contains(&name) && !name.starts_with('.') {
                let _ = std::fs::remove_file(entry.path());
            }
        }
        Ok(())
    }
}
