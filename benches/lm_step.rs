//! The language study's hot path on the default model (d 64, 4 heads, 2 blocks, the words
//! vocabulary of the training split): one preference step (a `[64, len]` forward of 32 pairs, the
//! loss, backward, Adam) for DPO and Ada-DPO side by side, one SFT step of 32 sequences, and the
//! frozen forward pass that gives the reference log-probabilities. Throughput is in tokens
//! (rows × padded length).
//! Run: `cargo bench --bench lm_step`; with the byte vocabulary (the study before issue 16):
//! `ADAPREF_LM_TOKENIZER=bytes cargo bench --bench lm_step`; on burn's ndarray backend instead of
//! flex: `ADAPREF_LM_DEVICE=ndarray cargo bench --bench lm_step --features burn-ndarray`.

use adapref::dpo::{DpoConfig, DpoMethod};
use adapref::lang::LmConfig;
use adapref::lang::{Encoded, TokenizerKind, batch};
use adapref::lang::{EncodedPair, LangConfig, MicroBatch, host_logprobs, load_dataset, preference_step};
use burn::optim::{AdamConfig, GradientsParams};
use burn::prelude::*;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};

fn bench(c: &mut Criterion) {
    let mut config = LangConfig::default();
    let kind = std::env::var("ADAPREF_LM_TOKENIZER").unwrap_or_else(|_| "words".into());
    config.data.tokenizer = kind.parse::<TokenizerKind>().unwrap();
    let data = load_dataset(&config).unwrap();
    let tok = &data.tokenizer;
    let pairs: Vec<&EncodedPair> = data.train[..32].iter().collect();
    let mut seqs: Vec<&Encoded> = pairs.iter().map(|p| &p.chosen).collect();
    seqs.extend(pairs.iter().map(|p| &p.rejected));
    let b = batch(&seqs, tok.pad());
    let tokens = (b.rows * b.len) as u64;
    eprintln!("batch: {} rows × {} tokens", b.rows, b.len);
    let name = std::env::var("ADAPREF_LM_DEVICE").unwrap_or_else(|_| "flex".into());
    let plain = adapref::lang::device(&name).unwrap();
    let device = plain.clone().autodiff();
    eprintln!("device: {name}, tokenizer: {kind} ({} ids)", tok.vocab_size());
    let reference = LmConfig::default().init_seeded(0, tok.vocab_size(), &device);
    let frozen = reference.valid();
    let lp = host_logprobs(&frozen, &seqs, tok.pad(), 64, &plain);
    let (rc, rr) = lp.split_at(32);
    let micro = [MicroBatch { pairs: pairs.clone(), ref_c: rc.to_vec(), ref_r: rr.to_vec() }];

    let mut group = c.benchmark_group(format!("lm_step_{name}_{kind}"));
    group.throughput(Throughput::Elements(tokens));
    group.sample_size(20);
    for method in [DpoMethod::Dpo, DpoMethod::AdaDpo] {
        let loss = DpoConfig::default().with_method(method).build().unwrap();
        let mut policy = Some(reference.clone());
        let mut optim = AdamConfig::new().init();
        group.bench_function(format!("preference_step/{method:?}"), |bench| {
            bench.iter(|| {
                let (next, step, _) = preference_step(
                    policy.take().unwrap(),
                    &mut optim,
                    &loss,
                    tok,
                    &micro,
                    1e-4,
                    None,
                    &device,
                );
                policy = Some(next);
                step.loss
            })
        });
    }
    let mut model = Some(reference.clone());
    let mut optim = AdamConfig::new().init();
    group.bench_function("sft_step_64_rows", |bench| {
        bench.iter(|| {
            let m = model.take().unwrap();
            let loss = m.sequence_logprob(&b, &device).sum().neg();
            let grads = GradientsParams::from_grads(loss.backward(), &m);
            model = Some(optim.step(1e-3, m, grads));
        })
    });
    group.bench_function("frozen_forward_logprobs", |bench| {
        bench.iter(|| host_logprobs(&frozen, &seqs, tok.pad(), 64, &plain))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
