//! A trained policy's deterministic return on one task under finer integration than the env's
//! default (more substeps, more solver iterations, or several world steps an env step, each
//! detecting contacts): a gait that holds its return when the integration is refined is the
//! model's, one that loses it rests on the integration itself. PyBullet's side of this control is
//! `ENGINES=pybullet,pybullet-16 benches/pybullet/cross_eval.py`.
//! `cargo run --release --example physics_sensitivity -- ant data/parity_learning/ant_placement/adapref-ant-s0/policy.json 5`
use adapref::envs::{AxisModel, Env, EnvName, Locomotion, Physics, RewardTerms};
use adapref::ppo::ActorCritic;

fn main() {
    let mut args = std::env::args().skip(1);
    let (Some(name), Some(path)) = (args.next(), args.next()) else {
        eprintln!(
            "usage: physics_sensitivity TASK POLICY.json [EPISODES [AXES:SUBSTEPS,ITERATIONS,WORLD_STEPS ...]]"
        );
        std::process::exit(2);
    };
    let name: EnvName = name.parse().unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(2)
    });
    let episodes: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(5);
    let text = std::fs::read_to_string(&path).expect("readable policy");
    let policy: ActorCritic = serde_json::from_str(&text).expect("a policy.json");
    let specs: Vec<String> = args.collect();
    let rows: Vec<Physics> = if specs.is_empty() {
        let rows = [(4, 4, 1), (4, 8, 1), (8, 4, 1), (16, 8, 1), (1, 4, 4), (4, 4, 4)];
        [AxisModel::MotorOnly, AxisModel::Bullet]
            .into_iter()
            .flat_map(|axes| {
                rows.into_iter().map(move |(substeps, solver_iterations, world_steps)| Physics {
                    substeps,
                    solver_iterations,
                    world_steps,
                    axes,
                })
            })
            .collect()
    } else {
        specs.iter().map(|s| parse_physics(s)).collect()
    };
    for physics in rows {
        let Physics { substeps, solver_iterations, world_steps, axes } = physics;
        let mut env = Locomotion::with_physics(name.robot(), physics);
        let (mut returns, mut terms, mut steps) = (vec![], RewardTerms::default(), 0);
        for ep in 0..episodes {
            let mut obs = env.reset(Some(3000 + ep as u64));
            let mut ret = 0.0;
            loop {
                let s = env.step(&policy.act_deterministic(&obs)).expect("valid action");
                ret += s.reward;
                terms += s.terms;
                steps += 1;
                obs = s.obs;
                if s.terminated || s.truncated {
                    break;
                }
            }
            returns.push(ret);
        }
        let mean = returns.iter().sum::<f64>() / returns.len() as f64;
        let t = terms.per_step(steps);
        println!(
            "{axes} substeps {substeps:2} solver iterations {solver_iterations} world steps {world_steps}: mean return {mean:7.1}  {returns:.0?}  per step: progress {:.2} electricity {:.2} at limit {:.3}",
            t.progress, t.electricity, t.joints_at_limit
        );
    }
}

/// `AXES:S,I,W`, e.g. `bullet:4,8,1` (AXES `motor-only` or `bullet`).
fn parse_physics(spec: &str) -> Physics {
    let fail = || -> ! {
        eprintln!("physics {spec:?}: expected AXES:SUBSTEPS,ITERATIONS,WORLD_STEPS, e.g. bullet:4,8,1");
        std::process::exit(2)
    };
    let (axes, numbers) = spec.split_once(':').unwrap_or_else(|| fail());
    let axes: AxisModel = axes.parse().unwrap_or_else(|_| fail());
    let n: Vec<usize> = numbers.split(',').map(|x| x.parse().unwrap_or_else(|_| fail())).collect();
    let [substeps, solver_iterations, world_steps] = n[..] else { fail() };
    Physics { substeps, solver_iterations, world_steps, axes }
}
