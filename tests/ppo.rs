//! PPO's invariants: the Gaussian log-probability, SB3's initialisation, an exact ratio of 1 at
//! the start of every update, determinism, and an end-to-end smoke run writing a run directory.

use adapref::envs::EnvName;
use adapref::ppo::{
    ActorCritic, PpoConfig, TrueReward, gaussian_entropy, gaussian_log_prob, train, write_run,
};
use adapref::rng::Rng;
use adapref::store::read_parquet;

fn tiny(seed: u64) -> PpoConfig {
    PpoConfig {
        env: EnvName::Hopper,
        total_timesteps: 1024,
        seed,
        n_steps: 256,
        n_epochs: 3,
        eval_every: 512,
        eval_episodes: 2,
        ..PpoConfig::default()
    }
}

#[test]
fn gaussian_log_prob_matches_the_density_formula() {
    let (a, m, ls) = ([0.3f32, -1.2, 2.0], [0.1f32, -1.0, 0.5], [0.0f32, -0.5, 0.7]);
    let direct: f64 = (0..3)
        .map(|j| {
            let s = (ls[j] as f64).exp();
            let z = (a[j] - m[j]) as f64 / s;
            ((-0.5 * z * z).exp() / (s * (2.0 * std::f64::consts::PI).sqrt())).ln()
        })
        .sum();
    assert!((gaussian_log_prob(&a, &m, &ls) as f64 - direct).abs() < 1e-5);
    let h: f64 =
        ls.iter().map(|&l| l as f64 + 0.5 * (2.0 * std::f64::consts::PI * std::f64::consts::E).ln()).sum();
    assert!((gaussian_entropy(&ls) as f64 - h).abs() < 1e-5);
}

#[test]
fn policy_starts_as_sb3_initialises_it() {
    let p = ActorCritic::new(15, 3, 64, &mut Rng::new(0));
    assert_eq!(p.log_std, vec![0.0; 3]);
    // Action head gain 0.01: each of its rows has norm 0.01.
    let head = p.actor.layers.len() - 1;
    for o in 0..3 {
        let n: f32 = (0..64).map(|k| p.actor.weight(head, k, o).powi(2)).sum::<f32>().sqrt();
        assert!((n - 0.01).abs() < 1e-5, "row {o}: {n}");
    }
    let vhead = p.critic.layers.len() - 1;
    let n: f32 = (0..64).map(|k| p.critic.weight(vhead, k, 0).powi(2)).sum::<f32>().sqrt();
    assert!((n - 1.0).abs() < 1e-5);
}

#[test]
fn importance_ratio_is_exactly_one_at_the_first_minibatch() {
    let r = train(&tiny(1), &mut TrueReward, |_, _| {});
    for u in &r.updates {
        assert_eq!(u.first_minibatch_kl, 0.0, "update at {}", u.timesteps);
        assert!(u.approx_kl >= 0.0 && u.approx_kl.is_finite());
    }
}

#[test]
fn same_seed_gives_identical_metrics_and_weights() {
    let (a, b) = (train(&tiny(3), &mut TrueReward, |_, _| {}), train(&tiny(3), &mut TrueReward, |_, _| {}));
    let bits = |r: &adapref::ppo::TrainResult| {
        serde_json::to_string(&(
            &r.updates
                .iter()
                .map(|u| {
                    (
                        u.timesteps,
                        u.policy_loss.to_bits(),
                        u.value_loss.to_bits(),
                        u.episodic_return.to_bits(),
                    )
                })
                .collect::<Vec<_>>(),
            &r.evals.iter().map(|e| e.mean_return.to_bits()).collect::<Vec<_>>(),
        ))
        .unwrap()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.policy, b.policy);
    let c = train(&tiny(4), &mut TrueReward, |_, _| {});
    assert_ne!(a.policy, c.policy);
}

#[test]
fn smoke_run_writes_a_run_directory_with_config_and_frames() {
    let dir = tempfile::tempdir().unwrap();
    let config = tiny(5);
    let r = train(&config, &mut TrueReward, |_, _| {});
    assert_eq!(r.updates.len(), 4);
    assert_eq!(r.evals.len(), 2);
    let files = write_run(dir.path(), &config, &r).unwrap();
    let toml_text = std::fs::read_to_string(&files[0]).unwrap();
    let back: PpoConfig = toml::from_str(&toml_text).unwrap();
    assert_eq!(back, config);
    let (updates, prov) = read_parquet(&files[1]).unwrap();
    assert_eq!(updates.height(), 4);
    assert!(updates.column("losses/approx_kl").is_ok() && updates.column("charts/SPS").is_ok());
    assert_eq!(prov["config"]["n_steps"], 256);
    let (evals, _) = read_parquet(&files[2]).unwrap();
    assert_eq!(evals.height(), 2);
}

/// The extra evaluation of the final policy (issue 31's protocol: light evaluations during
/// training, more episodes at the end): its episodes are the final policy's on reset seeds of
/// their own, written to `final_eval.json`; none without the setting.
#[test]
fn the_final_evaluation_is_the_final_policys_on_its_own_seeds() {
    let dir = tempfile::tempdir().unwrap();
    let config = PpoConfig { final_eval_episodes: 3, ..tiny(6) };
    let r = train(&config, &mut TrueReward, |_, _| {});
    let f = r.final_eval.clone().expect("asked for");
    assert_eq!((f.timesteps, f.returns.len(), f.lengths.len()), (1024, 3, 3));
    let (returns, lengths) = adapref::ppo::evaluate(&r.policy, config.env, config.sim, 3, f.seed);
    assert_eq!((returns.clone(), lengths), (f.returns.clone(), f.lengths.clone()));
    assert!((f.mean_return - returns.iter().sum::<f64>() / 3.0).abs() < 1e-9);
    // Not the periodic evaluations' reset seeds: the last periodic one differs on 2 episodes.
    let (periodic, _) = adapref::ppo::evaluate(
        &r.policy,
        config.env,
        config.sim,
        2,
        6u64.wrapping_mul(0x9E37_79B9) + 1_000_003,
    );
    assert_ne!(periodic[..], f.returns[..2]);
    write_run(dir.path(), &config, &r).unwrap();
    let back: adapref::ppo::FinalEval =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("final_eval.json")).unwrap()).unwrap();
    assert_eq!(back, f);
    let plain = train(&tiny(6), &mut TrueReward, |_, _| {});
    assert!(plain.final_eval.is_none());
    // Training is untouched by the setting.
    assert_eq!(plain.policy, r.policy);
}

/// Stopping after two updates and resuming from the checkpoint gives the same run, bit for bit
/// (but for wall-clock fields), as training straight through.
#[test]
fn resuming_from_a_checkpoint_equals_training_straight_through() {
    use adapref::ppo::{Checkpoint, EvalMode, train_resumable};
    let full = tiny(8);
    let straight = train(&full, &mut TrueReward, |_, _| {});
    let half = PpoConfig { total_timesteps: 512, ..full.clone() };
    let mut last: Option<Checkpoint> = None;
    train_resumable(&half, &mut TrueReward, None, EvalMode::Inline, |c| last = Some(c.clone()), |_, _| {})
        .unwrap();
    let ckpt: Checkpoint = serde_json::from_str(&serde_json::to_string(&last.unwrap()).unwrap()).unwrap();
    let resumed =
        train_resumable(&full, &mut TrueReward, Some(ckpt), EvalMode::Inline, |_| {}, |_, _| {}).unwrap();
    assert_eq!(resumed.policy, straight.policy);
    let key = |r: &adapref::ppo::TrainResult| {
        r.updates
            .iter()
            .map(|u| (u.timesteps, u.policy_loss.to_bits(), u.value_loss.to_bits(), u.approx_kl.to_bits()))
            .collect::<Vec<_>>()
    };
    assert_eq!(key(&resumed), key(&straight));
    let evals =
        |r: &adapref::ppo::TrainResult| r.evals.iter().map(|e| e.mean_return.to_bits()).collect::<Vec<_>>();
    assert_eq!(evals(&resumed), evals(&straight));
}

/// Every frame column but the wall-clock ones (`charts/SPS`, `eval/seconds`), as bits.
fn frames_without_clocks(r: &adapref::ppo::TrainResult) -> Vec<(String, Vec<Option<u64>>)> {
    let mut out = vec![];
    for frame in [adapref::ppo::updates_frame(r), adapref::ppo::evals_frame(r)] {
        for c in frame.columns() {
            if c.name().as_str() == "charts/SPS" || c.name().as_str() == "eval/seconds" {
                continue;
            }
            let v = c.cast(&polars::prelude::DataType::Float64).unwrap();
            let bits = v.f64().unwrap().iter().map(|x| x.map(f64::to_bits)).collect();
            out.push((c.name().to_string(), bits));
        }
    }
    out
}

/// Evaluating on the second thread changes the wall clock only: the frames equal the inline
/// run's, bit for bit, and every evaluation is there in order.
#[test]
fn overlapped_evaluation_gives_the_same_frames_as_inline() {
    use adapref::ppo::{EvalMode, train_resumable};
    let config = PpoConfig { total_timesteps: 2048, eval_every: 256, ..tiny(9) };
    let inline =
        train_resumable(&config, &mut TrueReward, None, EvalMode::Inline, |_| {}, |_, _| {}).unwrap();
    let thread =
        train_resumable(&config, &mut TrueReward, None, EvalMode::Thread, |_| {}, |_, _| {}).unwrap();
    assert_eq!(inline.evals.len(), 8);
    assert_eq!(
        thread.evals.iter().map(|e| e.timesteps).collect::<Vec<_>>(),
        (1..=8).map(|i| i * 256).collect::<Vec<_>>()
    );
    assert_eq!(frames_without_clocks(&thread), frames_without_clocks(&inline));
    assert_eq!(thread.policy, inline.policy);
}

/// A checkpoint taken while evaluations are still queued on the thread carries their policy
/// snapshots; resuming evaluates them and the run equals one trained straight through inline.
#[test]
fn resuming_with_queued_evaluations_loses_none() {
    use adapref::ppo::{Checkpoint, EvalMode, train_resumable};
    let full = PpoConfig { total_timesteps: 1024, eval_every: 256, ..tiny(10) };
    let straight = train(&full, &mut TrueReward, |_, _| {});
    let half = PpoConfig { total_timesteps: 512, ..full.clone() };
    let mut first: Option<Checkpoint> = None;
    // The first checkpoint comes right after the first update submitted its evaluation.
    train_resumable(
        &half,
        &mut TrueReward,
        None,
        EvalMode::Thread,
        |c| {
            first.get_or_insert_with(|| c.clone());
        },
        |_, _| {},
    )
    .unwrap();
    let ckpt = first.unwrap();
    assert_eq!(ckpt.evals.len() + ckpt.pending_evals.len(), 1, "one evaluation by 256 timesteps");
    let ckpt: Checkpoint = serde_json::from_str(&serde_json::to_string(&ckpt).unwrap()).unwrap();
    let resumed =
        train_resumable(&full, &mut TrueReward, Some(ckpt), EvalMode::Thread, |_| {}, |_, _| {}).unwrap();
    assert_eq!(frames_without_clocks(&resumed), frames_without_clocks(&straight));
}

/// A bad PPO setting is named with its value and range, before any training starts (a
/// `batch_size` of 0 used to panic inside `chunks`).
#[test]
fn ppo_config_validation_names_the_bad_setting() {
    assert!(PpoConfig::default().validate().is_ok());
    let cases: [(PpoConfig, &str); 5] = [
        (PpoConfig { batch_size: 0, ..PpoConfig::default() }, "ppo.batch_size = 0"),
        (PpoConfig { gamma: 1.5, ..PpoConfig::default() }, "ppo.gamma = 1.5"),
        (PpoConfig { learning_rate: f32::NAN, ..PpoConfig::default() }, "ppo.learning_rate = NaN"),
        (PpoConfig { clip_range: 0.0, ..PpoConfig::default() }, "ppo.clip_range = 0"),
        (PpoConfig { reward_offset: f64::INFINITY, ..PpoConfig::default() }, "ppo.reward_offset = inf"),
    ];
    for (config, want) in cases {
        let e = config.validate().unwrap_err().to_string();
        assert!(e.starts_with(want), "{e:?} should start with {want:?}");
    }
    let panic = std::panic::catch_unwind(|| {
        train(&PpoConfig { batch_size: 0, ..tiny(1) }, &mut TrueReward, |_, _| {});
    })
    .unwrap_err();
    let text = panic.downcast_ref::<String>().cloned().unwrap_or_default();
    assert!(text.contains("ppo.batch_size = 0"), "{text}");
}

/// A library caller that resumes from a checkpoint of another run gets an error naming the
/// checkpoint's settings, not a silently different run; a larger budget is allowed.
#[test]
fn resuming_from_a_checkpoint_of_other_settings_is_refused() {
    use adapref::ppo::{Checkpoint, EvalMode, ResumeError, train_resumable};
    let config = PpoConfig { total_timesteps: 256, eval_every: 0, ..tiny(11) };
    let mut last: Option<Checkpoint> = None;
    train_resumable(&config, &mut TrueReward, None, EvalMode::Inline, |c| last = Some(c.clone()), |_, _| {})
        .unwrap();
    let ckpt = last.unwrap();
    let other = PpoConfig { learning_rate: 1e-3, total_timesteps: 512, ..config.clone() };
    let err =
        train_resumable(&other, &mut TrueReward, Some(ckpt.clone()), EvalMode::Inline, |_| {}, |_, _| {})
            .unwrap_err();
    assert!(matches!(&err, ResumeError::Settings { saved } if saved.learning_rate == config.learning_rate));
    assert!(err.to_string().contains("other PPO settings"), "{err}");
    let longer = PpoConfig { total_timesteps: 512, ..config };
    let resumed =
        train_resumable(&longer, &mut TrueReward, Some(ckpt), EvalMode::Inline, |_| {}, |_, _| {}).unwrap();
    assert_eq!(resumed.updates.last().unwrap().timesteps, 512);
}

/// A stateless reward source (the true reward) refuses a checkpoint that holds a reward
/// source's state: `adapref ppo --resume` on an RLHF run's checkpoint is an error, not a run.
#[test]
fn the_true_reward_refuses_a_checkpoint_with_a_learned_rewards_state() {
    use adapref::ppo::{Checkpoint, EvalMode, ResumeError, train_resumable};
    let config = PpoConfig { total_timesteps: 256, eval_every: 0, ..tiny(12) };
    let mut last: Option<Checkpoint> = None;
    train_resumable(&config, &mut TrueReward, None, EvalMode::Inline, |c| last = Some(c.clone()), |_, _| {})
        .unwrap();
    let mut ckpt = last.unwrap();
    ckpt.reward_source = serde_json::json!({ "model": { "config": {} } });
    let longer = PpoConfig { total_timesteps: 512, ..config };
    let err = train_resumable(&longer, &mut TrueReward, Some(ckpt), EvalMode::Inline, |_| {}, |_, _| {})
        .unwrap_err();
    assert!(matches!(err, ResumeError::RewardSource(_)), "{err}");
}

/// An Ant checkpoint written before configs named their simulator model was trained on the
/// first model; read today it would resume on the current one, so it is refused by name. The
/// same checkpoint stating its model reads back whole.
#[test]
fn an_ant_checkpoint_that_predates_the_model_field_is_refused() {
    use adapref::ppo::{Checkpoint, EvalMode, train_resumable};
    let config = PpoConfig { env: EnvName::Ant, total_timesteps: 64, n_steps: 64, eval_every: 0, ..tiny(13) };
    let mut last: Option<Checkpoint> = None;
    train_resumable(&config, &mut TrueReward, None, EvalMode::Inline, |c| last = Some(c.clone()), |_, _| {})
        .unwrap();
    let ckpt = last.unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(adapref::store::file::CHECKPOINT);
    let mut raw = serde_json::to_value(&ckpt).unwrap();
    adapref::store::write_atomic(&path, raw.to_string().as_bytes()).unwrap();
    let back = Checkpoint::read(dir.path()).unwrap();
    assert!(
        serde_json::to_string(&back).unwrap() == serde_json::to_string(&ckpt).unwrap(),
        "read back whole"
    );
    raw["config"].as_object_mut().unwrap().remove("sim");
    adapref::store::write_atomic(&path, raw.to_string().as_bytes()).unwrap();
    let err = Checkpoint::read(dir.path()).unwrap_err().to_string();
    assert!(err.contains("predates `sim`") && err.contains("motor-only-ankles"), "{err}");
}

/// The numbers of a fixed run, pinned: a refactor of the training loop (its stages, its state,
/// its checkpoint) must leave every weight and metric bit for bit where it was. The loop as one
/// function (commit 4e6510d) and the loop in named stages give this same fingerprint.
/// FMA kernels give the same bits on every x86-64 CPU (ARCHITECTURE.md, "Floating point").
#[test]
fn a_fixed_run_lands_on_its_pinned_weights_and_metrics() {
    let r = train(&tiny(3), &mut TrueReward, |_, _| {});
    let numbers = serde_json::to_string(&(
        &r.policy,
        r.updates
            .iter()
            .map(|u| {
                [u.policy_loss, u.value_loss, u.entropy, u.approx_kl, u.clip_fraction, u.explained_variance]
            })
            .map(|v| v.map(f64::to_bits))
            .collect::<Vec<_>>(),
        r.evals.iter().map(|e| e.mean_return.to_bits()).collect::<Vec<_>>(),
    ))
    .unwrap();
    let fingerprint = adapref::lang::fnv1a(numbers.as_bytes());
    assert_eq!(fingerprint, 0xc260_bfc8_d18c_71c5, "fingerprint {fingerprint:#018x}");
}
