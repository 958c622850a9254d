//! The language study end to end (Section 5.2, Appendix C.2): SFT on the chosen responses gives
//! the reference πref (frozen; its log-probabilities are computed once), then a DPO-family loss
//! ([`crate::dpo`]) trains the policy from it with Adam on
//! `h = [log π(y_w|x) − log πref(y_w|x)] − [log π(y_l|x) − log πref(y_l|x)]`.
//!
//! Evaluation, as in the paper with the gold reward in the judge's place: preference accuracy on
//! held-out pairs (implicit reward margin `βh > 0`), and the win rate against the SFT model on
//! held-out prompts (one sampled response each, judged by [`gold_reward`]; wins, ties, losses).
//! Every pair's final margin and τ are kept for the τ analysis (Figs. 5 and 6).
//!
//! [`run`] is resumable: with a run directory it checkpoints the policy, Adam's state and the
//! metrics every `checkpoint_every` steps (burnpack records, written atomically) and continues
//! from the last checkpoint of the same config.

use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use burn::store::ModuleRecord;
use polars::prelude::*;
use serde::{Deserialize, Serialize};

use super::data::{PreferenceRecord, read_jsonl, read_parquet_records};
use super::model::{Lm, LmConfig};
use super::synthetic::{generate, gold_reward};
use super::tokenize::{Encoded, batch, encode};
use crate::dpo::{DpoLoss, DpoMetrics};
use crate::rng::Rng;
use crate::store::{col, file};
use crate::store::{write_atomic, write_parquet};

pub use super::config::{DataConfig, EvalConfig, LangConfig, LangError, PrefConfig, SftConfig, device};
pub use super::sample::{judge, sample};

/// A pair ready for the model, with its split index into the records.
#[derive(Clone, Debug)]
pub struct EncodedPair {
    /// Index into the records.
    pub index: usize,
    /// `prompt + chosen`.
    pub chosen: Encoded,
    /// `prompt + rejected`.
    pub rejected: Encoded,
}

/// The records, split into train and test, encoded.
#[derive(Clone, Debug)]
pub struct Dataset {
    /// All records, in file order.
    pub records: Vec<PreferenceRecord>,
    /// Training pairs.
    pub train: Vec<EncodedPair>,
    /// Held-out pairs.
    pub test: Vec<EncodedPair>,
    /// Records skipped as malformed (when asked to skip).
    pub skipped: usize,
}

/// Reads or generates the pairs and splits them (a seeded shuffle; the last `test_fraction`
/// is held out).
///
/// # Errors
/// Unreadable data, or a response longer than the context.
pub fn load_dataset(config: &LangConfig) -> Result<Dataset, LangError> {
    let (records, skipped) = match &config.data.path {
        None => (generate(&config.data.synthetic), 0),
        Some(p) => {
            let skip = config.data.skip_malformed;
            let report = if p.extension().is_some_and(|e| e == "parquet") {
                read_parquet_records(p, skip)?
            } else {
                read_jsonl(p, skip)?
            };
            let n = report.skipped.len();
            (report.records, n)
        }
    };
    let mut order: Vec<usize> = (0..records.len()).collect();
    let mut rng = Rng::new(config.seed ^ 0x5_9117);
    for i in (1..order.len()).rev() {
        order.swap(i, rng.below(i + 1));
    }
    let n_test = ((records.len() as f64) * config.test_fraction).round().max(1.0) as usize;
    let n_test = n_test.min(records.len().saturating_sub(1));
    let enc = |i: usize| -> Result<EncodedPair, LangError> {
        let r = &records[i];
        let e = |side, resp: &str| {
            encode(&r.prompt, resp, config.model.max_len).map_err(|source| LangError::TooLong {
                index: i,
                side,
                source,
            })
        };
        Ok(EncodedPair { index: i, chosen: e("chosen", &r.chosen)?, rejected: e("rejected", &r.rejected)? })
    };
    let split = records.len() - n_test;
    let train = order[..split].iter().map(|&i| enc(i)).collect::<Result<Vec<_>, _>>()?;
    let test = order[split..].iter().map(|&i| enc(i)).collect::<Result<Vec<_>, _>>()?;
    Ok(Dataset { records, train, test, skipped })
}

/// Summed response log-probabilities of `seqs` on `device` (tracked when the model is).
pub fn logprobs(model: &Lm, seqs: &[&Encoded], device: &Device) -> Tensor<1> {
    model.sequence_logprob(&batch(seqs), device)
}

/// [`logprobs`] on the host in chunks of `chunk`, for a frozen model.
pub fn host_logprobs(model: &Lm, seqs: &[&Encoded], chunk: usize, device: &Device) -> Vec<f64> {
    seqs.chunks(chunk.max(1))
        .flat_map(|c| crate::loss::to_host(&logprobs(model, c, device).cast(burn::tensor::FloatDType::F64)))
        .collect()
}

/// One SFT step's mean negative log-likelihood per response token.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SftStep {
    /// 1-based step.
    pub step: usize,
    /// Mean NLL per response token (nats).
    pub nll: f64,
}

/// Trains the reference: next-token NLL on `prompt + chosen` with the prompt masked, Adam.
pub fn sft(
    config: &LangConfig,
    data: &Dataset,
    device: &Device,
    mut progress: impl FnMut(usize, f64),
) -> (Lm, Vec<SftStep>) {
    let mut model = config.model.init_seeded(config.seed, device);
    let mut optim = AdamConfig::new().init();
    let mut rng = Rng::new(config.seed ^ 0x5F7);
    let mut log = Vec::with_capacity(config.sft.steps);
    let n = data.train.len();
    for step in 1..=config.sft.steps {
        let seqs: Vec<&Encoded> =
            (0..config.sft.batch_size).map(|_| &data.train[rng.below(n)].chosen).collect();
        let b = batch(&seqs);
        let tokens_in_mask = b.mask.iter().filter(|&&m| m).count().max(1) as f64;
        let loss = model.sequence_logprob(&b, device).sum().neg().div_scalar(tokens_in_mask);
        let nll: f64 = loss.clone().into_scalar::<f64>();
        let grads = GradientsParams::from_grads(loss.backward(), &model);
        model = optim.step(config.sft.lr, model, grads);
        log.push(SftStep { step, nll });
        progress(step, nll);
    }
    (model, log)
}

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

fn record_err(path: &Path) -> impl Fn(burn::store::RecordError) -> LangError + '_ {
    move |e| LangError::Record { path: path.to_path_buf(), message: e.to_string() }
}

fn save_model(model: &Lm, path: &Path) -> Result<(), LangError> {
    let bytes = model.clone().into_record().into_bytes().map_err(record_err(path))?;
    Ok(write_atomic(path, &bytes)?)
}

fn load_model(config: &LmConfig, path: &Path, device: &Device) -> Result<Lm, LangError> {
    let bytes =
        std::fs::read(path).map_err(|e| LangError::Record { path: path.into(), message: e.to_string() })?;
    let record =
        ModuleRecord::from_bytes(burn::tensor::Bytes::from_bytes_vec(bytes)).map_err(record_err(path))?;
    config.load(record, device).map_err(record_err(path))
}

/// The SFT reference of `config`: loaded from `cache/sft-<key>/model.bpk` when a cache folder is
/// given and holds it, otherwise trained (and stored there).
///
/// # Errors
/// Unreadable or unwritable cache files.
pub fn reference(
    config: &LangConfig,
    data: &Dataset,
    cache: Option<&Path>,
    device: &Device,
    mut progress: impl FnMut(Progress),
) -> Result<(Lm, Vec<SftStep>), LangError> {
    let key = config.sft_key();
    let dir = cache.map(|c| c.join(format!("sft-{:016x}", fnv1a(key.as_bytes()))));
    if let Some(dir) = &dir {
        let model_path = dir.join(file::MODEL);
        if model_path.exists()
            && std::fs::read_to_string(dir.join(file::CONFIG)).ok().as_deref() == Some(&key)
        {
            return Ok((load_model(&config.model, &model_path, device)?, vec![]));
        }
    }
    let of = config.sft.steps;
    let (model, log) = sft(config, data, device, |step, nll| progress(Progress::Sft { step, of, nll }));
    if let Some(dir) = &dir {
        save_model(&model, &dir.join(file::MODEL))?;
        write_atomic(&dir.join(file::CONFIG), key.as_bytes())?;
        let mut df = sft_frame(&log);
        write_parquet(&mut df, &dir.join(file::SFT), &crate::store::provenance("sft", &key))?;
    }
    Ok((model, log))
}

/// 64-bit FNV-1a (a stable cache key).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3))
}

fn epoch_order(seed: u64, epoch: usize, n: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..n).collect();
    let mut rng = Rng::new(seed ^ 0xE90C ^ ((epoch as u64) << 32));
    for i in (1..n).rev() {
        order.swap(i, rng.below(i + 1));
    }
    order
}

/// Summed response log-probabilities of every pair's chosen (or rejected) side, frozen model.
fn side_logprobs(model: &Lm, set: &[EncodedPair], chosen: bool, device: &Device) -> Vec<f64> {
    let seqs: Vec<&Encoded> = set.iter().map(|p| if chosen { &p.chosen } else { &p.rejected }).collect();
    host_logprobs(model, &seqs, 64, device)
}

/// The frozen `policy`'s log-probabilities of `set` (chosen, rejected) and its implicit reward
/// margins `βh` against the reference's `ref_c`, `ref_r`.
fn margins(
    policy: &Lm,
    set: &[EncodedPair],
    ref_c: &[f64],
    ref_r: &[f64],
    beta: f64,
    device: &Device,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (pc, pr) = (side_logprobs(policy, set, true, device), side_logprobs(policy, set, false, device));
    let m = (0..set.len()).map(|i| beta * ((pc[i] - ref_c[i]) - (pr[i] - ref_r[i]))).collect();
    (pc, pr, m)
}

/// Held-out accuracy and mean margin of `policy` (frozen), and the per-pair margins and τ.
fn held_out(
    policy: &Lm,
    loss: &DpoLoss,
    test: &[EncodedPair],
    ref_c: &[f64],
    ref_r: &[f64],
    device: &Device,
) -> (f64, f64, Vec<f64>, Vec<f64>) {
    let (pc, pr, margins) = margins(policy, test, ref_c, ref_r, loss.config().beta, device);
    let (_, m) = loss.forward_host(&pc, &pr, ref_c, ref_r);
    let n = margins.len().max(1) as f64;
    let acc = margins.iter().filter(|&&x| x > 0.0).count() as f64 / n;
    (acc, margins.iter().sum::<f64>() / n, margins, m.tau)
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
    let (sft_model, sft_log) = reference(config, &data, cache, device, &mut progress)?;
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

/// SFT log as a frame: `step, nll`.
pub fn sft_frame(log: &[SftStep]) -> DataFrame {
    df!(
        col::lang::STEP => log.iter().map(|s| s.step as u64).collect::<Vec<_>>(),
        col::lang::NLL => log.iter().map(|s| s.nll).collect::<Vec<_>>(),
    )
    .expect("equal lengths")
}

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
