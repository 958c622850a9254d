//! The environment commands: `adapref env`, `adapref parity`, `adapref env-server` and
//! `adapref learnability`.

use std::io::Write;
use std::path::PathBuf;

use clap::ValueEnum;

use super::CliError;

/// Options of `adapref learnability`.
#[derive(Debug, Clone, clap::Args)]
pub struct LearnabilityArgs {
    /// Task.
    #[arg(long, value_parser = super::ident::<crate::envs::EnvName>())]
    pub name: crate::envs::EnvName,
    /// ARS iterations.
    #[arg(long, default_value_t = 40)]
    pub iterations: usize,
    /// Seed.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// N, perturbation directions per iteration.
    #[arg(long, default_value_t = 8)]
    pub directions: usize,
    /// b, best directions kept per update.
    #[arg(long, default_value_t = 4)]
    pub top: usize,
    /// α, step size.
    #[arg(long, default_value_t = 0.02)]
    pub step_size: f64,
    /// ν, exploration noise.
    #[arg(long, default_value_t = 0.03)]
    pub noise: f64,
    /// Write the report as JSON to this file (atomically).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `adapref learnability`.
pub fn run_learnability(args: &LearnabilityArgs) -> Result<(), CliError> {
    if args.iterations == 0 || args.directions == 0 || args.top == 0 || args.top > args.directions {
        return Err(format!(
            "need iterations > 0 and 0 < top <= directions; got iterations {}, directions {}, top {}",
            args.iterations, args.directions, args.top
        )
        .into());
    }
    let config = crate::envs::ArsConfig {
        iterations: args.iterations,
        directions: args.directions,
        top: args.top,
        step_size: args.step_size,
        noise: args.noise,
        seed: args.seed,
        ..Default::default()
    };
    let start = std::time::Instant::now();
    let r = crate::envs::learnability(args.name, config, |it, ret| {
        eprintln!("[{}] iteration {}/{}: return {ret:.1}", args.name.as_str(), it + 1, args.iterations)
    });
    println!(
        "{}: learned {:.1}, zero torque {:.1}, random {:.1} ({} env steps, {:.0} s)",
        args.name.as_str(),
        r.learned_return,
        r.zero_return,
        r.random_return,
        r.env_steps,
        start.elapsed().as_secs_f64()
    );
    if let Some(path) = &args.out {
        let text = serde_json::to_string_pretty(&r).expect("report serialises");
        crate::store::write_atomic(path, text.as_bytes())?;
    }
    Ok(())
}

/// Options of `adapref parity`.
#[derive(Debug, Clone, clap::Args)]
pub struct ParityArgs {
    /// Folder of the PyBullet reference (`pybullet_<env>_rollouts.json`, `actions_<env>.csv`).
    #[arg(long, default_value = "tests/fixtures")]
    pub fixtures: PathBuf,
    /// Tasks to measure (default: all three).
    #[arg(long, value_parser = super::ident::<crate::envs::EnvName>(), value_delimiter = ',')]
    pub envs: Vec<crate::envs::EnvName>,
    /// Folder for the frame (`parity_pybullet.parquet`).
    #[arg(long, default_value = "data")]
    pub data_dir: PathBuf,
    /// Folder for the figure and the table.
    #[arg(long, default_value = "figures")]
    pub figure_dir: PathBuf,
    /// Folder of the side-by-side learning runs (`adapref-<env>-s<seed>/` from `adapref ppo`,
    /// `sb3-pybullet-<env>-s<seed>.json` from `benches/pybullet/sb3_pybullet.py`); drawn when it
    /// exists, with the studies of `benches/learning_parity.sh` in its `hop_rate/`, `cheetah/`
    /// and `ant_placement/` folders, and trained policies on both simulators in `transfer/`
    /// (`benches/pybullet/cross_eval.py`).
    #[arg(long, default_value = "data/parity_learning")]
    pub learning: PathBuf,
    /// Version of the rapier model to measure: `motor-only-ankles` gives the first model's
    /// numbers (write them elsewhere with `--data-dir` and `--figure-dir`).
    #[arg(long, value_parser = super::ident::<crate::envs::Sim>(), default_value = crate::envs::Sim::default().as_str())]
    pub sim: crate::envs::Sim,
}

/// Runs `adapref parity`: measures every task against its reference and writes the table,
/// figure and frame; prints the table.
pub fn run_parity(args: &ParityArgs, out: &mut impl Write) -> Result<(), CliError> {
    let envs = if args.envs.is_empty() { crate::envs::EnvName::ALL.to_vec() } else { args.envs.clone() };
    let mut all = vec![];
    for env in envs {
        eprintln!("measuring {} against PyBullet ...", env.as_str());
        let (reference, actions) = crate::envs::parity::load_reference(&args.fixtures, env)?;
        all.push(crate::envs::parity::measure(env, args.sim, &reference, &actions));
    }
    let outputs =
        crate::figures::Outputs { data_dir: args.data_dir.clone(), figure_dir: args.figure_dir.clone() };
    let mut files = crate::figures::parity::write_parity(&outputs, &all)?.files;
    if args.learning.is_dir() {
        let learning = crate::figures::parity::write_learning(&outputs, &args.learning)?;
        files.extend(learning.files);
        files.extend(crate::figures::learning_parity::write_learning_parity(&outputs, &args.learning)?);
    }
    for f in &files {
        eprintln!("wrote {}", f.display());
    }
    out.write_all(crate::figures::parity::parity_table(&all).as_bytes()).map_err(CliError::Io)
}

/// Options of `adapref env-server`.
#[derive(Debug, Clone, clap::Args)]
pub struct EnvServerArgs {
    /// Task.
    #[arg(long, value_parser = super::ident::<crate::envs::EnvName>())]
    pub name: crate::envs::EnvName,
    /// Version of the rapier model (a run's `ppo.sim`): `motor-only-ankles` replays runs made
    /// on the first model.
    #[arg(long, value_parser = super::ident::<crate::envs::Sim>(), default_value = crate::envs::Sim::default().as_str())]
    pub sim: crate::envs::Sim,
}

/// Runs `adapref env-server` ([`crate::envs::serve`]).
pub fn run_env_server(
    args: &EnvServerArgs,
    input: impl std::io::BufRead,
    out: &mut impl Write,
) -> Result<(), CliError> {
    crate::envs::serve(&mut crate::envs::make_on(args.name, args.sim), input, out)
        .map_err(|e| CliError::from(e.to_string()))
}

/// Options of `adapref env`.
#[derive(Debug, Clone, clap::Args)]
pub struct EnvArgs {
    /// Task.
    #[arg(long, value_parser = super::ident::<crate::envs::EnvName>())]
    pub name: crate::envs::EnvName,
    /// Environment steps to run (episodes reset automatically) [default: 10000, or every row of
    /// `--actions`].
    #[arg(long)]
    pub steps: Option<usize>,
    /// Seed of the reset noise and of the random policy.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Policy: uniform random actions or zero torque.
    #[arg(long, value_parser = super::ident::<crate::envs::CheckPolicy>(), default_value = "random")]
    pub policy: crate::envs::CheckPolicy,
    /// Replay this action file instead of a policy: CSV, one row of act_dim values per step,
    /// continuing across resets (the same file runs on PyBullet with
    /// `benches/pybullet/reference.py`). Runs every row unless `--steps` asks for fewer.
    #[arg(long, conflicts_with = "policy")]
    pub actions: Option<PathBuf>,
    /// Output: a readable summary or one JSON object.
    #[arg(long, value_enum, default_value = "table")]
    pub format: EnvFormat,
    /// Also write the first episode (at most 400 steps, every 4th frame) as an animated GIF.
    #[arg(long)]
    pub gif: Option<PathBuf>,
    /// Version of the rapier model (a run's `ppo.sim`): `motor-only-ankles` is the first one.
    #[arg(long, value_parser = super::ident::<crate::envs::Sim>(), default_value = crate::envs::Sim::default().as_str())]
    pub sim: crate::envs::Sim,
}

/// Output format of `adapref env`.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum EnvFormat {
    /// Readable summary.
    Table,
    /// One JSON object (`obs_dim`, `act_dim`, `steps`, `episodes`, `episode_returns`, …).
    Json,
}

/// Runs `adapref env`, writing to `out`.
pub fn run_env(args: &EnvArgs, out: &mut impl Write) -> Result<(), CliError> {
    if let Some(path) = &args.gif {
        let mut env = crate::envs::make_on(args.name, args.sim);
        let mut rng = crate::rng::Rng::new(args.seed ^ 0xA5A5);
        let random = args.policy == crate::envs::CheckPolicy::Random;
        let n = crate::envs::Env::spec(&env).act_dim;
        let policy =
            |_: &[f64]| (0..n).map(|_| if random { rng.uniform_in(-1.0, 1.0) } else { 0.0 }).collect();
        let frames = crate::figures::render_gif(&mut env, args.seed, 400, 4, policy, path)?;
        eprintln!("wrote {} frames to {}", frames, path.display());
    }
    let r = match &args.actions {
        Some(path) => {
            let text =
                std::fs::read_to_string(path).map_err(|e| format!("reading {}: {e}", path.display()))?;
            let mut rows =
                crate::envs::parse_actions(&text).map_err(|e| format!("{}: {e}", path.display()))?;
            if let Some(n) = args.steps {
                if n > rows.len() {
                    return Err(format!(
                        "--steps {n} asks for more steps than {} holds ({} rows)",
                        path.display(),
                        rows.len()
                    )
                    .into());
                }
                rows.truncate(n);
            }
            crate::envs::run_actions(args.name, args.sim, &rows, args.seed)
                .map_err(|e| format!("{}: {e}", path.display()))?
        }
        None => {
            crate::envs::run_policy(args.name, args.sim, args.steps.unwrap_or(10_000), args.seed, args.policy)
        }
    };
    let text = match args.format {
        EnvFormat::Json => serde_json::to_string(&r).expect("report serialises") + "\n",
        EnvFormat::Table => {
            let mean =
                |v: &[f64]| if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 };
            let lens: Vec<f64> = r.episode_lengths.iter().map(|&l| l as f64).collect();
            let t = &r.reward_terms;
            format!(
                "{} on model {} (obs {}, act {}): {} steps, {} episodes ({} terminated, {} truncated)\n\
                 mean episode return {:.2}, mean length {:.1}, mean torso x displacement {:.3} m\n\
                 mean reward terms per step: alive {:.4}, progress {:.4}, electricity {:.4}, joints_at_limit {:.4}\n\
                 {:.0} steps/s\n",
                r.env.as_str(),
                r.sim.as_str(),
                r.obs_dim,
                r.act_dim,
                r.steps,
                r.episodes,
                r.terminated,
                r.truncated,
                mean(&r.episode_returns),
                mean(&lens),
                mean(&r.episode_dx),
                t.alive,
                t.progress,
                t.electricity,
                t.joints_at_limit,
                r.steps_per_sec
            )
        }
    };
    out.write_all(text.as_bytes()).map_err(CliError::Io)
}
