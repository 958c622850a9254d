//! The language study end to end on a CI-sized model: every loss trains from the SFT reference,
//! starts from the closed forms at policy = reference (DPO ln 2, Ada-DPO τ = τ0), and a run
//! interrupted after a checkpoint resumes to the very same numbers.

use std::panic::{AssertUnwindSafe, catch_unwind};

use adapref::dpo::DpoMethod;
use adapref::experiments::{METHODS, tiny};
use adapref::lang::train::{LangError, LangResult, Progress, device, run, write_run};
use burn::prelude::Device;

fn dev() -> Device {
    Device::flex().autodiff()
}

fn numbers(r: &LangResult) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    (
        r.steps.iter().map(|s| s.loss).collect(),
        r.evals.iter().map(|e| e.test_accuracy).collect(),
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
        // 300 pairs, 10% held out, batches of 8: 34 steps; evaluations at 0, 10, 20, 30, end.
        assert_eq!(r.steps.len(), 34, "{method:?}");
        assert_eq!(r.evals.iter().map(|e| e.step).collect::<Vec<_>>(), vec![0, 10, 20, 30, 34]);
        assert_eq!(r.pairs.len(), 300);
        assert_eq!(r.pairs.iter().filter(|p| p.test).count(), 30);
        // At step 0 the policy is the reference: every held-out margin is exactly 0, and the
        // win rate against itself (same sampling seed) is all ties.
        let e0 = &r.evals[0];
        assert_eq!((e0.test_margin, e0.test_accuracy), (0.0, 0.0), "{method:?}");
        assert_eq!((e0.wins, e0.ties, e0.losses), (0, 16, 0), "{method:?}");
        let last = r.evals.last().unwrap();
        assert_eq!(last.wins + last.ties + last.losses, 16);
        // The win rate is its definition: wins and half the ties over the judged prompts.
        assert_eq!(last.win_rate, (last.wins as f64 + 0.5 * last.ties as f64) / 16.0, "{method:?}");
        let first = r.steps[0].loss;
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
        let train_margins: Vec<f64> = r.pairs.iter().filter(|p| !p.test).map(|p| p.margin).collect();
        let mean_margin = train_margins.iter().sum::<f64>() / train_margins.len() as f64;
        assert!(mean_margin > 0.0, "{method:?}: mean training margin {mean_margin}");
        let late: Vec<f64> = r.steps[24..].iter().map(|s| s.rewards_accuracies).collect();
        assert!(late.iter().sum::<f64>() / late.len() as f64 > 0.5, "{method:?}: {late:?}");
        let taus: Vec<f64> = r.pairs.iter().filter(|p| !p.test).map(|p| p.tau).collect();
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

#[test]
fn bad_settings_and_pairs_too_long_are_named() {
    let mut c = tiny(DpoMethod::Dpo, 0);
    c.test_fraction = 1.5;
    let e = run(&c, None, &dev(), |_| {}).unwrap_err();
    assert_eq!(e.to_string(), "test_fraction = 1.5: expected a share in (0, 1)");
    let mut c = tiny(DpoMethod::Dpo, 0);
    c.loss.beta = -1.0;
    assert!(run(&c, None, &dev(), |_| {}).unwrap_err().to_string().contains("beta = -1"));
    assert!(device("tpu").unwrap_err().to_string().contains("device = tpu"));

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("long.jsonl");
    let long = "x".repeat(200);
    std::fs::write(
        &path,
        format!("{{\"prompt\":\"p\",\"chosen\":\"{long}\",\"rejected\":\"y\"}}\n").repeat(3),
    )
    .unwrap();
    let mut c = tiny(DpoMethod::Dpo, 0);
    c.data.path = Some(path);
    match run(&c, None, &dev(), |_| {}) {
        Err(e @ LangError::TooLong { .. }) => assert!(e.to_string().contains("(chosen)"), "{e}"),
        other => panic!("expected TooLong, got {:?}", other.map(|_| ())),
    }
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
