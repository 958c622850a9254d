//! A trained policy's deterministic return on one task under finer integration than the env's
//! default (more substeps, more solver iterations, or several world steps an env step, each
//! detecting contacts): a gait that holds its return when the integration is refined is the
//! model's, one that loses it rests on the integration itself. PyBullet's side of this control is
//! `ENGINES=pybullet,pybullet-16 benches/pybullet/cross_eval.py`.
//! `cargo run --release --example physics_sensitivity -- ant data/parity_learning/ant_placement/adapref-ant-s0/policy.json 5`
use adapref::envs::{Env, EnvName, Locomotion, Physics};
use adapref::ppo::ActorCritic;

fn main() {
    let mut args = std::env::args().skip(1);
    let (Some(name), Some(path)) = (args.next(), args.next()) else {
        eprintln!("usage: physics_sensitivity TASK POLICY.json [EPISODES]");
        std::process::exit(2);
    };
    let name: EnvName = name.parse().unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let episodes: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(5);
    let text = std::fs::read_to_string(&path).expect("readable policy");
    let policy: ActorCritic = serde_json::from_str(&text).expect("a policy.json");
    for (substeps, solver_iterations, world_steps) in
        [(4, 4, 1), (4, 8, 1), (8, 4, 1), (16, 8, 1), (1, 4, 4), (4, 4, 4)]
    {
        let mut env =
            Locomotion::with_physics(name.robot(), Physics { substeps, solver_iterations, world_steps });
        let mut returns = vec![];
        for ep in 0..episodes {
            let mut obs = env.reset(Some(3000 + ep as u64));
            let mut ret = 0.0;
            loop {
                let s = env.step(&policy.act_deterministic(&obs)).expect("valid action");
                ret += s.reward;
                obs = s.obs;
                if s.terminated || s.truncated {
                    break;
                }
            }
            returns.push(ret);
        }
        let mean = returns.iter().sum::<f64>() / returns.len() as f64;
        println!(
            "substeps {substeps:2} solver iterations {solver_iterations} world steps {world_steps}: mean return {mean:7.1}  {returns:.0?}"
        );
    }
}
