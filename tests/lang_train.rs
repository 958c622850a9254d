//! The language study end to end on a CI-sized model: every loss trains from the SFT reference,
//! starts from the closed forms at policy = reference (DPO ln 2, Ada-DPO τ = τ0), logs TRL's
//! metrics consistently, evaluates on a validation and a test split, accumulates gradients as
//! one larger batch would, and a run interrupted after a checkpoint resumes to the very same
//! numbers.

use std::panic::{AssertUnwindSafe, catch_unwind};

use adapref::dpo::DpoMethod;
use adapref::experiments::{METHODS, tiny};
use adapref::lang::TokenizerKind;
use adapref::lang::{LangResult, Progress, device, run, write_run};
use adapref::lang::{Optimizer, PrefConfig, Schedule};
use burn::prelude::Device;

fn dev() -> Device {
    Device::flex().autodiff()
}

fn numbers(r: &LangResult) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    (
        r.steps.iter().map(|s| s.loss).collect(),
        r.evals.iter().map(|e| e.accuracy).collect(),
        r.pairs.iter().map(|p| p.margin).collect(),
        r.pairs.iter().map(|p| p.tau).collect(),
    )
}

#[test]
fn every_loss_trains_end_to_end_from_the_reference() {
    for method in METHODS.into_iter().chain([DpoMethod::Robust]) {
        let mut c = tiny(method, 0);
        if method == DpoMethod::Robust {
            c.loss.label_smoothing = 0.1;
        }
        let r = run(&c, None, &dev(), |_| {}).unwrap_or_else(|e| panic!("{method:?}: {e}"));
        // 300 pairs, 10% validation, 10% test, batches of 8: 30 steps; validation at 0, 10,
        // 20, then both splits at the end.
        assert_eq!(r.steps.len(), 30, "{method:?}");
        let at: Vec<(usize, &str)> = r.evals.iter().map(|e| (e.step, e.split.as_str())).collect();
        assert_eq!(at, vec![(0, "val"), (10, "val"), (20, "val"), (30, "val"), (30, "test")]);
        assert_eq!(r.pairs.len(), 300);
        for (split, n) in [("train", 240), ("val", 30), ("test", 30)] {
            assert_eq!(r.pairs.iter().filter(|p| p.split == split).count(), n, "{split}");
        }
        // At step 0 the policy is the reference: every held-out margin is exactly 0.
        let e0 = &r.evals[0];
        assert_eq!((e0.margin, e0.accuracy), (0.0, 0.0), "{method:?}");
        assert!(e0.win_rate.is_nan(), "intermediate evaluations do not sample");
        // 16 judged prompts, 4 samples each (`eval.samples_per_prompt`).
        let judged = c.eval.win_prompts * c.eval.samples_per_prompt;
        assert_eq!(judged, 64);
        for last in &r.evals[3..] {
            assert_eq!(last.wins + last.ties + last.losses, judged);
            // The win rate is its definition: wins and half the ties over the comparisons.
            assert_eq!(
                last.win_rate,
                (last.wins as f64 + 0.5 * last.ties as f64) / judged as f64,
                "{method:?}"
            );
            assert!(last.kl.is_finite() && (0.0..=1.0).contains(&last.valid_words), "{last:?}");
            assert!((0.0..=1.0).contains(&last.bayes_accuracy) && (0.0..=1.0).contains(&last.gold_accuracy));
        }
        assert_eq!(r.samples.len(), 2 * judged, "16 judged prompts × 4 samples per held-out split");
        // TRL's metrics are consistent: margins = chosen − rejected, the fit term is the loss
        // for the non-adaptive losses and the loss without (ρ0 − ln 2) τ0 at d = 0 for Ada-DPO.
        for s in &r.steps {
            assert!((s.rewards_margins - (s.rewards_chosen - s.rewards_rejected)).abs() < 1e-9);
            assert!(s.logps_chosen < 0.0 && s.logps_rejected < 0.0 && s.grad_norm > 0.0);
            assert!(s.logits_chosen.is_finite() && s.logits_rejected.is_finite());
            assert_eq!(s.lr, c.train.lr);
            if !matches!(method, DpoMethod::AdaDpo | DpoMethod::AdaDpoQuad) {
                assert!((s.loss - s.loss_fit).abs() < 1e-6, "{method:?}: {} vs {}", s.loss, s.loss_fit);
            }
        }
        let first = r.steps[0].loss;
        if method == DpoMethod::AdaDpo {
            let reg = (c.loss.adaptive.rho0 - std::f64::consts::LN_2) * c.loss.adaptive.tau0;
            assert!((first - r.steps[0].loss_fit - reg).abs() < 1e-5, "{first} {}", r.steps[0].loss_fit);
        }
        match method {
            DpoMethod::Dpo => assert!((first - std::f64::consts::LN_2).abs() < 1e-5, "{first}"),
            DpoMethod::Ipo => assert!((first - 25.0).abs() < 1e-3, "(0 − 1/(2β))² = 25: {first}"),
            DpoMethod::Slic => assert!((first - 1.0).abs() < 1e-6, "{first}"),
            DpoMethod::AdaDpo | DpoMethod::AdaDpoQuad => {
                assert!((r.steps[0].tau_mean - 0.1).abs() < 1e-6, "τ = τ0 at d = 0: {}", r.steps[0].tau_mean)
            }
            // Robust DPO's ((1-ε)·ℓ(d) − ε·ℓ(−d))/(1−2ε) is ln 2 at d = 0 for any ε.
            DpoMethod::Robust => assert!((first - std::f64::consts::LN_2).abs() < 1e-5, "{first}"),
        }
        // The policy moved away from the reference in the direction of the labels: the
        // training pairs' implicit reward margins (chosen minus rejected) are positive on average.
        let train_margins: Vec<f64> =
            r.pairs.iter().filter(|p| p.split == "train").map(|p| p.margin).collect();
        let mean_margin = train_margins.iter().sum::<f64>() / train_margins.len() as f64;
        assert!(mean_margin > 0.0, "{method:?}: mean training margin {mean_margin}");
        let late: Vec<f64> = r.steps[24..].iter().map(|s| s.rewards_accuracies).collect();
        assert!(late.iter().sum::<f64>() / late.len() as f64 > 0.5, "{method:?}: {late:?}");
        let taus: Vec<f64> = r.pairs.iter().filter(|p| p.split == "train").map(|p| p.tau).collect();
        assert!(taus.iter().all(|t| t.is_finite()), "every training pair got a τ");
        if method == DpoMethod::AdaDpo {
            assert!(taus.iter().all(|&t| (0.1 - 1e-9..=5.0 + 1e-9).contains(&t)), "τ in [τ0, τmax]");
        }
    }
}

#[test]
fn an_interrupted_run_resumes_to_the_same_numbers() {
    let c = tiny(DpoMethod::AdaDpo, 3);
    let whole = run(&c, None, &dev(), |_| {}).unwrap();
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("ada-dpo-s3");
    // Stop at step 25: the checkpoint of step 20 is on disk.
    let stopped = catch_unwind(AssertUnwindSafe(|| {
        run(&c, Some(&dir), &dev(), |p| {
            if let Progress::Pref { step, .. } = p
                && step.step == 25
            {
                panic!("interrupted");
            }
        })
    }));
    assert!(stopped.is_err());
    assert!(dir.join("checkpoint/state.json").exists());
    let sft_dirs: Vec<_> = std::fs::read_dir(root.path())
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.starts_with("sft-"))
        .collect();
    assert_eq!(sft_dirs.len(), 1, "the SFT reference is cached beside the run: {sft_dirs:?}");
    let mut seen = vec![];
    let resumed = run(&c, Some(&dir), &dev(), |p| {
        if let Progress::Pref { step, .. } = p {
            seen.push(step.step);
        }
    })
    .unwrap();
    assert_eq!(seen.first(), Some(&21), "resumed after the checkpoint, not from scratch");
    assert!(resumed.sft.is_empty(), "the cached reference was loaded, not retrained");
    assert_eq!(numbers(&resumed), numbers(&whole));
    let files = write_run(&dir, &c, &resumed).unwrap();
    assert!(files.iter().all(|f| f.exists()));
    assert!(!dir.join("checkpoint").exists(), "a finished run drops its checkpoint");
}

/// Two micro-batches of 4 with their gradients summed (each loss halved) make the step one
/// batch of 8 makes: the same pairs in the same order, the same losses and the same policy.
#[test]
fn gradient_accumulation_equals_the_larger_batch() {
    let whole = tiny(DpoMethod::Dpo, 2);
    let mut split = whole.clone();
    split.train.batch_size = 4;
    split.train.grad_accumulation = 2;
    let (a, b) = (run(&whole, None, &dev(), |_| {}).unwrap(), run(&split, None, &dev(), |_| {}).unwrap());
    assert_eq!(a.steps.len(), b.steps.len());
    for (x, y) in a.steps.iter().zip(&b.steps) {
        assert!((x.loss - y.loss).abs() < 1e-4, "step {}: {} vs {}", x.step, x.loss, y.loss);
        assert!((x.grad_norm - y.grad_norm).abs() < 1e-3 * x.grad_norm.max(1.0), "step {}", x.step);
    }
    for (x, y) in a.pairs.iter().zip(&b.pairs) {
        assert!((x.margin - y.margin).abs() < 1e-3, "{} vs {}", x.margin, y.margin);
    }
    // As Hugging Face's Trainer, a step never spans two epochs: 30 micro-batches an epoch in
    // steps of 7 are 5 steps (the last takes 2), so 2 epochs are 10 steps, epoch 1 from step 6.
    let mut c = tiny(DpoMethod::Dpo, 2);
    c.train.epochs = 2;
    c.train.grad_accumulation = 7;
    let r = run(&c, None, &dev(), |_| {}).unwrap();
    assert_eq!(r.steps.len(), 10);
    assert_eq!(r.steps.iter().map(|s| s.epoch).collect::<Vec<_>>(), [0, 0, 0, 0, 0, 1, 1, 1, 1, 1]);
}

/// The authors' setting: RMSprop with a warm-up whose first step has rate 0 (Hugging Face's
/// rule), a linear decay after it, and the global gradient norm clipped.
#[test]
fn the_authors_optimiser_warms_up_decays_and_clips() {
    let mut c = tiny(DpoMethod::AdaDpo, 1);
    c.train = PrefConfig {
        warmup_steps: 5,
        schedule: Schedule::Linear,
        max_grad_norm: Some(1e-3),
        lr: 1e-3,
        epochs: 1,
        batch_size: 8,
        ..PrefConfig::authors()
    };
    assert_eq!(c.train.optimizer, Optimizer::RmsProp);
    let r = run(&c, None, &dev(), |_| {}).unwrap();
    let lrs: Vec<f64> = r.steps.iter().map(|s| s.lr).collect();
    for (got, want) in lrs.iter().zip([0.0, 2e-4, 4e-4, 6e-4, 8e-4, 1e-3]) {
        assert!((got - want).abs() < 1e-15, "{lrs:?}");
    }
    assert!((lrs[29] - 1e-3 * (1.0 - 24.0 / 25.0)).abs() < 1e-12, "{}", lrs[29]);
    // The norm is logged before clipping (the clipping itself is `lang::optim`'s unit test).
    assert!(r.steps.iter().all(|s| s.grad_norm > 1e-3), "every step was above the clipping norm");
    // Step 1 has rate 0, so step 2 still sees the reference (margins 0 up to batching round-off);
    // the policy moves after it.
    let m: Vec<f64> = r.steps.iter().map(|s| s.rewards_margins.abs()).collect();
    assert!(m[0] < 1e-5 && m[1] < 1e-5, "{:?}", &m[..3]);
    assert!(m[2..].iter().any(|&x| x > 1e-3), "{m:?}");
}

#[test]
fn bad_settings_are_named_and_pairs_too_long_are_truncated_and_counted() {
    let mut c = tiny(DpoMethod::Dpo, 0);
    c.test_fraction = 1.5;
    let e = run(&c, None, &dev(), |_| {}).unwrap_err();
    assert_eq!(e.to_string(), "test_fraction = 1.5: expected a share in (0, 1)");
    let mut c = tiny(DpoMethod::Dpo, 0);
    c.val_fraction = 0.5;
    c.test_fraction = 0.5;
    assert!(run(&c, None, &dev(), |_| {}).unwrap_err().to_string().contains("sum < 1"));
    let mut c = tiny(DpoMethod::Dpo, 0);
    c.loss.beta = -1.0;
    assert!(run(&c, None, &dev(), |_| {}).unwrap_err().to_string().contains("beta = -1"));
    let mut c = tiny(DpoMethod::Dpo, 0);
    c.data.max_prompt_length = 128;
    assert!(run(&c, None, &dev(), |_| {}).unwrap_err().to_string().contains("data.max_prompt_length = 128"));
    assert!(device("tpu").unwrap_err().to_string().contains("device = tpu"));

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("long.jsonl");
    let long = "x".repeat(200);
    let lines: String = (0..6)
        .map(|i| format!("{{\"prompt\":\"p{i}\",\"chosen\":\"{long}\",\"rejected\":\"y\"}}\n"))
        .chain((0..4).map(|i| format!("{{\"prompt\":\"q{i}\",\"chosen\":\"a\",\"rejected\":\"b\"}}\n")))
        .collect();
    std::fs::write(&path, lines).unwrap();
    let mut c = tiny(DpoMethod::Dpo, 0);
    c.data.path = Some(path);
    c.data.tokenizer = TokenizerKind::Bytes;
    let r = run(&c, None, &dev(), |_| {}).unwrap();
    assert_eq!(r.truncated, 6, "the six 200-byte responses were cut to fit, the rest left alone");
    assert!(r.evals.iter().all(|e| e.win_rate.is_nan()), "no gold reward judges a user's file");
}

#[test]
fn dpo_print_config_round_trips_through_config() {
    let dir = tempfile::tempdir().unwrap();
    let exe = env!("CARGO_BIN_EXE_adapref");
    let out = std::process::Command::new(exe)
        .args(["dpo", "--print-config", "--method", "ada-dpo-quad", "--rho0", "0.2"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let path = dir.path().join("c.toml");
    std::fs::write(&path, &out.stdout).unwrap();
    let again = std::process::Command::new(exe)
        .args(["dpo", "--print-config", "--config"])
        .arg(&path)
        .output()
        .unwrap();
    assert_eq!(String::from_utf8_lossy(&again.stdout), String::from_utf8_lossy(&out.stdout));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("method = \"ada-dpo-quad\"") && text.contains("rho0 = 0.2"), "{text}");
    let bad =
        std::process::Command::new(exe).args(["dpo", "--print-config", "--rho0", "0.9"]).output().unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("rho0"));
}

/// The numbers of a fixed language run, pinned: a refactor of the training loop (its held-out
/// preparation, its checkpoint, its evaluation) must leave every step, evaluation, margin, τ and
/// sample bit for bit where it was. The loop as one function (commit c9b1026) gave 0x9f0e6ae352810faa;
/// issue 34's judge (it labels the synthetic pairs, so the data changed) and its 4 samples per
/// prompt moved it to 0x3487c1e3a5fa262c.
///
/// The numbers are the same on the same machine, not across machines. On 25 December 2026 the
/// machine became an AMD EPYC with AVX-512 and, with no change to the language code since the
/// value above was pinned, the run gave 0xe305b14116bcef4f. The likely cause is that the vector
/// kernels under burn's `flex` backend (its `simd` feature: gemm, pulp, macerator) are chosen at
/// run time by the CPU's extensions, and wider vectors sum in another order. So the pin is kept
/// per kind of CPU, told apart by AVX-512F; a CPU of a third kind fails here with its value.
#[test]
fn a_fixed_run_lands_on_its_pinned_numbers() {
    let r = run(&tiny(DpoMethod::AdaDpo, 0), None, &dev(), |_| {}).unwrap();
    let numbers = serde_json::to_string(&(
        r.steps
            .iter()
            .map(|s| [s.loss, s.rewards_margins, s.grad_norm, s.tau_mean].map(f64::to_bits))
            .collect::<Vec<_>>(),
        r.evals
            .iter()
            .map(|e| [e.accuracy, e.margin, e.win_rate, e.kl].map(f64::to_bits))
            .collect::<Vec<_>>(),
        r.pairs.iter().map(|p| [p.margin, p.tau].map(f64::to_bits)).collect::<Vec<_>>(),
        r.samples.iter().map(|s| (s.policy.text.clone(), s.sft.text.clone())).collect::<Vec<_>>(),
    ))
    .unwrap();
    let fingerprint = adapref::lang::fnv1a(numbers.as_bytes());
    let pinned = if has_avx512f() { 0xe305_b141_16bc_ef4f } else { 0x3487_c1e3_a5fa_262c };
    assert_eq!(fingerprint, pinned, "fingerprint {fingerprint:#018x} (AVX-512F: {})", has_avx512f());
}

/// Whether this CPU has AVX-512F, which selects the vector kernels the language run's sums go
/// through (see [`a_fixed_run_lands_on_its_pinned_numbers`]).
fn has_avx512f() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
