//! Evaluation of a frozen language model: held-out preference accuracy from the implicit reward
//! margins, sampled responses (one per prompt, temperature sampling until EOS) and the gold
//! reward's verdict on them against another model's (wins, ties, losses).

use burn::prelude::*;
use burn::tensor::activation::log_softmax;

use super::config::EvalConfig;
use super::dataset::EncodedPair;
use super::model::{Lm, host_logprobs, tokens};
use super::synthetic::gold_reward;
use super::tokenize::Encoded;
use super::tokenize::{BOS, EOS, VOCAB};
use crate::dpo::DpoLoss;
use crate::rng::Rng;

/// Samples one response per prompt from a frozen model: bytes drawn from
/// `softmax(logits / temperature)` until EOS or `max_new` bytes (decoded lossily as UTF-8).
pub fn sample(
    model: &Lm,
    prompts: &[String],
    eval: &EvalConfig,
    max_len: usize,
    seed: u64,
    device: &Device,
) -> Vec<String> {
    let mut rng = Rng::new(seed);
    let mut seqs: Vec<Vec<u32>> = prompts
        .iter()
        .map(|p| {
            let bytes = p.as_bytes();
            let keep = bytes.len().min(max_len.saturating_sub(eval.max_new_tokens + 1));
            std::iter::once(BOS).chain(bytes[bytes.len() - keep..].iter().map(|&b| u32::from(b))).collect()
        })
        .collect();
    let starts: Vec<usize> = seqs.iter().map(Vec::len).collect();
    let mut done = vec![false; seqs.len()];
    for _ in 0..eval.max_new_tokens {
        let live: Vec<usize> = (0..seqs.len()).filter(|&i| !done[i]).collect();
        if live.is_empty() {
            break;
        }
        let t = live.iter().map(|&i| seqs[i].len()).max().unwrap_or(1);
        let mut ids = Vec::with_capacity(live.len() * t);
        for &i in &live {
            ids.extend(
                seqs[i].iter().copied().chain(std::iter::repeat_n(super::tokenize::PAD, t - seqs[i].len())),
            );
        }
        let logits = model.forward(tokens(&ids, live.len(), t, device));
        // The logits at each row's last real position.
        let idx: Vec<i64> = live.iter().map(|&i| (seqs[i].len() - 1) as i64).collect();
        let idx = Tensor::<1, Int>::from_data(TensorData::new(idx, [live.len()]), device)
            .reshape([live.len(), 1, 1])
            .expand([live.len(), 1, VOCAB]);
        let last = log_softmax(logits.gather(1, idx).squeeze_dim::<2>(1).div_scalar(eval.temperature), 1);
        let lp: Vec<f32> = last.into_data().convert::<f32>().try_to_vec::<f32>().expect("f32 logits");
        for (row, &i) in live.iter().enumerate() {
            let probs = &lp[row * VOCAB..(row + 1) * VOCAB];
            let u = rng.uniform();
            let mut acc = 0.0;
            let mut tok = EOS;
            for (k, &l) in probs.iter().enumerate() {
                acc += f64::from(l).exp();
                if u < acc {
                    tok = k as u32;
                    break;
                }
            }
            if tok >= 256 {
                done[i] = true;
            } else {
                seqs[i].push(tok);
            }
        }
    }
    seqs.iter()
        .zip(&starts)
        .map(|(s, &st)| {
            String::from_utf8_lossy(&s[st..].iter().map(|&b| b as u8).collect::<Vec<u8>>()).into_owned()
        })
        .collect()
}

/// Wins, ties and losses of `policy` against `reference` responses by the gold reward.
pub fn judge(prompts: &[String], policy: &[String], reference: &[String]) -> (usize, usize, usize) {
    let (mut w, mut t, mut l) = (0, 0, 0);
    for ((p, a), b) in prompts.iter().zip(policy).zip(reference) {
        let (ra, rb) = (gold_reward(p, a), gold_reward(p, b));
        if (ra - rb).abs() < 1e-9 {
            t += 1;
        } else if ra > rb {
            w += 1;
        } else {
            l += 1;
        }
    }
    (w, t, l)
}

/// Summed response log-probabilities of every pair's chosen (or rejected) side, frozen model.
pub(super) fn side_logprobs(model: &Lm, set: &[EncodedPair], chosen: bool, device: &Device) -> Vec<f64> {
    let seqs: Vec<&Encoded> = set.iter().map(|p| if chosen { &p.chosen } else { &p.rejected }).collect();
    host_logprobs(model, &seqs, 64, device)
}

/// The frozen `policy`'s log-probabilities of `set` (chosen, rejected) and its implicit reward
/// margins `βh` against the reference's `ref_c`, `ref_r`.
pub fn margins(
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
pub fn held_out(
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
