//! The online loop's three settings (SPEC §5): the authors' lagged order gives PPO's first update
//! the untrained model's rewards, the sampled action reaches the model unclipped, the labels
//! carry the buffer's truncation bootstrap; the remedies beyond the paper; `--print-config`.

use std::process::Command;

use adapref::envs::{Env, EnvName};
use adapref::ppo::{PpoConfig, RewardSource, Rollout, train, training_env};
use adapref::rlhf::{
    ActionInput, LabelReward, LearnedReward, Relabel, RewardModel, RewardModelConfig, RewardTransform,
};
use adapref::rng::Rng;

fn learned(config: RewardModelConfig, obs: usize, act: usize) -> LearnedReward {
    let mut rng = Rng::new(5);
    let model = RewardModel::new(config, obs, act, &mut rng).unwrap();
    LearnedReward::new(model, rng.fork())
}

/// Hopper rollouts through PPO's own loop, handed to `source`; what PPO then learned from is
/// recorded beside the model as it stood before each stage.
struct Spy {
    inner: LearnedReward,
    before: Vec<RewardModel>,
    seen: Vec<(Rollout, Vec<f64>)>,
}

impl RewardSource for Spy {
    fn relabel(&mut self, r: &mut Rollout) {
        self.before.push(self.inner.model.clone());
        self.inner.relabel(r);
        self.seen.push((r.clone(), r.rewards.clone()));
    }
}

fn spy_run(relabel: Relabel) -> Spy {
    let config = PpoConfig {
        env: EnvName::Hopper,
        total_timesteps: 512,
        n_steps: 256,
        n_epochs: 1,
        eval_every: 0,
        ..PpoConfig::default()
    };
    let rm = RewardModelConfig { relabel, batch_size: 4, epochs: 1, ..RewardModelConfig::default() };
    let mut spy = Spy { inner: learned(rm, 15, 3), before: vec![], seen: vec![] };
    train(&config, &mut spy, |_, _| {});
    spy
}

#[test]
fn lagged_order_gives_the_first_ppo_update_the_untrained_models_rewards() {
    let spy = spy_run(Relabel::Lagged);
    assert_eq!(spy.seen.len(), 2);
    for (stage, (ro, rewards)) in spy.seen.iter().enumerate() {
        // Stage 0 is the untrained model; every stage is the model before this rollout.
        assert_eq!(rewards, &spy.before[stage].predict(ro), "stage {stage}");
    }
    // The model did train on the first rollout: the fresh prediction differs.
    let (ro, rewards) = &spy.seen[0];
    assert_ne!(rewards, &spy.before[1].predict(ro));
}

#[test]
fn fresh_order_gives_ppo_the_model_trained_on_the_same_rollout() {
    let spy = spy_run(Relabel::Fresh);
    for (stage, (ro, rewards)) in spy.seen.iter().enumerate() {
        assert_ne!(rewards, &spy.before[stage].predict(ro));
    }
    let (ro, rewards) = &spy.seen[0];
    assert_eq!(rewards, &spy.before[1].predict(ro), "the model after stage 0");
}

fn one_step_rollout(action: f32, truncation: Option<f64>) -> Rollout {
    Rollout {
        obs: ndarray::array![[0.3, -0.2]],
        actions: ndarray::array![[action]],
        true_rewards: vec![1.5],
        rewards: vec![0.0],
        dones: vec![truncation.is_some()],
        truncation_values: vec![truncation],
        obs_dim: 2,
        act_dim: 1,
        gamma: 0.99,
        last_obs: ndarray::array![0.0, 0.0],
    }
}

#[test]
fn sampled_action_input_reads_the_unclipped_action_and_clipped_does_not() {
    for (input, same) in [(ActionInput::Sampled, false), (ActionInput::Clipped, true)] {
        let m = RewardModel::new(
            RewardModelConfig { action_input: input, ..RewardModelConfig::default() },
            2,
            1,
            &mut Rng::new(3),
        )
        .unwrap();
        let (a, b) = (m.predict(&one_step_rollout(3.0, None)), m.predict(&one_step_rollout(1.0, None)));
        assert_eq!(a == b, same, "{input:?}: {a:?} vs {b:?}");
    }
}

#[test]
fn buffer_labels_carry_gamma_times_the_terminal_value_on_truncation() {
    let ro = one_step_rollout(0.5, Some(10.0));
    let with = |label_reward| {
        RewardModel::new(
            RewardModelConfig { label_reward, ..RewardModelConfig::default() },
            2,
            1,
            &mut Rng::new(3),
        )
        .unwrap()
        .label_rewards(&ro)
    };
    assert_eq!(with(LabelReward::Env), vec![1.5]);
    assert_eq!(with(LabelReward::Buffer), vec![1.5 + 0.99 * 10.0]);
    assert_eq!(ro.with_bootstrap(&[2.0]), vec![2.0 + 0.99 * 10.0]);
    // Without a truncation nothing is added.
    assert_eq!(one_step_rollout(0.5, None).with_bootstrap(&[2.0]), vec![2.0]);
}

#[test]
fn every_stage_records_the_offset_fit_of_the_rewards_ppo_saw() {
    let spy = spy_run(Relabel::Lagged);
    for (stage, m) in spy.inner.stages.iter().enumerate() {
        let (ro, rewards) = &spy.seen[stage];
        let fit = adapref::rlhf::OffsetFit::measure(rewards, &ro.true_rewards, &ro.terminal());
        assert_eq!(m.offset, fit, "stage {stage}");
        assert!(
            m.offset.slope.is_finite() && m.offset.terminal_steps > 0,
            "Hopper falls in 256 random steps"
        );
    }
}

#[test]
fn shift_transform_leaves_ppo_no_negative_live_reward() {
    let config = PpoConfig {
        env: EnvName::Hopper,
        total_timesteps: 256,
        n_steps: 256,
        n_epochs: 1,
        eval_every: 0,
        ..PpoConfig::default()
    };
    let rm = RewardModelConfig {
        transform: RewardTransform::ShiftLiveNonnegative,
        batch_size: 4,
        epochs: 1,
        ..RewardModelConfig::default()
    };
    let mut spy = Spy { inner: learned(rm, 15, 3), before: vec![], seen: vec![] };
    train(&config, &mut spy, |_, _| {});
    let (ro, rewards) = &spy.seen[0];
    // PPO saw the lagged (untrained) model's rewards, shifted.
    let mut want = spy.before[0].predict(ro);
    RewardTransform::ShiftLiveNonnegative.apply(&mut want, &ro.terminal());
    assert_eq!(rewards, &want);
    let live: Vec<f64> = rewards.iter().zip(ro.terminal()).filter(|(_, t)| !t).map(|(r, _)| *r).collect();
    assert!(live.iter().all(|&r| r >= 0.0));
}

#[test]
fn fixed_horizon_never_terminates_on_a_fall() {
    let mut config = PpoConfig { env: EnvName::Hopper, ..PpoConfig::default() };
    let mut normal = training_env(&config);
    config.fixed_horizon = true;
    let mut fixed = training_env(&config);
    normal.reset(Some(1));
    fixed.reset(Some(1));
    // Under zero torque PyBullet's (and our) Hopper falls in about 45 steps.
    let (mut fell, mut ended) = (None, false);
    for t in 0..400 {
        let a = [0.0; 3];
        if fell.is_none() && normal.step(&a).unwrap().terminated {
            fell = Some(t);
        }
        let s = fixed.step(&a).unwrap();
        ended |= s.terminated || s.truncated;
    }
    assert!(fell.is_some(), "the usual Hopper terminates under this action");
    assert!(!ended, "the fixed-horizon Hopper runs on");
}

fn adapref(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_adapref")).args(args).output().expect("the adapref binary runs")
}

#[test]
fn print_config_round_trips_through_config_and_defaults_to_the_authors_loop() {
    let o = adapref(&[
        "rlhf",
        "--preset",
        "paper",
        "--env",
        "half-cheetah",
        "--method",
        "pref",
        "--print-config",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8(o.stdout).unwrap();
    for line in
        ["relabel = \"lagged\"", "action_input = \"sampled\"", "label_reward = \"buffer\"", "lr = 0.005"]
    {
        assert!(text.contains(line), "missing {line} in\n{text}");
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("c.toml");
    std::fs::write(&path, &text).unwrap();
    let again = adapref(&["rlhf", "--config", path.to_str().unwrap(), "--print-config"]);
    assert_eq!(String::from_utf8(again.stdout).unwrap(), text);
    let port = adapref(&["rlhf", "--relabel", "fresh", "--action-input", "clipped", "--print-config"]);
    let port = String::from_utf8(port.stdout).unwrap();
    assert!(port.contains("relabel = \"fresh\"") && port.contains("action_input = \"clipped\""));
    let bad = adapref(&["rlhf", "--relabel", "later", "--print-config"]);
    assert!(!bad.status.success() && String::from_utf8_lossy(&bad.stderr).contains("later"));
}

#[test]
fn invalid_reward_model_setting_is_refused_before_any_training() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = adapref(&["rlhf", "--preset", "quick", "--rm-batch-size", "1", "--out", out.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("reward_model.batch_size") && err.contains(">= 2"), "{err}");
    assert!(!out.join("checkpoint.json").exists() && !out.join("evals.parquet").exists());
}
