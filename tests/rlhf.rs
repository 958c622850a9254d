//! The RLHF reward model: its gradient through the adaptive loss is `-σ(-d/τ)·∇d` (τ held
//! fixed), it learns the teacher's preferences, and it plugs into PPO end to end.

use adapref::envs::EnvName;
use adapref::loss::math::sigmoid;
use adapref::ppo::{PpoConfig, RecordedTrueReward, Rollout, train};
use adapref::rlhf::TeacherConfig;
use adapref::rlhf::teacher::label_pairs;
use adapref::rlhf::{LearnedReward, Method, RewardModel, RewardModelConfig};
use adapref::rng::Rng;

fn model(method: Method, obs: usize, act: usize) -> RewardModel {
    RewardModel::new(RewardModelConfig::default().with_method(method), obs, act, &mut Rng::new(1)).unwrap()
}

#[test]
fn segment_gradient_is_minus_sigmoid_of_minus_d_over_tau_with_tau_fixed() {
    let mut rng = Rng::new(2);
    let sums: Vec<f64> = (0..8).map(|_| 3.0 * rng.normal()).collect();
    let truth: Vec<f64> = (0..8).map(|_| rng.normal()).collect();
    for method in [Method::Pref, Method::AdaPref, Method::AdaPrefQuad] {
        let m = model(method, 3, 1);
        let (_, dseg, tau) = m.pair_loss(&sums, &truth);
        // The formula, pair by pair.
        let pairs = label_pairs(&truth);
        let mut want = [0.0; 8];
        for (&(w, l), &t) in pairs.iter().zip(&tau) {
            let g = -sigmoid(-(sums[w] - sums[l]) / t) / pairs.len() as f64;
            want[w] += g;
            want[l] -= g;
        }
        for k in 0..8 {
            assert!((dseg[k] - want[k]).abs() < 1e-15, "{method:?} {k}");
            let h = 1e-6;
            let (mut up, mut down) = (sums.clone(), sums.clone());
            up[k] += h;
            down[k] -= h;
            let fd = (m.pair_loss_at(&up, &truth, &tau) - m.pair_loss_at(&down, &truth, &tau)) / (2.0 * h);
            assert!((fd - dseg[k]).abs() < 1e-8, "{method:?} {k}: fd {fd} vs {}", dseg[k]);
        }
        if method == Method::Pref {
            assert!(tau.iter().all(|&t| t == 1.0));
        }
    }
}

/// A rollout of a random policy, collected through PPO's own loop (one update, no learning).
fn random_rollout() -> Rollout {
    let mut cap = RecordedTrueReward::default();
    let config = PpoConfig {
        env: EnvName::HalfCheetah,
        total_timesteps: 2048,
        eval_every: 0,
        n_epochs: 1,
        ..PpoConfig::default()
    };
    train(&config, &mut cap, |_, _| {});
    cap.last.unwrap()
}

#[test]
fn reward_model_learns_the_teachers_preferences() {
    let ro = random_rollout();
    for method in [Method::Pref, Method::AdaPref] {
        let mut m = model(method, ro.obs_dim, ro.act_dim);
        let mut rng = Rng::new(5);
        let first = m.train_stage(&ro, &mut rng);
        let mut last = first.clone();
        for _ in 0..4 {
            last = m.train_stage(&ro, &mut rng);
        }
        println!(
            "{method:?}: accuracy {:.3} → {:.3}, ece {:.3}, τ mean {:.3}",
            first.test_accuracy, last.test_accuracy, last.test_ece, last.tau_mean
        );
        assert!(
            last.test_accuracy > 0.7 && last.test_accuracy > first.test_accuracy + 0.03,
            "{method:?}: {first:?} → {last:?}"
        );
        assert!(last.test_pairs > 10_000);
        // Better than chance and better calibrated than a model that says 0.5 for everything
        // would be after learning nothing is not implied by accuracy alone: ECE stays small.
        assert!(last.test_ece < 0.25, "{method:?}: ECE {}", last.test_ece);
        if method == Method::AdaPref {
            // Training τ of the last epoch: within [τ0, τmax] = [0.1, 1], and the learned
            // differences are spread enough that both bounds are reached.
            assert!(last.tau_mean > 0.1 && last.tau_mean < 1.0, "{}", last.tau_mean);
            assert!(last.tau_at_min > 0.0 && last.tau_at_max > 0.0, "{last:?}");
        }
    }
}

#[test]
fn learned_reward_drives_ppo_end_to_end_for_each_method() {
    for method in [Method::Pref, Method::AdaPref, Method::AdaPrefQuad] {
        let config = PpoConfig {
            env: EnvName::Hopper,
            total_timesteps: 1024,
            n_steps: 512,
            n_epochs: 2,
            eval_every: 1024,
            eval_episodes: 2,
            ..PpoConfig::default()
        };
        let rm = RewardModelConfig { batch_size: 4, epochs: 1, ..RewardModelConfig::default() }
            .with_method(method);
        let mut source =
            LearnedReward::new(RewardModel::new(rm, 15, 3, &mut Rng::new(0)).unwrap(), Rng::new(1));
        source.record_stages = vec![1];
        let r = train(&config, &mut source, |_, _| {});
        assert_eq!(source.stages.len(), 2, "{method:?}: one reward-learning stage per rollout");
        assert_eq!(
            source.pairs.len(),
            source.stages[1].test_pairs,
            "the recorded stage keeps every test pair"
        );
        assert!(source.pairs.iter().all(|(s, p)| *s == 1 && p.true_diff >= 0.0));
        assert_eq!(r.evals.len(), 1);
        assert!(r.evals[0].mean_return.is_finite());
    }
}

#[test]
fn malformed_rlhf_config_names_the_offending_key() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[reward_model]\nmethod = \"ada-pref\"\nepoch = 3\n").unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_adapref"))
        .args(["rlhf", "--config", bad.to_str().unwrap(), "--out", dir.path().join("run").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("epoch") && err.contains("bad.toml"), "{err}");
    let config = adapref::rlhf::RlhfConfig::default();
    let text = toml::to_string(&config).unwrap();
    assert_eq!(toml::from_str::<adapref::rlhf::RlhfConfig>(&text).unwrap(), config);
}

/// A whole RLHF run of two 256-step rollouts on Hopper: seconds.
fn tiny_run_config() -> adapref::rlhf::RlhfConfig {
    adapref::rlhf::RlhfConfig {
        ppo: PpoConfig {
            env: EnvName::Hopper,
            total_timesteps: 512,
            n_steps: 256,
            n_epochs: 1,
            eval_every: 512,
            eval_episodes: 1,
            ..PpoConfig::default()
        },
        reward_model: RewardModelConfig { batch_size: 4, epochs: 1, ..RewardModelConfig::default() },
        ..adapref::rlhf::RlhfConfig::default()
    }
}

#[test]
fn rlhf_run_writes_stage_metrics_beside_ppos_frames() {
    use adapref::rlhf::{run, write_run};
    let config = tiny_run_config();
    let r = run(&config, |_, _| {}).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let files = write_run(dir.path(), &config, &r).unwrap();
    let (stages, prov) = adapref::store::read_parquet(&files[3]).unwrap();
    assert_eq!(stages.height(), 2);
    assert!(stages.column("rm/test_accuracy").is_ok() && stages.column("rm/tau_at_max").is_ok());
    assert_eq!(prov["config"]["reward_model"]["method"], "ada-pref");
    let (pairs, _) = adapref::store::read_parquet(&files[4]).unwrap();
    assert!(pairs.height() > 0, "the last stage's test pairs are stored");
    let policy: adapref::ppo::ActorCritic =
        serde_json::from_str(&std::fs::read_to_string(&files[5]).unwrap()).unwrap();
    assert_eq!(policy, r.ppo.policy, "policy.json is the final policy");
}

#[test]
fn the_pairs_frame_sets_each_solved_tau_beside_the_exact_one() {
    use adapref::rlhf::{run, write_run};
    let config = tiny_run_config();
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("seg1").join("run");
    let files = write_run(&dir, &config, &run(&config, |_, _| {}).unwrap()).unwrap();
    adapref::store::mark_done(&dir, &files).unwrap();
    let runs = adapref::analysis::rlhf_runs(root.path()).unwrap();
    let f = adapref::analysis::rlhf_pairs_frame(&runs).unwrap();
    let col = |c: &str| -> Vec<f64> {
        f.column(c)
            .unwrap()
            .cast(&polars::prelude::DataType::Float64)
            .unwrap()
            .f64()
            .unwrap()
            .into_no_null_iter()
            .collect()
    };
    let (d, tau, exact) = (col("learned_diff"), col("tau"), col("tau_exact"));
    assert!(!d.is_empty());
    // Ada-Pref's linear form: τ* = clip(|d| / c(ρ0), τ0, τmax), here τ0 0.1, τmax 1, ρ0 0.1.
    let c = adapref::loss::active_logit(0.1);
    for i in 0..d.len() {
        let want = (d[i].abs() / c).clamp(0.1, 1.0);
        assert!((exact[i] - want).abs() < 1e-6, "pair {i}: τ* {} vs {want}", exact[i]);
        assert!((0.1 - 1e-6..=1.0 + 1e-6).contains(&tau[i]), "pair {i}: τ {} outside the domain", tau[i]);
    }
    // The run's 3 projected Newton steps from τ = 1 land near τ* on average (the paper-scale
    // runs with these bounds: 0.001–0.009).
    let gap = d.iter().enumerate().map(|(i, _)| (tau[i] - exact[i]).abs()).sum::<f64>() / d.len() as f64;
    assert!(gap < 0.02, "mean |τ − τ*| = {gap}");
}

#[test]
fn strength_bins_are_equal_count_and_ordered() {
    use adapref::rlhf::{PairRecord, strength_bins};
    let pairs: Vec<PairRecord> = (0..10)
        .map(|i| PairRecord { true_diff: i as f32, learned_diff: 2.0 * i as f32, tau: 0.1 * i as f32 })
        .collect();
    let b = strength_bins(&pairs, 5);
    assert_eq!(b.len(), 5);
    assert!((b[0].0 - 0.5).abs() < 1e-9 && (b[4].0 - 8.5).abs() < 1e-9);
    assert!((b[2].1 - 0.45).abs() < 1e-6 && (b[2].2 - 9.0).abs() < 1e-9);
}

/// Killing an RLHF run after an update and resuming from its checkpoint gives the same run as
/// going straight through: PPO's state, the reward model, its optimiser and the teacher's RNG
/// all travel in the checkpoint.
#[test]
fn rlhf_resume_equals_an_uninterrupted_run() {
    use adapref::ppo::Checkpoint;
    use adapref::rlhf::{RlhfConfig, run, run_resumable};
    let config = RlhfConfig {
        ppo: PpoConfig {
            env: EnvName::HalfCheetah,
            total_timesteps: 1024,
            n_steps: 256,
            n_epochs: 2,
            eval_every: 512,
            eval_episodes: 2,
            ..PpoConfig::default()
        },
        reward_model: RewardModelConfig {
            epochs: 2,
            batch_size: 16,
            // A noisy teacher draws from the RNG that travels in the checkpoint.
            teacher: TeacherConfig { beta: Some(1.0), mistake: 0.1, ..TeacherConfig::default() },
            ..RewardModelConfig::default()
        },
        record_pairs_every: 2,
    };
    let straight = run(&config, |_, _| {}).unwrap();
    let half = RlhfConfig { ppo: PpoConfig { total_timesteps: 512, ..config.ppo.clone() }, ..config.clone() };
    let mut last: Option<Checkpoint> = None;
    run_resumable(&half, None, adapref::ppo::EvalMode::Inline, |c| last = Some(c.clone()), |_, _| {})
        .unwrap();
    let last_ckpt = last.unwrap();
    let ckpt: Checkpoint = serde_json::from_str(&serde_json::to_string(&last_ckpt).unwrap()).unwrap();
    let resumed =
        run_resumable(&config, Some(ckpt), adapref::ppo::EvalMode::Thread, |_| {}, |_, _| {}).unwrap();
    assert_eq!(resumed.ppo.policy, straight.ppo.policy);
    // As JSON: a stage's offset fit has NaN fields (HalfCheetah never terminates), and NaN ≠ NaN.
    let json = |r: &adapref::rlhf::RlhfResult| serde_json::to_string(&r.stages).unwrap();
    assert_eq!(json(&resumed), json(&straight));
    assert_eq!(resumed.pairs, straight.pairs, "the recorded stages' pairs follow the resumed budget");
    let stages: std::collections::BTreeSet<usize> = straight.pairs.iter().map(|(s, _)| *s).collect();
    assert_eq!(stages.into_iter().collect::<Vec<_>>(), vec![0, 2, 3], "every 2nd stage and the last");
    let evals = |r: &adapref::rlhf::RlhfResult| {
        r.ppo.evals.iter().map(|e| e.mean_return.to_bits()).collect::<Vec<_>>()
    };
    assert_eq!(evals(&resumed), evals(&straight));
    // The reward source checks its own state: a checkpoint of another reward model is refused
    // by the library, naming the checkpoint's settings.
    let mut other = config.clone();
    other.reward_model.lr *= 2.0;
    let ckpt: Checkpoint = serde_json::from_str(&serde_json::to_string(&last_ckpt).unwrap()).unwrap();
    let err = run_resumable(&other, Some(ckpt), adapref::ppo::EvalMode::Inline, |_| {}, |_, _| {})
        .err()
        .expect("another reward model's checkpoint is refused");
    assert!(err.to_string().contains("reward model was made with other settings"), "{err}");
}

#[test]
fn recorded_stages_are_every_kth_and_always_the_last() {
    use adapref::rlhf::RlhfConfig;
    let mut c = RlhfConfig::default();
    c.ppo.total_timesteps = 10 * c.ppo.n_steps - 1;
    assert_eq!(c.recorded_stages(), vec![9]);
    c.record_pairs_every = 4;
    assert_eq!(c.recorded_stages(), vec![0, 4, 8, 9]);
    c.record_pairs_every = 3;
    assert_eq!(c.recorded_stages(), vec![0, 3, 6, 9]);
}

/// A noisy teacher's labels differ from the truth at the configured rates, while test
/// accuracy is still measured against the true order.
#[test]
fn noisy_teacher_trains_on_noisy_labels_but_tests_on_the_truth() {
    let returns: Vec<f64> = (0..64).map(|i| (i as f64 * 0.37).sin()).collect();
    let truth = label_pairs(&returns);
    let noisy = TeacherConfig { mistake: 0.2, ..TeacherConfig::default() };
    let (labels, queries) = noisy.label(&returns, &mut Rng::new(4));
    assert_eq!(queries, truth.len());
    let flipped = labels.iter().zip(&truth).filter(|(l, t)| (l.winner, l.loser) != **t).count();
    let rate = flipped as f64 / queries as f64;
    assert!((rate - 0.2).abs() < 0.03, "mistake rate {rate}");

    // A stage trained by a teacher that flips 30% of its labels is still scored on the true
    // order: every recorded test pair is oriented by the true returns (true_diff ≥ 0), and the
    // test accuracy is exactly the share of those pairs the model orders the same way.
    let ro = random_rollout();
    let teacher = TeacherConfig { mistake: 0.3, ..TeacherConfig::default() };
    let config = RewardModelConfig { teacher, ..RewardModelConfig::default() };
    let mut m = RewardModel::new(config, ro.obs_dim, ro.act_dim, &mut Rng::new(1)).unwrap();
    let mut rng = Rng::new(6);
    let (stage, pairs) = m.train_stage_recording(&ro, &mut rng, true);
    assert_eq!(pairs.len(), stage.test_pairs);
    assert!(pairs.iter().all(|p| p.true_diff >= 0.0), "test pairs are ordered by the truth");
    let agree = pairs.iter().filter(|p| p.learned_diff >= 0.0).count() as f64 / pairs.len() as f64;
    assert!((stage.test_accuracy - agree).abs() < 1e-3, "{} vs {agree}", stage.test_accuracy);
}

/// Expected calibration error on a hand-worked case: two bins, |accuracy − confidence| of each
/// weighted by its share of the predictions.
#[test]
fn ece_is_the_count_weighted_gap_between_accuracy_and_confidence() {
    use adapref::rlhf::ece;
    // Bin [0, 0.5): p = 0.1, 0.2, one hit: |1 − 0.3| / 4. Bin [0.5, 1]: p = 0.9, 0.95, two
    // hits: |2 − 1.85| / 4.
    let e = ece(&[0.1, 0.2, 0.9, 0.95], &[false, true, true, true], 2);
    assert!((e - (0.7 + 0.15) / 4.0).abs() < 1e-12, "{e}");
    // Perfectly calibrated: 0.25 confidence, one hit in four.
    assert!(ece(&[0.25; 4], &[true, false, false, false], 10).abs() < 1e-12);
}

#[test]
fn malformed_teacher_setting_is_an_error_naming_the_key() {
    let rm = RewardModelConfig {
        teacher: TeacherConfig { gamma: 1.5, ..TeacherConfig::default() },
        ..RewardModelConfig::default()
    };
    let e = RewardModel::new(rm, 3, 1, &mut Rng::new(0)).unwrap_err().to_string();
    assert!(e.contains("teacher.gamma") && e.contains("1.5"), "{e}");
    let text = "[reward_model.teacher]\nbeta = 1.0\nmistakes = 0.1\n";
    let e = toml::from_str::<adapref::rlhf::RlhfConfig>(text).unwrap_err().to_string();
    assert!(e.contains("mistakes"), "{e}");
}

/// The same short episodes cut across their boundaries give a full stage: the rollout's
/// `⌊n / 25⌋` segments split in halves, every minibatch's pairs labelled and tested (the
/// segment-25 sets' cut, which lets Hopper's first rollouts train the model).
#[test]
fn a_rollout_cut_gives_short_episodes_segments_to_learn_from() {
    use adapref::rlhf::SegmentCut;
    let mut ro = random_rollout();
    let n = ro.dones.len();
    ro.dones = (0..n).map(|t| t % 5 == 4).collect();
    let rm = RewardModelConfig {
        segment_len: 25,
        segment_cut: SegmentCut::Rollout,
        batch_size: 4,
        ..RewardModelConfig::default()
    };
    let mut m = RewardModel::new(rm, ro.obs_dim, ro.act_dim, &mut Rng::new(0)).unwrap();
    let s = m.train_stage(&ro, &mut Rng::new(1));
    // 2048 steps: 81 segments, a test half of 40, ten minibatches of 4 with C(4, 2) pairs each.
    assert_eq!(n, 2048);
    assert_eq!(s.test_pairs, 60, "{s:?}");
    assert!(s.test_accuracy.is_finite() && s.train_loss.is_finite(), "{s:?}");
}

/// Every run made before `segment_cut` existed cut segments inside episodes: a config without
/// the key reads as that, so the committed runs keep their meaning and are never rerun.
#[test]
fn a_config_without_segment_cut_reads_as_the_episode_cut_of_earlier_runs() {
    use adapref::rlhf::{RlhfConfig, SegmentCut};
    let c: RlhfConfig = toml::from_str("[reward_model]\nsegment_len = 25\n").unwrap();
    assert_eq!(c.reward_model.segment_cut, SegmentCut::Episode);
    let mut across = c.clone();
    across.reward_model.segment_cut = SegmentCut::Rollout;
    let text = toml::to_string(&across).unwrap();
    assert!(text.contains("segment_cut = \"rollout\""), "{text}");
    assert_eq!(toml::from_str::<RlhfConfig>(&text).unwrap(), across, "round trip");
    let e =
        toml::from_str::<RlhfConfig>("[reward_model]\nsegment_cut = \"random\"\n").unwrap_err().to_string();
    assert!(e.contains("random"), "{e}");
}

/// A stage whose segments cannot fit inside any episode has no pairs: its metrics are NaN,
/// not a misleading 0% accuracy, and averages skip it.
#[test]
fn a_stage_without_pairs_reports_nan_not_zero() {
    let mut ro = random_rollout();
    let n = ro.dones.len();
    ro.dones = (0..n).map(|t| t % 5 == 4).collect();
    let rm = RewardModelConfig { segment_len: 25, ..RewardModelConfig::default() };
    let mut m = RewardModel::new(rm, ro.obs_dim, ro.act_dim, &mut Rng::new(0)).unwrap();
    let s = m.train_stage(&ro, &mut Rng::new(1));
    assert_eq!(s.test_pairs, 0);
    assert!(
        s.test_accuracy.is_nan() && s.test_ece.is_nan() && s.train_loss.is_nan() && s.tau_mean.is_nan(),
        "{s:?}"
    );
}
