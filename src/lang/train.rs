//! The language study end to end (Section 5.2, Appendix C.2): SFT on the chosen responses gives
//! the reference πref (frozen; its log-probabilities are computed once), then a DPO-family loss
//! ([`crate::dpo`]) trains the policy from it with Adam on
//! `h = [log π(y_w|x) − log πref(y_w|x)] − [log π(y_l|x) − log πref(y_l|x)]`.
//!
//! Evaluation ([`super::eval`]), as in the paper with the gold reward in the judge's place:
//! preference accuracy on held-out pairs (implicit reward margin `βh > 0`), and the win rate
//! against the SFT model on held-out prompts (one sampled response each, judged by
//! [`super::synthetic::gold_reward`]; wins, ties, losses).
//! Every pair's final margin and τ are kept for the τ analysis (Figs. 5 and 6).
//!
//! [`run`] is resumable: with a run directory it checkpoints the policy, Adam's state and the
//! metrics every `checkpoint_every` steps (burnpack records, written atomically) and continues
//! from the last checkpoint of the same config.

use std::path::Path;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use serde::{Deserialize, Serialize};

use super::data::PreferenceRecord;
use super::model::Lm;
use super::tokenize::Encoded;
use crate::dpo::{DpoLoss, DpoMetrics};
use crate::rng::Rng;
use crate::store::file;
use crate::store::write_atomic;

pub use super::config::{DataConfig, EvalConfig, LangConfig, LangError, PrefConfig, SftConfig, device};
pub use super::dataset::{Dataset, EncodedPair, load_dataset};
pub use super::eval::{held_out, judge, margins, sample};
pub use super::model::{host_logprobs, logprobs};
pub use super::run_dir::{evals_frame, pairs_frame, samples_frame, steps_frame, write_run};
pub use super::sft::{SftStep, fnv1a, reference, sft, sft_frame};

use super::eval::side_logprobs;
use super::sft::{load_model, record_err, save_model};

/// One preference step's batch metrics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PrefStep {
    /// 1-based step.
    pub step: usize,
    /// 0-based epoch.
    pub epoch: usize,
    /// Batch loss.
    pub loss: f64,
    /// Mean `β (log π − log πref)` of the chosen responses.
    pub rewards_chosen: f64,
    /// Same, rejected.
    pub rewards_rejected: f64,
    /// Share of pairs with a positive margin.
    pub rewards_accuracies: f64,
    /// Mean τ of the batch (1 for non-adaptive losses).
    pub tau_mean: f64,
}

/// A held-out evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PrefEval {
    /// Preference steps done.
    pub step: usize,
    /// Share of held-out pairs with implicit reward margin `βh > 0`.
    pub test_accuracy: f64,
    /// Mean held-out margin `βh`.
    pub test_margin: f64,
    /// Win rate against SFT, `(wins + ties/2) / n` (NaN when not measured).
    #[serde(with = "crate::store::nan_as_null")]
    pub win_rate: f64,
    /// Wins (0 when not measured).
    pub wins: usize,
    /// Ties.
    pub ties: usize,
    /// Losses.
    pub losses: usize,
}

/// A pair's final numbers.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairOutcome {
    /// Index into the records.
    pub index: usize,
    /// Held out?
    pub test: bool,
    /// Implicit reward margin `βh` under the final policy.
    pub margin: f64,
    /// τ the loss gave the pair: at its last training step (train) or at the final margin (test).
    pub tau: f64,
}

/// The resumable state of the preference stage.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct State {
    step: usize,
    steps: Vec<PrefStep>,
    evals: Vec<PrefEval>,
    /// Train-pair τ at its last step, by position in `Dataset::train`.
    train_tau: Vec<Option<f64>>,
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
    /// The last evaluation's sampled responses: `(prompt, policy, sft)`.
    pub samples: Vec<(String, String, String)>,
}

/// What a long run reports as it goes.
#[derive(Clone, Copy, Debug)]
pub enum Progress<'a> {
    /// SFT step `step` of `of`, with its NLL.
    Sft { step: usize, of: usize, nll: f64 },
    /// Preference step and its metrics.
    Pref { of: usize, step: &'a PrefStep },
    /// An evaluation.
    Eval(&'a PrefEval),
}

fn epoch_order(seed: u64, epoch: usize, n: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..n).collect();
    let mut rng = Rng::new(seed ^ 0xE90C ^ ((epoch as u64) << 32));
    for i in (1..n).rev() {
        order.swap(i, rng.below(i + 1));
    }
    order
}

/// One preference step: the policy's log-probabilities of the pairs' chosen and rejected
/// responses in one `[2m, len]` forward pass, the loss against the reference's `ref_c`, `ref_r`
/// (constants), backward, an Adam step. Returns the new policy, the loss and the metrics.
#[allow(clippy::too_many_arguments)]
pub fn preference_step(
    policy: Lm,
    optim: &mut ModuleOptimizer,
    loss: &DpoLoss,
    pairs: &[&EncodedPair],
    ref_c: &[f64],
    ref_r: &[f64],
    lr: f64,
    device: &Device,
) -> (Lm, f64, DpoMetrics) {
    let m = pairs.len();
    let mut seqs: Vec<&Encoded> = pairs.iter().map(|p| &p.chosen).collect();
    seqs.extend(pairs.iter().map(|p| &p.rejected));
    let lp = logprobs(&policy, &seqs, device);
    let (pc, pr) = (lp.clone().narrow(0, 0, m), lp.narrow(0, m, m));
    let constant = |v: &[f64]| {
        let x: Vec<f32> = v.iter().map(|&x| x as f32).collect();
        Tensor::<1>::from_data(TensorData::new(x, [m]), device)
    };
    let (l, metrics) = loss.forward(pc, pr, constant(ref_c), constant(ref_r));
    let value: f64 = l.clone().into_scalar::<f64>();
    let grads = GradientsParams::from_grads(l.backward(), &policy);
    (optim.step(lr, policy, grads), value, metrics)
}

/// Runs SFT (or loads it from `<dir>/..` as cache), then the preference stage, checkpointing in
/// `dir` and resuming from its checkpoint when the config matches.
///
/// # Errors
/// A bad config, unreadable data, or a failing checkpoint.
pub fn run(
    config: &LangConfig,
    dir: Option<&Path>,
    device: &Device,
    mut progress: impl FnMut(Progress),
) -> Result<LangResult, LangError> {
    let loss = config.validate()?;
    let data = load_dataset(config)?;
    let cache = dir.and_then(Path::parent);
    let of = config.sft.steps;
    let (sft_model, sft_log) =
        reference(config, &data, cache, device, |step, nll| progress(Progress::Sft { step, of, nll }))?;
    let reference = sft_model.valid();
    let plain = device.clone().without_autodiff();
    let sides = |set: &[EncodedPair]| {
        (side_logprobs(&reference, set, true, &plain), side_logprobs(&reference, set, false, &plain))
    };
    let ((ref_c, ref_r), (test_c, test_r)) = (sides(&data.train), sides(&data.test));

    let n = data.train.len();
    let bs = config.train.batch_size.min(n.max(1));
    let per_epoch = n.div_ceil(bs);
    let total = per_epoch * config.train.epochs;
    let win_n = config.eval.win_prompts.min(data.test.len());
    let prompts: Vec<String> =
        data.test[..win_n].iter().map(|p| data.records[p.index].prompt.clone()).collect();
    let sample_seed = config.seed ^ 0x5A3F1E;
    let sft_samples = sample(&reference, &prompts, &config.eval, config.model.max_len, sample_seed, &plain);

    let ckpt = dir.map(|d| d.join(file::CHECKPOINT_DIR));
    let config_toml = toml::to_string(config).expect("config serialises");
    let mut policy = sft_model;
    let mut optim = AdamConfig::new().init();
    let mut state = State { train_tau: vec![None; n], ..State::default() };
    if let Some(c) = &ckpt
        && c.join(file::STATE).exists()
        && std::fs::read_to_string(c.join(file::CONFIG)).ok().as_deref() == Some(&config_toml)
    {
        let read = |f: &str| {
            std::fs::read(c.join(f))
                .map_err(|e| LangError::Record { path: c.join(f), message: e.to_string() })
        };
        state = serde_json::from_slice(&read(file::STATE)?)
            .map_err(|e| LangError::Record { path: c.join(file::STATE), message: e.to_string() })?;
        policy = load_model(&config.model, &c.join(file::MODEL), device)?;
        optim = optim
            .from_bytes(burn::tensor::Bytes::from_bytes_vec(read(file::OPTIM)?))
            .map_err(record_err(&c.join(file::OPTIM)))?;
    }

    let evaluate = |policy: &Lm,
                    step: usize,
                    with_win: bool|
     -> (PrefEval, Vec<f64>, Vec<f64>, Vec<String>) {
        let frozen = policy.valid();
        let (acc, margin, margins, tau) = held_out(&frozen, &loss, &data.test, &test_c, &test_r, &plain);
        let (mut win_rate, mut w, mut t, mut l, mut samples) = (f64::NAN, 0, 0, 0, vec![]);
        if with_win && win_n > 0 {
            samples = sample(&frozen, &prompts, &config.eval, config.model.max_len, sample_seed, &plain);
            (w, t, l) = judge(&prompts, &samples, &sft_samples);
            win_rate = (w as f64 + 0.5 * t as f64) / win_n as f64;
        }
        let e =
            PrefEval { step, test_accuracy: acc, test_margin: margin, win_rate, wins: w, ties: t, losses: l };
        (e, margins, tau, samples)
    };
    if state.step == 0 && state.evals.is_empty() {
        let (e, ..) = evaluate(&policy, 0, true);
        progress(Progress::Eval(&e));
        state.evals.push(e);
    }
    while state.step < total {
        let (epoch, k) = (state.step / per_epoch, state.step % per_epoch);
        let order = epoch_order(config.seed, epoch, n);
        let idx = &order[k * bs..((k + 1) * bs).min(n)];
        let batch_pairs: Vec<&EncodedPair> = idx.iter().map(|&i| &data.train[i]).collect();
        let rc: Vec<f64> = idx.iter().map(|&i| ref_c[i]).collect();
        let rr: Vec<f64> = idx.iter().map(|&i| ref_r[i]).collect();
        let m = idx.len();
        let (next, value, metrics) =
            preference_step(policy, &mut optim, &loss, &batch_pairs, &rc, &rr, config.train.lr, device);
        policy = next;
        for (j, &i) in idx.iter().enumerate() {
            state.train_tau[i] = Some(metrics.tau[j]);
        }
        state.step += 1;
        let s = PrefStep {
            step: state.step,
            epoch,
            loss: value,
            rewards_chosen: metrics.rewards_chosen,
            rewards_rejected: metrics.rewards_rejected,
            rewards_accuracies: metrics.rewards_accuracies,
            tau_mean: metrics.tau.iter().sum::<f64>() / m as f64,
        };
        progress(Progress::Pref { of: total, step: &s });
        state.steps.push(s);
        if state.step.is_multiple_of(config.eval.every) && state.step < total {
            let (e, ..) = evaluate(&policy, state.step, false);
            progress(Progress::Eval(&e));
            state.evals.push(e);
        }
        if let Some(c) = &ckpt
            && config.checkpoint_every > 0
            && state.step.is_multiple_of(config.checkpoint_every)
            && state.step < total
        {
            save_model(&policy, &c.join(file::MODEL))?;
            write_atomic(
                &c.join(file::OPTIM),
                &optim.into_bytes().map_err(record_err(&c.join(file::OPTIM)))?,
            )?;
            write_atomic(&c.join(file::CONFIG), config_toml.as_bytes())?;
            write_atomic(
                &c.join(file::STATE),
                serde_json::to_string(&state).expect("state serialises").as_bytes(),
            )?;
        }
    }
    let (e, test_margins, test_tau, samples) = evaluate(&policy, state.step, true);
    progress(Progress::Eval(&e));
    state.evals.push(e);
    if let Some(d) = dir {
        save_model(&policy, &d.join(file::MODEL))?;
    }
    // Train pairs: margins under the final policy, τ at their last step.
    let (_, _, train_margins) =
        margins(&policy.valid(), &data.train, &ref_c, &ref_r, config.loss.beta, &plain);
    let mut pairs: Vec<PairOutcome> = (0..n)
        .map(|i| PairOutcome {
            index: data.train[i].index,
            test: false,
            margin: train_margins[i],
            tau: state.train_tau[i].unwrap_or(f64::NAN),
        })
        .collect();
    pairs.extend(data.test.iter().enumerate().map(|(i, p)| PairOutcome {
        index: p.index,
        test: true,
        margin: test_margins[i],
        tau: test_tau[i],
    }));
    let samples = prompts.into_iter().zip(samples).zip(sft_samples).map(|((p, a), b)| (p, a, b)).collect();
    Ok(LangResult {
        sft: sft_log,
        steps: state.steps,
        evals: state.evals,
        pairs,
        records: data.records,
        samples,
    })
}
