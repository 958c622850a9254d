//! PPO's update is Stable-Baselines3's: from adapref's initial policy and its first rollout, ten
//! epochs land where SB3 2.3.2's `PPO.train()` lands from the same weights and rollout, with
//! SB3's minibatches drawn in adapref's order (`benches/sb3/ppo_update_check.py` replays it):
//!
//! - Hopper, one full batch (`tests/fixtures/sb3_ppo_update_hopper.json`);
//! - Hopper, minibatches of 64, 320 Adam steps (`sb3_ppo_update_hopper_mb64.json`);
//! - HalfCheetah, minibatches of 64: a rollout with two time-limit truncations, whose bootstrap
//!   `γ V(s_T)` enters the advantages (`sb3_ppo_update_half-cheetah_mb64.json`).

use adapref::envs::EnvName;
use adapref::ppo::{ActorCritic, PpoConfig, RecordedTrueReward, train};

/// adapref's update against the fixture's SB3 update: returns (gap, SB3's step), both as norms
/// over every parameter.
fn gap_to_sb3(fixture: &str, env: EnvName, batch_size: usize) -> (f64, f64, usize) {
    let text = std::fs::read_to_string(fixture).unwrap();
    let f: serde_json::Value = serde_json::from_str(&text).unwrap();
    let config = PpoConfig {
        env,
        total_timesteps: 2048,
        n_epochs: 10,
        batch_size,
        eval_every: 0,
        ..PpoConfig::default()
    };
    assert_eq!(
        (f["config"]["n_epochs"].as_u64(), f["config"]["batch_size"].as_u64()),
        (Some(10), Some(batch_size as u64))
    );
    let mut cap = RecordedTrueReward::default();
    let ours = train(&config, &mut cap, |_, _| {}).policy;
    let ro = cap.last.unwrap();
    // The fixture was made from this very rollout (else the env changed: rerun the bench).
    let first: Vec<f64> = serde_json::from_value(f["first_obs"].clone()).unwrap();
    assert!(
        ro.obs.iter().zip(&first).all(|(a, b)| (*a as f64 - b).abs() < 1e-6)
            && (ro.rewards.iter().sum::<f64>() - f["rewards_sum"].as_f64().unwrap()).abs() < 1e-6,
        "{fixture}: the rollout differs from the fixture's: regenerate it with benches/sb3/ppo_update_check.py"
    );
    let truncations = ro.truncation_values.iter().filter(|v| v.is_some()).count();
    let sb3: ActorCritic = serde_json::from_value(f["sb3_final"].clone()).unwrap();
    let gap = ours.flat().iter().zip(sb3.flat()).map(|(a, b)| ((a - b) as f64).powi(2)).sum::<f64>().sqrt();
    (gap, f["step_norm"].as_f64().unwrap(), truncations)
}

#[test]
fn full_batch_update_lands_where_sb3s_does() {
    let (gap, step, _) = gap_to_sb3("tests/fixtures/sb3_ppo_update_hopper.json", EnvName::Hopper, 2048);
    assert!(step > 0.1, "the update moved the policy ({step})");
    // Float rounding only: the two are ~5e-6 of the step apart.
    assert!(gap < 1e-4 * step, "gap {gap} against a step of {step}");
}

#[test]
fn minibatch_update_of_320_adam_steps_lands_where_sb3s_does_in_the_same_order() {
    let (gap, step, _) = gap_to_sb3("tests/fixtures/sb3_ppo_update_hopper_mb64.json", EnvName::Hopper, 64);
    assert!(step > 0.1, "the update moved the policy ({step})");
    assert!(gap < 1e-4 * step, "gap {gap} against a step of {step}");
}

#[test]
fn a_rollout_with_time_limit_truncations_updates_as_sb3s_does() {
    let (gap, step, truncations) =
        gap_to_sb3("tests/fixtures/sb3_ppo_update_half-cheetah_mb64.json", EnvName::HalfCheetah, 64);
    assert_eq!(truncations, 2, "HalfCheetah's 2048 steps end two 1000-step episodes");
    assert!(step > 0.1, "the update moved the policy ({step})");
    assert!(gap < 1e-4 * step, "gap {gap} against a step of {step}");
}
