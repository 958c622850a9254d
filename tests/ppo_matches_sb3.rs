//! PPO's update is Stable-Baselines3's: from adapref's initial Hopper policy and its first
//! rollout, ten full-batch epochs (no shuffling, so no order to differ) land where SB3 2.3.2's
//! `PPO.train()` lands from the same weights and rollout (`tests/fixtures/sb3_ppo_update_hopper.json`,
//! written by `benches/sb3/ppo_update_check.py`).

use adapref::envs::EnvName;
use adapref::ppo::{ActorCritic, PpoConfig, RecordedTrueReward, train};

#[test]
fn full_batch_update_lands_where_sb3s_does() {
    let text = std::fs::read_to_string("tests/fixtures/sb3_ppo_update_hopper.json").unwrap();
    let f: serde_json::Value = serde_json::from_str(&text).unwrap();
    let config = PpoConfig {
        env: EnvName::Hopper,
        total_timesteps: 2048,
        n_epochs: 10,
        batch_size: 2048,
        eval_every: 0,
        ..PpoConfig::default()
    };
    assert_eq!(f["config"]["n_epochs"], 10);
    let mut cap = RecordedTrueReward::default();
    let ours = train(&config, &mut cap, |_, _| {}).policy;
    let ro = cap.last.unwrap();
    // The fixture was made from this very rollout (else the env changed: rerun the bench).
    let first: Vec<f64> = serde_json::from_value(f["first_obs"].clone()).unwrap();
    assert!(
        ro.obs.iter().zip(&first).all(|(a, b)| (*a as f64 - b).abs() < 1e-6)
            && (ro.rewards.iter().sum::<f64>() - f["rewards_sum"].as_f64().unwrap()).abs() < 1e-6,
        "the rollout differs from the fixture's: regenerate it with benches/sb3/ppo_update_check.py"
    );
    let sb3: ActorCritic = serde_json::from_value(f["sb3_final"].clone()).unwrap();
    let gap = ours.flat().iter().zip(sb3.flat()).map(|(a, b)| ((a - b) as f64).powi(2)).sum::<f64>().sqrt();
    let step = f["step_norm"].as_f64().unwrap();
    assert!(step > 0.1, "the update moved the policy ({step})");
    // Float rounding only: the two are ~5e-6 of the step apart.
    assert!(gap < 1e-4 * step, "gap {gap} against a step of {step}");
}
