//! The language study end to end (Section 5.2, Appendix C.2): SFT on the chosen responses gives
//! the reference πref (frozen; its log-probabilities are computed once), then a DPO-family loss
//! ([`crate::dpo`]) trains the policy from it on
//! `h = [log π(y_w|x) − log πref(y_w|x)] − [log π(y_l|x) − log πref(y_l|x)]`, with the optimiser,
//! schedule, accumulation and clipping of [`super::optim`].
//!
//! Evaluation ([`super::eval`]), as in the paper with the gold reward in the judge's place, on
//! two held-out splits: **validation** (every `eval.every` steps, and at the end; a sweep chooses
//! its best run here) and **test** (at the end; the chosen runs are reported here). Each final
//! evaluation measures preference accuracy (against the labels and the gold ordering, beside the
//! Bayes ceiling), and on one sampled response per prompt the win rate against the SFT model,
//! the mean paired gold-reward difference, the valid-word share, the EOS rate and the
//! sequence-level KL(π‖πref). Every pair's final margin and τ are kept for the τ analysis
//! (Figs. 5 and 6).
//!
//! The logged step metrics carry TRL's names (`rewards/…`, `logps/…`, `logits/…`); `loss` is the
//! full objective (for Ada-DPO with its τ regulariser) and `loss/fit` the fit term alone (what the
//! authors' trainer logs).
//!
//! [`run`] is resumable: with a run directory it checkpoints the policy, the optimiser's state
//! and the metrics every `checkpoint_every` optimiser steps (burnpack records, written
//! atomically) and continues from the last checkpoint of the same config.

use std::path::Path;

use burn::module::Module;
use burn::optim::{GradientsAccumulator, GradientsParams, ModuleOptimizer};
use burn::prelude::*;

use super::checkpoint::{Checkpoints, TrainState};
use super::config::{LangConfig, LangError};
use super::dataset::{EncodedPair, Split, load_dataset};
use super::eval::{
    Fluency, HeldOut, Judgement, Sample, fluency, held_out, judge, kl_on_samples, sample, side_logprobs,
};
use super::model::Lm;
use super::optim::clip_global_norm;
use super::result::{LangResult, PairOutcome, PrefEval, PrefStep, SampledPair};
use super::sft::{reference, save_model};
use super::synthetic::gold_reward;
use super::tokenize::{Encoded, Tokenizer, batch};
use crate::dpo::{DpoLoss, DpoMetrics};
use crate::rng::Rng;
use crate::store::file;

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

/// One micro-batch of pairs with the reference's log-probabilities of its sides (constants, in
/// the loss's units).
#[derive(Clone, Debug)]
pub struct MicroBatch<'a> {
    /// The pairs.
    pub pairs: Vec<&'a EncodedPair>,
    /// Reference log-probabilities of the chosen sides.
    pub ref_c: Vec<f64>,
    /// Same, rejected.
    pub ref_r: Vec<f64>,
}

/// A micro-batch's gradients (of its loss divided by `parts`) and its metrics.
struct MicroOut {
    grads: GradientsParams,
    loss: f64,
    metrics: DpoMetrics,
    logps: (f64, f64),
    logit_sums: (f64, f64),
    tokens: (usize, usize),
}

/// The policy's log-probabilities of the micro-batch's chosen and rejected responses in one
/// `[2m, len]` forward pass (per-token averages when the loss asks for them), the loss against
/// the reference, backward.
fn micro_step(
    policy: &Lm,
    loss: &DpoLoss,
    tokenizer: &Tokenizer,
    micro: &MicroBatch,
    parts: usize,
    device: &Device,
) -> MicroOut {
    let m = micro.pairs.len();
    let mut seqs: Vec<&Encoded> = micro.pairs.iter().map(|p| &p.chosen).collect();
    seqs.extend(micro.pairs.iter().map(|p| &p.rejected));
    let lens: Vec<usize> = seqs.iter().map(|s| s.response_len()).collect();
    let (mut lp, logit_sum) = policy.sequence_stats(&batch(&seqs, tokenizer.pad()), device);
    let constant = |v: Vec<f64>, n: usize| {
        let x: Vec<f32> = v.iter().map(|&x| x as f32).collect();
        Tensor::<1>::from_data(TensorData::new(x, [n]), device)
    };
    if loss.averages_logps() {
        lp = lp.div(constant(lens.iter().map(|&l| l.max(1) as f64).collect(), 2 * m));
    }
    let (pc, pr) = (lp.clone().narrow(0, 0, m), lp.narrow(0, m, m));
    let host = |t: &Tensor<1>| crate::loss::to_host(&t.clone().detach().cast(burn::tensor::FloatDType::F64));
    let (hc, hr) = (host(&pc), host(&pr));
    let logits = host(&logit_sum);
    let (l, metrics) =
        loss.forward(pc, pr, constant(micro.ref_c.clone(), m), constant(micro.ref_r.clone(), m));
    let value: f64 = l.clone().into_scalar::<f64>();
    let grads = GradientsParams::from_grads(l.div_scalar(parts as f64).backward(), policy);
    MicroOut {
        grads,
        loss: value,
        metrics,
        logps: (hc.iter().sum::<f64>() / m as f64, hr.iter().sum::<f64>() / m as f64),
        logit_sums: (logits[..m].iter().sum(), logits[m..].iter().sum()),
        tokens: (lens[..m].iter().sum(), lens[m..].iter().sum()),
    }
}

/// One optimiser step over `micro` (its gradients summed, each loss divided by their number),
/// the gradient clipped to `max_grad_norm` (global norm), at learning rate `lr`. Returns the new
/// policy, the step's metrics (`step` and `epoch` left 0) and every pair's τ in order.
#[allow(clippy::too_many_arguments)]
pub fn preference_step(
    policy: Lm,
    optim: &mut ModuleOptimizer,
    loss: &DpoLoss,
    tokenizer: &Tokenizer,
    micro: &[MicroBatch],
    lr: f64,
    max_grad_norm: Option<f64>,
    device: &Device,
) -> (Lm, PrefStep, Vec<f64>) {
    let mut acc = GradientsAccumulator::<Lm>::new();
    let parts = micro.len().max(1);
    let (mut s, mut taus) = (PrefStep::default(), vec![]);
    let (mut logits, mut tokens) = ((0.0, 0.0), (0usize, 0usize));
    for mb in micro {
        let out = micro_step(&policy, loss, tokenizer, mb, parts, device);
        acc.accumulate(&policy, out.grads);
        let k = parts as f64;
        s.loss += out.loss / k;
        s.loss_fit += out.metrics.loss_fit / k;
        s.rewards_chosen += out.metrics.rewards_chosen / k;
        s.rewards_rejected += out.metrics.rewards_rejected / k;
        s.rewards_margins += out.metrics.rewards_margins / k;
        s.rewards_accuracies += out.metrics.rewards_accuracies / k;
        s.logps_chosen += out.logps.0 / k;
        s.logps_rejected += out.logps.1 / k;
        logits = (logits.0 + out.logit_sums.0, logits.1 + out.logit_sums.1);
        tokens = (tokens.0 + out.tokens.0, tokens.1 + out.tokens.1);
        taus.extend(out.metrics.tau);
    }
    s.logits_chosen = logits.0 / tokens.0.max(1) as f64;
    s.logits_rejected = logits.1 / tokens.1.max(1) as f64;
    s.tau_mean = taus.iter().sum::<f64>() / taus.len().max(1) as f64;
    s.lr = lr;
    let (grads, norm) = clip_global_norm(&policy, acc.grads(), max_grad_norm);
    s.grad_norm = norm;
    (optim.step(lr, policy, grads), s, taus)
}

/// What every stage of a run reads: its settings, the tokenizer, the loss, the frozen SFT
/// reference, the reference's log-probabilities of the training pairs, and the plain device
/// evaluation runs on.
struct Context<'a> {
    config: &'a LangConfig,
    loss: &'a DpoLoss,
    data: &'a super::dataset::Dataset,
    reference: Lm,
    plain: Device,
    /// The reference's `(chosen, rejected)` log-probabilities of each training pair.
    train_ref: (Vec<f64>, Vec<f64>),
}

impl<'a> Context<'a> {
    /// The reference's log-probabilities of both sides of `set`.
    fn sides(&self, set: &[EncodedPair]) -> (Vec<f64>, Vec<f64>) {
        let (tok, avg) = (&self.data.tokenizer, self.loss.averages_logps());
        (
            side_logprobs(&self.reference, tok, set, true, avg, &self.plain),
            side_logprobs(&self.reference, tok, set, false, avg, &self.plain),
        )
    }
}

/// A held-out split's fixed inputs: its pairs, the reference's log-probabilities, the gold
/// ordering, the prompts judged and the SFT model's samples of them.
struct HeldOutSplit<'a> {
    split: Split,
    pairs: &'a [EncodedPair],
    ref_c: Vec<f64>,
    ref_r: Vec<f64>,
    gold_sign: Option<Vec<f64>>,
    bayes: f64,
    prompts: Vec<String>,
    sft_samples: Vec<Sample>,
    seed: u64,
}

impl<'a> HeldOutSplit<'a> {
    /// Stage 1: what evaluating on `split` needs, computed once: the reference's
    /// log-probabilities, the gold ordering of each pair (synthetic data), the first
    /// `eval.win_prompts` prompts, each listed `eval.samples_per_prompt` times in a row, and the
    /// SFT model's samples of them (seeded by the run's seed and `salt`): the policy's k-th
    /// sample of a prompt is judged against the SFT model's k-th.
    fn prepare(ctx: &Context<'a>, split: Split, salt: u64) -> Self {
        let (config, data) = (ctx.config, ctx.data);
        let pairs = data.split(split);
        let (ref_c, ref_r) = ctx.sides(pairs);
        let gold_sign = data.gold.then(|| {
            pairs
                .iter()
                .map(|p| {
                    let r = &data.records[p.index];
                    let d =
                        gold_reward(&r.prompt, &r.chosen, true) - gold_reward(&r.prompt, &r.rejected, true);
                    if d.abs() < 1e-12 { 0.0 } else { d.signum() }
                })
                .collect()
        });
        let n = config.eval.win_prompts.min(pairs.len());
        let prompts: Vec<String> = pairs[..n]
            .iter()
            .flat_map(|p| {
                std::iter::repeat_n(data.records[p.index].prompt.clone(), config.eval.samples_per_prompt)
            })
            .collect();
        let seed = (config.seed ^ 0x5A3F1E) ^ salt;
        let sft_samples = sample(
            &ctx.reference,
            &data.tokenizer,
            &prompts,
            &config.eval,
            config.model.max_len,
            seed,
            &ctx.plain,
        );
        HeldOutSplit {
            split,
            pairs,
            ref_c,
            ref_r,
            gold_sign,
            bayes: data.bayes_accuracy(pairs),
            prompts,
            sft_samples,
            seed,
        }
    }
}

/// How the preference stage counts its steps: micro-batches of `batch_size` pairs, `accum` of
/// them per optimiser step, an optimiser step never spanning two epochs (as Hugging Face's
/// Trainer: an epoch's last step takes the micro-batches left).
struct StepPlan {
    n: usize,
    batch_size: usize,
    per_epoch: usize,
    accum: usize,
    steps_per_epoch: usize,
    total: usize,
}

impl StepPlan {
    fn of(config: &LangConfig, n: usize) -> Self {
        let batch_size = config.train.batch_size.min(n.max(1));
        let per_epoch = n.div_ceil(batch_size);
        let accum = config.train.grad_accumulation;
        let steps_per_epoch = per_epoch.div_ceil(accum);
        StepPlan {
            n,
            batch_size,
            per_epoch,
            accum,
            steps_per_epoch,
            total: steps_per_epoch * config.train.epochs,
        }
    }

    /// Stage 2: the micro-batches of optimiser step `step` (each with the training indices it
    /// holds) and its epoch, from the epoch's shuffled order (`orders` keeps the current one).
    fn micro_batches<'d>(
        &self,
        step: usize,
        ctx: &'d Context<'_>,
        orders: &mut Option<(usize, Vec<usize>)>,
    ) -> (Vec<(Vec<usize>, MicroBatch<'d>)>, usize) {
        let (data, (ref_c, ref_r)) = (ctx.data, &ctx.train_ref);
        let (bs, n) = (self.batch_size, self.n);
        let mut micro = Vec::with_capacity(self.accum);
        let mut first_epoch = None;
        let epoch = step / self.steps_per_epoch;
        for j in 0..self.accum {
            let k = (step % self.steps_per_epoch) * self.accum + j;
            if k >= self.per_epoch {
                break;
            }
            first_epoch.get_or_insert(epoch);
            if orders.as_ref().is_none_or(|(e, _)| *e != epoch) {
                *orders = Some((epoch, epoch_order(ctx.config.seed, epoch, n)));
            }
            let order = &orders.as_ref().expect("just set").1;
            let idx = &order[k * bs..((k + 1) * bs).min(n)];
            micro.push((
                idx.to_vec(),
                MicroBatch {
                    pairs: idx.iter().map(|&i| &data.train[i]).collect(),
                    ref_c: idx.iter().map(|&i| ref_c[i]).collect(),
                    ref_r: idx.iter().map(|&i| ref_r[i]).collect(),
                },
            ));
        }
        (micro, first_epoch.unwrap_or(0))
    }
}

/// Stage 3: the held-out evaluation of `policy` on `h` at `step`: accuracy (labels and gold)
/// and margins from the implicit reward; with `with_samples`, the policy's samples of the
/// split's prompts, judged against the SFT model's by the gold reward when the task has one
/// (a user's file: only their EOS rate; an external judge reads them from the run directory),
/// and the sequence KL.
fn evaluate(
    ctx: &Context<'_>,
    policy: &Lm,
    h: &HeldOutSplit,
    step: usize,
    with_samples: bool,
) -> (PrefEval, HeldOut, Vec<Sample>) {
    let (config, tok, plain) = (ctx.config, &ctx.data.tokenizer, &ctx.plain);
    let frozen = policy.valid();
    let ho = held_out(&frozen, tok, ctx.loss, h.pairs, &h.ref_c, &h.ref_r, h.gold_sign.as_deref(), plain);
    let sft = if h.sft_samples.is_empty() || !ctx.data.gold {
        Fluency { valid_words: f64::NAN, eos_rate: f64::NAN, repeat_rate: f64::NAN }
    } else {
        fluency(&h.sft_samples)
    };
    let mut e = PrefEval {
        step,
        split: h.split.as_str().to_string(),
        accuracy: ho.accuracy,
        gold_accuracy: ho.gold_accuracy,
        bayes_accuracy: h.bayes,
        margin: ho.margin,
        win_rate: f64::NAN,
        wins: 0,
        ties: 0,
        losses: 0,
        gold: f64::NAN,
        gold_diff: f64::NAN,
        gold_diff_se: f64::NAN,
        valid_words: f64::NAN,
        eos_rate: f64::NAN,
        repeat_rate: f64::NAN,
        kl: f64::NAN,
        kl_se: f64::NAN,
        sft_valid_words: sft.valid_words,
        sft_eos_rate: sft.eos_rate,
        sft_repeat_rate: sft.repeat_rate,
    };
    let mut samples = vec![];
    if with_samples && !h.prompts.is_empty() {
        samples = sample(&frozen, tok, &h.prompts, &config.eval, config.model.max_len, h.seed, plain);
        if ctx.data.gold {
            let j: Judgement = judge(&h.prompts, &samples, &h.sft_samples);
            (e.win_rate, e.wins, e.ties, e.losses) = (j.win_rate, j.wins, j.ties, j.losses);
            (e.gold, e.gold_diff, e.gold_diff_se) = (j.gold, j.gold_diff, j.gold_diff_se);
            (e.valid_words, e.eos_rate, e.repeat_rate) = (j.valid_words, j.eos_rate, j.repeat_rate);
        } else {
            e.eos_rate = samples.iter().filter(|s| s.ended).count() as f64 / samples.len() as f64;
        }
        (e.kl, e.kl_se) = kl_on_samples(&frozen, &ctx.reference, tok, &samples, plain);
    }
    (e, ho, samples)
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
    let of = config.sft.steps;
    let (sft_model, sft_log) = reference(config, &data, dir.and_then(Path::parent), device, |step, nll| {
        progress(Progress::Sft { step, of, nll })
    })?;
    let mut ctx = Context {
        config,
        loss: &loss,
        data: &data,
        reference: sft_model.valid(),
        plain: device.clone().without_autodiff(),
        train_ref: (vec![], vec![]),
    };
    ctx.train_ref = ctx.sides(&data.train);
    let (val, test) =
        (HeldOutSplit::prepare(&ctx, Split::Val, 0), HeldOutSplit::prepare(&ctx, Split::Test, 0x7E57));
    let plan = StepPlan::of(config, data.train.len());
    let checkpoints = dir.map(|d| Checkpoints::of(d, config));
    let restored = match &checkpoints {
        Some(c) => c.restore(config, data.tokenizer.vocab_size(), device)?,
        None => None,
    };
    let (mut state, mut policy, mut optim) = restored.unwrap_or_else(|| {
        let state = TrainState { train_tau: vec![None; plan.n], ..TrainState::default() };
        (state, sft_model, config.train.optimizer())
    });
    if state.step == 0 && state.evals.is_empty() {
        let (e, ..) = evaluate(&ctx, &policy, &val, 0, false);
        progress(Progress::Eval(&e));
        state.evals.push(e);
    }
    let mut orders = None;
    while state.step < plan.total {
        policy = train_step(&ctx, &plan, policy, &mut optim, &mut state, &mut orders, device, &mut progress);
        let (step, last) = (state.step, state.step >= plan.total);
        if step.is_multiple_of(config.eval.every) && !last {
            let (e, ..) = evaluate(&ctx, &policy, &val, step, false);
            progress(Progress::Eval(&e));
            state.evals.push(e);
        }
        if let Some(c) = &checkpoints
            && config.checkpoint_every > 0
            && step.is_multiple_of(config.checkpoint_every)
            && !last
        {
            c.save(&state, &policy, &optim)?;
        }
    }
    let (pairs, samples) = finish(&ctx, &policy, &mut state, [&val, &test], &mut progress);
    if let Some(d) = dir {
        save_model(&policy, &d.join(file::MODEL))?;
    }
    Ok(LangResult {
        sft: sft_log,
        steps: state.steps,
        evals: state.evals,
        pairs,
        records: data.records,
        samples,
        truncated: data.truncated,
        skipped: data.skipped,
        gold: data.gold,
    })
}

/// Stage 2b: one optimiser step over its micro-batches ([`preference_step`] at the step's
/// learning rate), each training pair's τ recorded, the step's metrics reported and kept.
#[allow(clippy::too_many_arguments)]
fn train_step(
    ctx: &Context<'_>,
    plan: &StepPlan,
    policy: Lm,
    optim: &mut ModuleOptimizer,
    state: &mut TrainState,
    orders: &mut Option<(usize, Vec<usize>)>,
    device: &Device,
    progress: &mut impl FnMut(Progress),
) -> Lm {
    let config = ctx.config;
    let (micro, epoch) = plan.micro_batches(state.step, ctx, orders);
    let lr = config.train.lr_at(state.step, plan.total);
    let batches: Vec<MicroBatch> = micro.iter().map(|(_, m)| m.clone()).collect();
    let tok = &ctx.data.tokenizer;
    let (next, mut s, taus) =
        preference_step(policy, optim, ctx.loss, tok, &batches, lr, config.train.max_grad_norm, device);
    for (&i, t) in micro.iter().flat_map(|(idx, _)| idx.iter()).zip(taus) {
        state.train_tau[i] = Some(t);
    }
    state.step += 1;
    (s.step, s.epoch) = (state.step, epoch);
    progress(Progress::Pref { of: plan.total, step: &s });
    state.steps.push(s);
    next
}

/// Stage 4: every pair's final margin and τ (train pairs: τ at their last step; held-out pairs:
/// at the final margin) and the final evaluation of each held-out split with its samples.
fn finish(
    ctx: &Context<'_>,
    policy: &Lm,
    state: &mut TrainState,
    splits: [&HeldOutSplit; 2],
    progress: &mut impl FnMut(Progress),
) -> (Vec<PairOutcome>, Vec<SampledPair>) {
    let (data, (ref_c, ref_r)) = (ctx.data, &ctx.train_ref);
    let mut pairs: Vec<PairOutcome> = vec![];
    let mut samples: Vec<SampledPair> = vec![];
    let train_margins =
        held_out(&policy.valid(), &data.tokenizer, ctx.loss, &data.train, ref_c, ref_r, None, &ctx.plain)
            .margins;
    pairs.extend((0..data.train.len()).map(|i| PairOutcome {
        index: data.train[i].index,
        split: Split::Train.as_str().into(),
        margin: train_margins[i],
        tau: state.train_tau[i].unwrap_or(f64::NAN),
    }));
    for h in splits {
        let (e, ho, s) = evaluate(ctx, policy, h, state.step, true);
        progress(Progress::Eval(&e));
        state.evals.push(e);
        pairs.extend(h.pairs.iter().enumerate().map(|(i, p)| PairOutcome {
            index: p.index,
            split: h.split.as_str().into(),
            margin: ho.margins[i],
            tau: ho.tau[i],
        }));
        samples.extend(h.prompts.iter().zip(s).zip(&h.sft_samples).map(|((p, a), b)| SampledPair {
            split: h.split.as_str(),
            prompt: p.clone(),
            policy: a,
            sft: b.clone(),
        }));
    }
    (pairs, samples)
}
