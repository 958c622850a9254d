//! Dumps one PPO update for a side-by-side check against Stable-Baselines3
//! (`benches/sb3/ppo_update_check.py`): the initial policy, one rollout of it on the true
//! reward, the policy after the update, and the minibatch order of every epoch (replayed from
//! the generator's state in the checkpoint written after the update, stepped back over the
//! epochs' shuffles), as JSON.
//!
//! `cargo run --release --example ppo_update_dump -- ENV EPOCHS BATCH SEED OUT.json`

use adapref::envs::EnvName;
use adapref::ppo::{
    ActorCritic, EvalMode, PpoConfig, RecordedTrueReward, shuffle_minibatches, train_resumable,
};
use adapref::rng::Rng;

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    assert_eq!(a.len(), 5, "usage: ppo_update_dump ENV EPOCHS BATCH SEED OUT.json");
    let env: EnvName = serde_json::from_value(serde_json::json!(a[0])).expect("an env name");
    let config = PpoConfig {
        env,
        total_timesteps: 2048,
        n_epochs: a[1].parse().expect("epochs"),
        batch_size: a[2].parse().expect("batch"),
        seed: a[3].parse().expect("seed"),
        eval_every: 0,
        ..PpoConfig::default()
    };
    let spec = adapref::envs::Env::spec(&adapref::envs::make(env)).clone();
    // `train` draws the policy first from `Rng::new(seed)`.
    let init = ActorCritic::new(spec.obs_dim, spec.act_dim, config.hidden, &mut Rng::new(config.seed));
    let mut cap = RecordedTrueReward::default();
    let mut after: Option<Rng> = None;
    let result = train_resumable(
        &config,
        &mut cap,
        None,
        EvalMode::Inline,
        |c| after = Some(c.rng.clone()),
        |_, _| {},
    )
    .expect("a fresh run");
    let ro = cap.last.expect("one rollout");
    // The update draws one `below` per swap of each epoch's shuffle and nothing else (no
    // evaluation): step the generator back over them and shuffle again.
    let n = ro.rewards.len();
    let mut rng = after.expect("a checkpoint after the update").rewound((config.n_epochs * (n - 1)) as u64);
    let mut order: Vec<usize> = (0..n).collect();
    let orders: Vec<Vec<usize>> = (0..config.n_epochs)
        .map(|_| {
            shuffle_minibatches(&mut order, &mut rng);
            order.clone()
        })
        .collect();
    let out = serde_json::json!({
        "config": config,
        "init": init,
        "final": result.policy,
        "obs": ro.obs.iter().collect::<Vec<_>>(),
        "actions": ro.actions.iter().collect::<Vec<_>>(),
        "rewards": ro.rewards,
        "dones": ro.dones,
        "truncation_values": ro.truncation_values,
        "last_obs": ro.last_obs.to_vec(),
        "obs_dim": spec.obs_dim,
        "act_dim": spec.act_dim,
        "update": result.updates[0],
        "orders": orders,
    });
    std::fs::write(&a[4], serde_json::to_string(&out).unwrap()).expect("write");
}
