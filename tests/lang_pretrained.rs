//! A pretrained GPT-2-layout folder (`config.json`, `model.safetensors`, `tokenizer.json`) loads
//! with every weight in its place — the logits equal a GPT-2 forward pass written out here in
//! f64 from the same arrays — bad files are named, and the study runs on it end to end.

use std::collections::HashMap;
use std::path::Path;

use adapref::dpo::DpoMethod;
use adapref::experiments::tiny;
use adapref::lang::load_gpt2;
use adapref::lang::run;
use adapref::lang::tokens;
use adapref::lang::{FILLER, TOPICS};
use adapref::lang::{Tokenizer, TokenizerKind};
use burn::prelude::*;
use safetensors::tensor::{Dtype, TensorView};

const D: usize = 8;
const HEADS: usize = 2;
const LAYERS: usize = 2;
const POSITIONS: usize = 128;

/// The tokenizer's words: the synthetic task's, so the study can run on it.
fn vocab() -> Vec<String> {
    let mut v: Vec<String> =
        vec!["[UNK]".into(), "<|endoftext|>".into(), "summarize".into(), ":".into(), ".".into()];
    v.extend(TOPICS.iter().chain(&FILLER).map(|w| w.to_string()));
    v
}

/// Deterministic weights in (−0.5, 0.5) (and 1 ± that for the LayerNorm scales).
fn weights(seed: u64, n: usize, around: f32) -> Vec<f32> {
    let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            around + ((x >> 11) as f64 / (1u64 << 53) as f64 - 0.5) as f32
        })
        .collect()
}

/// Every tensor of the folder, by name, with its shape.
fn tensors(v: usize) -> Vec<(String, Vec<usize>, Vec<f32>)> {
    let mut t = vec![];
    let mut k = 0;
    let mut add = |name: String, shape: Vec<usize>, around: f32| {
        k += 1;
        let n = shape.iter().product();
        t.push((name, shape, weights(k, n, around)));
    };
    add("wte.weight".into(), vec![v, D], 0.0);
    add("wpe.weight".into(), vec![POSITIONS, D], 0.0);
    for i in 0..LAYERS {
        let h = format!("h.{i}");
        add(format!("{h}.ln_1.weight"), vec![D], 1.0);
        add(format!("{h}.ln_1.bias"), vec![D], 0.0);
        add(format!("{h}.attn.c_attn.weight"), vec![D, 3 * D], 0.0);
        add(format!("{h}.attn.c_attn.bias"), vec![3 * D], 0.0);
        add(format!("{h}.attn.c_proj.weight"), vec![D, D], 0.0);
        add(format!("{h}.attn.c_proj.bias"), vec![D], 0.0);
        add(format!("{h}.ln_2.weight"), vec![D], 1.0);
        add(format!("{h}.ln_2.bias"), vec![D], 0.0);
        add(format!("{h}.mlp.c_fc.weight"), vec![D, 4 * D], 0.0);
        add(format!("{h}.mlp.c_fc.bias"), vec![4 * D], 0.0);
        add(format!("{h}.mlp.c_proj.weight"), vec![4 * D, D], 0.0);
        add(format!("{h}.mlp.c_proj.bias"), vec![D], 0.0);
        add(format!("{h}.attn.bias"), vec![1, 1, POSITIONS, POSITIONS], 0.0); // a buffer, ignored
    }
    add("ln_f.weight".into(), vec![D], 1.0);
    add("ln_f.bias".into(), vec![D], 0.0);
    t
}

/// Writes the folder: `prefix` names the tensors as a `GPT2LMHeadModel` state dict would.
fn write_folder(dir: &Path, prefix: &str, skip: Option<&str>) -> Vec<(String, Vec<usize>, Vec<f32>)> {
    let words = vocab();
    let map: HashMap<String, u32> = words.iter().enumerate().map(|(i, w)| (w.clone(), i as u32)).collect();
    let model = tokenizers::models::wordlevel::WordLevel::builder()
        .vocab(map.into_iter().collect())
        .unk_token("[UNK]".into())
        .build()
        .unwrap();
    let mut tok = tokenizers::Tokenizer::new(model);
    tok.with_pre_tokenizer(Some(tokenizers::pre_tokenizers::whitespace::Whitespace));
    tok.save(dir.join("tokenizer.json"), false).unwrap();
    let config = serde_json::json!({
        "vocab_size": words.len(), "n_positions": POSITIONS, "n_embd": D, "n_layer": LAYERS, "n_head": HEADS,
        "layer_norm_epsilon": 1e-5, "bos_token_id": 1, "eos_token_id": 1, "activation_function": "gelu_new"
    });
    std::fs::write(dir.join("config.json"), config.to_string()).unwrap();
    let t = tensors(words.len());
    let bytes: Vec<(String, Vec<usize>, Vec<u8>)> = t
        .iter()
        .filter(|(n, ..)| Some(n.as_str()) != skip)
        .map(|(n, s, v)| {
            (format!("{prefix}{n}"), s.clone(), v.iter().flat_map(|x| x.to_le_bytes()).collect())
        })
        .collect();
    let views: Vec<(String, TensorView)> = bytes
        .iter()
        .map(|(n, s, b)| (n.clone(), TensorView::new(Dtype::F32, s.clone(), b).unwrap()))
        .collect();
    std::fs::write(dir.join("model.safetensors"), safetensors::serialize(views, None).unwrap()).unwrap();
    t
}

/// GPT-2's forward pass in f64 on the host, from the named arrays: the reference.
fn reference_logits(t: &[(String, Vec<usize>, Vec<f32>)], ids: &[usize]) -> Vec<Vec<f64>> {
    let w = |name: &str| -> Vec<f64> {
        t.iter().find(|(n, ..)| n == name).unwrap().2.iter().map(|&x| f64::from(x)).collect()
    };
    let norm = |x: &[f64], name: &str| -> Vec<f64> {
        let (g, b) = (w(&format!("{name}.weight")), w(&format!("{name}.bias")));
        let m = x.iter().sum::<f64>() / D as f64;
        let var = x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / D as f64;
        (0..D).map(|i| (x[i] - m) / (var + 1e-5).sqrt() * g[i] + b[i]).collect()
    };
    let linear = |x: &[f64], name: &str, out: usize| -> Vec<f64> {
        let (wt, b) = (w(&format!("{name}.weight")), w(&format!("{name}.bias")));
        (0..out)
            .map(|o| b[o] + x.iter().enumerate().map(|(i, xi)| xi * wt[i * out + o]).sum::<f64>())
            .collect()
    };
    let (wte, wpe) = (w("wte.weight"), w("wpe.weight"));
    let n = ids.len();
    let mut x: Vec<Vec<f64>> =
        (0..n).map(|p| (0..D).map(|i| wte[ids[p] * D + i] + wpe[p * D + i]).collect()).collect();
    let dh = D / HEADS;
    for l in 0..LAYERS {
        let h = format!("h.{l}");
        let qkv: Vec<Vec<f64>> = x
            .iter()
            .map(|r| linear(&norm(r, &format!("{h}.ln_1")), &format!("{h}.attn.c_attn"), 3 * D))
            .collect();
        let mut y = vec![vec![0.0; D]; n];
        for head in 0..HEADS {
            for p in 0..n {
                let q = &qkv[p][head * dh..(head + 1) * dh];
                let s: Vec<f64> = (0..=p)
                    .map(|j| {
                        q.iter()
                            .zip(&qkv[j][D + head * dh..D + (head + 1) * dh])
                            .map(|(a, b)| a * b)
                            .sum::<f64>()
                            / (dh as f64).sqrt()
                    })
                    .collect();
                let mx = s.iter().copied().fold(f64::MIN, f64::max);
                let z: f64 = s.iter().map(|v| (v - mx).exp()).sum();
                for (j, sj) in s.iter().enumerate() {
                    let a = (sj - mx).exp() / z;
                    for i in 0..dh {
                        y[p][head * dh + i] += a * qkv[j][2 * D + head * dh + i];
                    }
                }
            }
        }
        for p in 0..n {
            let a = linear(&y[p], &format!("{h}.attn.c_proj"), D);
            for i in 0..D {
                x[p][i] += a[i];
            }
            let f = linear(&norm(&x[p], &format!("{h}.ln_2")), &format!("{h}.mlp.c_fc"), 4 * D);
            let g: Vec<f64> = f
                .iter()
                .map(|&v| {
                    0.5 * v
                        * (1.0 + ((2.0 / std::f64::consts::PI).sqrt() * (v + 0.044715 * v.powi(3))).tanh())
                })
                .collect();
            let m = linear(&g, &format!("{h}.mlp.c_proj"), D);
            for i in 0..D {
                x[p][i] += m[i];
            }
        }
    }
    let v = wte.len() / D;
    x.iter()
        .map(|r| {
            let z = norm(r, "ln_f");
            (0..v).map(|k| (0..D).map(|i| z[i] * wte[k * D + i]).sum()).collect()
        })
        .collect()
}

#[test]
fn gpt2_weights_land_where_the_gpt2_forward_pass_reads_them() {
    for prefix in ["", "transformer."] {
        let dir = tempfile::tempdir().unwrap();
        let t = write_folder(dir.path(), prefix, None);
        let device = Device::flex();
        let (config, model) = load_gpt2(dir.path(), &device).unwrap();
        assert_eq!(
            (config.n_embd, config.n_layer, model.vocab_size(), model.n_positions()),
            (D, LAYERS, vocab().len(), POSITIONS)
        );
        let ids = [2usize, 3, 7, 9, 4, 1];
        let got: Vec<f64> = model
            .forward(tokens(&ids.map(|i| i as u32), 1, ids.len(), &device))
            .into_data()
            .convert::<f64>()
            .try_to_vec::<f64>()
            .unwrap();
        let want = reference_logits(&t, &ids);
        let v = vocab().len();
        for (p, row) in want.iter().enumerate() {
            for (k, w) in row.iter().enumerate() {
                let g = got[p * v + k];
                assert!(
                    (g - w).abs() < 1e-4 * w.abs().max(1.0),
                    "{prefix}: position {p}, token {k}: {g} vs {w}"
                );
            }
        }
    }
}

#[test]
fn a_missing_tensor_or_a_wrong_shape_is_named() {
    let dir = tempfile::tempdir().unwrap();
    write_folder(dir.path(), "", Some("h.1.mlp.c_fc.bias"));
    let e = load_gpt2(dir.path(), &Device::flex()).unwrap_err().to_string();
    assert!(e.contains("model.safetensors") && e.contains("'h.1.mlp.c_fc.bias'"), "{e}");
    let mut cfg: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("config.json")).unwrap()).unwrap();
    cfg["n_embd"] = 16.into();
    std::fs::write(dir.path().join("config.json"), cfg.to_string()).unwrap();
    let e = load_gpt2(dir.path(), &Device::flex()).unwrap_err().to_string();
    assert!(e.contains("'h.0.ln_1.weight' has shape [8], expected [16]"), "{e}");
}

#[test]
fn the_tokenizer_json_round_trips_the_task_and_ends_at_its_eos() {
    let dir = tempfile::tempdir().unwrap();
    write_folder(dir.path(), "", None);
    let tok = Tokenizer::pretrained(dir.path()).unwrap();
    assert_eq!(
        (tok.kind(), tok.vocab_size(), tok.eos(), tok.pad()),
        (TokenizerKind::Pretrained, vocab().len(), 1, 1)
    );
    let ids = tok.encode("summarize: apple river.");
    assert_eq!(ids, vec![2, 3, 5, 6, 4]);
    assert_eq!(tok.decode(&ids), "summarize : apple river .");
    assert_eq!(tok.encode("apple pear"), vec![5, 0], "unknown words are [UNK]");
    assert!(tok.is_special(1) && !tok.is_special(5));
}

#[test]
fn the_study_runs_on_a_pretrained_folder() {
    let dir = tempfile::tempdir().unwrap();
    write_folder(dir.path(), "", None);
    let mut c = tiny(DpoMethod::Dpo, 0);
    c.model.pretrained = Some(dir.path().to_path_buf());
    c.data.tokenizer = TokenizerKind::Pretrained;
    c.sft.steps = 5;
    let r = run(&c, None, &Device::flex().autodiff(), |_| {}).unwrap();
    assert!((r.steps[0].loss - std::f64::consts::LN_2).abs() < 1e-5, "{}", r.steps[0].loss);
    let last = r.evals.last().unwrap();
    assert!(last.accuracy.is_finite() && last.kl.is_finite(), "{last:?}");
    // The samples are the tokenizer's words, so the judge reads them (valid words counted).
    assert!(last.valid_words.is_finite());
    // A vocabulary that does not match is named.
    let mut bad = c.clone();
    bad.data.tokenizer = TokenizerKind::Words;
    let e = run(&bad, None, &Device::flex().autodiff(), |_| {}).unwrap_err().to_string();
    assert!(e.contains("vocab_size = 35"), "{e}");
}
