//! Evaluation of a frozen language model:
//!
//! - held-out preference accuracy from the implicit reward margins `βh` ([`held_out`]), against
//!   the labels and against the gold ordering;
//! - sampled responses, one per prompt, temperature sampling until EOS or the length budget
//!   ([`sample`]);
//! - the gold reward's verdict on them against another model's ([`judge`]): wins, ties,
//!   losses, the mean paired gold-reward difference with its standard error, the share of
//!   valid words and of responses that ended;
//! - the sequence-level `KL(π ‖ πref) = E_{y∼π}[log π(y|x) − log πref(y|x)]`, estimated on the
//!   samples ([`kl_on_samples`]): with the gold reward, the DPO paper's reward–KL frontier.

use burn::prelude::*;
use burn::tensor::activation::log_softmax;

use super::config::EvalConfig;
use super::dataset::EncodedPair;
use super::model::{Lm, host_logprobs, tokens};
use super::synthetic::{gold_reward, repeats, word_validity};
use super::tokenize::{Encoded, Tokenizer};
use crate::dpo::DpoLoss;
use crate::rng::Rng;
use crate::stats::mean_se;

/// One sampled response.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Sample {
    /// The prompt's tokens the model saw (after BOS; its end kept when cut to fit).
    pub prompt: Vec<u32>,
    /// The response's tokens (without EOS).
    pub tokens: Vec<u32>,
    /// Whether the model ended it with EOS within the length budget.
    pub ended: bool,
    /// The response's text.
    pub text: String,
}

impl Sample {
    /// The sample as a sequence whose response log-probability is that of what was sampled
    /// (EOS included when it ended).
    pub fn encoded(&self, tokenizer: &Tokenizer) -> Encoded {
        Encoded::new(tokenizer.bos(), &self.prompt, &self.tokens, self.ended.then(|| tokenizer.eos()))
    }
}

/// Samples one response per prompt from a frozen model: tokens drawn from
/// `softmax(logits / temperature)` until a special token (EOS ends the response; BOS or PAD
/// stop it unended) or `eval.max_new_tokens` tokens.
pub fn sample(
    model: &Lm,
    tokenizer: &Tokenizer,
    prompts: &[String],
    eval: &EvalConfig,
    max_len: usize,
    seed: u64,
    device: &Device,
) -> Vec<Sample> {
    let mut rng = Rng::new(seed);
    let room = max_len.saturating_sub(eval.max_new_tokens + 1);
    let prompt_ids: Vec<Vec<u32>> = prompts
        .iter()
        .map(|p| {
            let ids = tokenizer.encode(p);
            ids[ids.len() - ids.len().min(room)..].to_vec()
        })
        .collect();
    let mut seqs: Vec<Vec<u32>> = prompt_ids
        .iter()
        .map(|p| std::iter::once(tokenizer.bos()).chain(p.iter().copied()).collect())
        .collect();
    let starts: Vec<usize> = seqs.iter().map(Vec::len).collect();
    let mut done = vec![false; seqs.len()];
    let mut ended = vec![false; seqs.len()];
    for _ in 0..eval.max_new_tokens {
        let live: Vec<usize> = (0..seqs.len()).filter(|&i| !done[i]).collect();
        if live.is_empty() {
            break;
        }
        let t = live.iter().map(|&i| seqs[i].len()).max().unwrap_or(1);
        let mut ids = Vec::with_capacity(live.len() * t);
        for &i in &live {
            ids.extend(
                seqs[i].iter().copied().chain(std::iter::repeat_n(tokenizer.pad(), t - seqs[i].len())),
            );
        }
        let logits = model.forward(tokens(&ids, live.len(), t, device));
        let vocab = logits.dims()[2];
        // The logits at each row's last real position.
        let idx: Vec<i64> = live.iter().map(|&i| (seqs[i].len() - 1) as i64).collect();
        let idx = Tensor::<1, Int>::from_data(TensorData::new(idx, [live.len()]), device)
            .reshape([live.len(), 1, 1])
            .expand([live.len(), 1, vocab]);
        let last = log_softmax(logits.gather(1, idx).squeeze_dim::<2>(1).div_scalar(eval.temperature), 1);
        let lp: Vec<f32> = last.into_data().convert::<f32>().try_to_vec::<f32>().expect("f32 logits");
        for (row, &i) in live.iter().enumerate() {
            let probs = &lp[row * vocab..(row + 1) * vocab];
            let u = rng.uniform();
            let mut acc = 0.0;
            let mut tok = tokenizer.eos();
            for (k, &l) in probs.iter().enumerate() {
                acc += f64::from(l).exp();
                if u < acc {
                    tok = k as u32;
                    break;
                }
            }
            if tokenizer.is_special(tok) {
                done[i] = true;
                ended[i] = tok == tokenizer.eos();
            } else {
                seqs[i].push(tok);
            }
        }
    }
    seqs.iter()
        .zip(&starts)
        .zip(prompt_ids)
        .zip(ended)
        .map(|(((s, &st), prompt), ended)| {
            let tokens = s[st..].to_vec();
            Sample { text: tokenizer.decode(&tokens), prompt, tokens, ended }
        })
        .collect()
}

/// The gold reward's verdict on a policy's samples against a reference's, prompt by prompt.
#[derive(Clone, Debug, PartialEq)]
pub struct Judgement {
    /// Prompts judged.
    pub n: usize,
    /// The policy's response has the higher gold reward.
    pub wins: usize,
    /// Equal gold rewards.
    pub ties: usize,
    /// The reference's is higher.
    pub losses: usize,
    /// `(wins + ties / 2) / n`.
    pub win_rate: f64,
    /// Mean gold reward of the policy's responses.
    pub gold: f64,
    /// Mean paired difference `r(policy) − r(reference)`.
    pub gold_diff: f64,
    /// Its standard error.
    pub gold_diff_se: f64,
    /// Share of the policy's words that are response words (pooled over its responses).
    pub valid_words: f64,
    /// Share of the policy's responses that ended with EOS.
    pub eos_rate: f64,
    /// Share of the policy's responses that repeat a word.
    pub repeat_rate: f64,
}

/// How well-formed a set of samples is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fluency {
    /// Share of valid words, pooled over the samples.
    pub valid_words: f64,
    /// Share of samples that ended with EOS.
    pub eos_rate: f64,
    /// Share of samples with a repeated word ([`repeats`] > 0): the padding the gold reward
    /// charges for.
    pub repeat_rate: f64,
}

/// The valid-word share (pooled), the EOS rate and the repeat rate of `samples`.
pub fn fluency(samples: &[Sample]) -> Fluency {
    let (valid, total) =
        samples.iter().map(|s| word_validity(&s.text)).fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    let n = samples.len().max(1) as f64;
    let ended = samples.iter().filter(|s| s.ended).count();
    let repeating = samples.iter().filter(|s| repeats(&s.text) > 0).count();
    Fluency {
        valid_words: valid as f64 / total.max(1) as f64,
        eos_rate: ended as f64 / n,
        repeat_rate: repeating as f64 / n,
    }
}

/// Judges `policy` against `reference` on `prompts` by [`gold_reward`] (non-words and a
/// missing EOS penalised).
pub fn judge(prompts: &[String], policy: &[Sample], reference: &[Sample]) -> Judgement {
    let (mut w, mut t, mut l) = (0, 0, 0);
    let mut diffs = Vec::with_capacity(prompts.len());
    let mut gold = 0.0;
    for ((p, a), b) in prompts.iter().zip(policy).zip(reference) {
        let (ra, rb) = (gold_reward(p, &a.text, a.ended), gold_reward(p, &b.text, b.ended));
        gold += ra;
        diffs.push(ra - rb);
        if (ra - rb).abs() < 1e-9 {
            t += 1;
        } else if ra > rb {
            w += 1;
        } else {
            l += 1;
        }
    }
    let n = diffs.len();
    let (gold_diff, gold_diff_se) = mean_se(&diffs);
    let Fluency { valid_words, eos_rate, repeat_rate } = fluency(policy);
    Judgement {
        n,
        wins: w,
        ties: t,
        losses: l,
        win_rate: (w as f64 + 0.5 * t as f64) / n.max(1) as f64,
        gold: gold / n.max(1) as f64,
        gold_diff,
        gold_diff_se,
        valid_words,
        eos_rate,
        repeat_rate,
    }
}

/// The sequence-level `KL(π ‖ πref)` estimated on samples drawn from π: the mean over samples
/// of `log π(y|x) − log πref(y|x)`, and its standard error. Unbiased when the samples were drawn
/// at temperature 1 and ended; a response cut by the length budget contributes the log-ratio of
/// its prefix.
pub fn kl_on_samples(
    policy: &Lm,
    reference: &Lm,
    tokenizer: &Tokenizer,
    samples: &[Sample],
    device: &Device,
) -> (f64, f64) {
    let enc: Vec<Encoded> = samples.iter().map(|s| s.encoded(tokenizer)).collect();
    let seqs: Vec<&Encoded> = enc.iter().collect();
    let lp = host_logprobs(policy, &seqs, tokenizer.pad(), 64, device);
    let lr = host_logprobs(reference, &seqs, tokenizer.pad(), 64, device);
    let d: Vec<f64> = lp.iter().zip(&lr).map(|(a, b)| a - b).collect();
    mean_se(&d)
}

/// The response log-probabilities of every pair's chosen (or rejected) side under a frozen
/// model: summed, or averaged per response token when `average` (IPO as TRL computes it).
pub fn side_logprobs(
    model: &Lm,
    tokenizer: &Tokenizer,
    set: &[EncodedPair],
    chosen: bool,
    average: bool,
    device: &Device,
) -> Vec<f64> {
    let seqs: Vec<&Encoded> = set.iter().map(|p| if chosen { &p.chosen } else { &p.rejected }).collect();
    let mut lp = host_logprobs(model, &seqs, tokenizer.pad(), 64, device);
    if average {
        for (x, s) in lp.iter_mut().zip(&seqs) {
            *x /= s.response_len().max(1) as f64;
        }
    }
    lp
}

/// A frozen model's held-out numbers on a set of pairs.
#[derive(Clone, Debug, PartialEq)]
pub struct HeldOut {
    /// Share of pairs with implicit reward margin `βh > 0`.
    pub accuracy: f64,
    /// Share of pairs whose margin's sign agrees with the gold ordering (pairs with equal gold
    /// rewards left out; NaN without a gold reward).
    pub gold_accuracy: f64,
    /// Mean margin `βh`.
    pub margin: f64,
    /// Per-pair margins.
    pub margins: Vec<f64>,
    /// Per-pair τ the loss gives the margins (1 for non-adaptive losses).
    pub tau: Vec<f64>,
}

/// Held-out accuracy and margins of a frozen `policy` on `set`, against the reference's
/// log-probabilities `ref_c`, `ref_r` (in the loss's units: summed, or averaged for IPO).
/// `gold_sign[i]` is the sign of the gold reward difference of pair i (chosen − rejected), or
/// `None` without a gold reward.
#[allow(clippy::too_many_arguments)]
pub fn held_out(
    policy: &Lm,
    tokenizer: &Tokenizer,
    loss: &DpoLoss,
    set: &[EncodedPair],
    ref_c: &[f64],
    ref_r: &[f64],
    gold_sign: Option<&[f64]>,
    device: &Device,
) -> HeldOut {
    let avg = loss.averages_logps();
    let pc = side_logprobs(policy, tokenizer, set, true, avg, device);
    let pr = side_logprobs(policy, tokenizer, set, false, avg, device);
    let beta = loss.config().beta;
    let margins: Vec<f64> =
        (0..set.len()).map(|i| beta * ((pc[i] - ref_c[i]) - (pr[i] - ref_r[i]))).collect();
    let (_, m) = loss.forward_host(&pc, &pr, ref_c, ref_r);
    let n = margins.len().max(1) as f64;
    let accuracy = margins.iter().filter(|&&x| x > 0.0).count() as f64 / n;
    let gold_accuracy = gold_sign.map_or(f64::NAN, |g| {
        let judged: Vec<(f64, f64)> =
            margins.iter().zip(g).filter(|(_, s)| **s != 0.0).map(|(&m, &s)| (m, s)).collect();
        judged.iter().filter(|(m, s)| m * s > 0.0).count() as f64 / judged.len().max(1) as f64
    });
    HeldOut { accuracy, gold_accuracy, margin: margins.iter().sum::<f64>() / n, margins, tau: m.tau }
}
