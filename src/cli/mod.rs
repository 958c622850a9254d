//! The `adapref` command line: thin callers of the library.
//!
//! - `adapref` or `adapref figures`: regenerate every figure (the main job).
//! - `adapref tau D1 D2 …`: the τ explorer.

use std::ffi::OsString;
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};

use crate::figures::{Outputs, regenerate};
use crate::store::file;

mod lang;
mod tau;
mod training;

pub use lang::{
    CheckPrefsArgs, DpoArgs, DpoMethodArg, DpoStudyArgs, SyntheticPrefsArgs, dpo_config, dpo_progress,
    run_check_prefs, run_dpo, run_dpo_study, run_synthetic_prefs,
};
pub use tau::{
    Format, RegularizerArg, SolverArg, TauArgs, format_csv, format_table, parse_reward_diff,
    read_reward_diffs, run_tau,
};
pub use training::{CheckpointArgs, PpoArgs, Preset, RlhfArgs, RmOverrides, run_ppo, run_rlhf};

/// Adaptive Preference Scaling for RLHF (Hong et al., 2024): Ada-Pref and Ada-DPO.
#[derive(Debug, Parser)]
#[command(name = "adapref", version, about, long_about = None)]
pub struct Cli {
    /// What to run (default: figures).
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Regenerate every paper figure and table from data/ into figures/ (the main job);
    /// figures whose data is missing are listed, never drawn from placeholders.
    Figures(FiguresArgs),
    /// Render the HTML report: the figures into `<out>/figures` and `<out>/index.html` linking them,
    /// the tables and the executed notebooks (`<out>/*.html`, from `jupyter nbconvert --to html`).
    Report(ReportArgs),
    /// Print τ, the loss and its gradient in d for each reward difference.
    ///
    /// Reads reward differences from the arguments, or one per line from standard input when
    /// none are given. Put negative values after `--` or directly (`adapref tau -- -2 0.5`).
    Tau(TauArgs),
    /// Run a locomotion environment under a fixed policy and report returns, reward terms and speed.
    Env(EnvArgs),
    /// Measure the robots against PyBullet 3.2.7's recorded rollouts (tests/fixtures, written by
    /// benches/pybullet/reference.py): the parity table, figure and frame.
    Parity(ParityArgs),
    /// Serve one environment over standard input/output, a line per call, so another learner
    /// (e.g. Stable-Baselines3 through benches/pybullet/sb3_pybullet.py) can train on it.
    EnvServer(EnvServerArgs),
    /// Learnability check: random search over linear policies on the true reward, against the
    /// zero-torque and random-action baselines.
    Learnability(LearnabilityArgs),
    /// Train PPO (Stable-Baselines3 defaults) on the true reward; writes a run directory.
    Ppo(PpoArgs),
    /// Draw PPO learning curves from run directories named `<env>-s<seed>` under `--runs`.
    PpoCurves(PpoCurvesArgs),
    /// Online RLHF: PPO on a reward model learned from synthetic preferences, in the authors' loop
    /// order by default (`--print-config` shows every setting; `--relabel fresh` etc. change it).
    Rlhf(RlhfArgs),
    /// A grid of reward-model hyperparameters × seeds as idempotent RLHF jobs: run them on a
    /// local pool, or print them one command per line (`--plan`).
    Sweep(SweepArgs),
    /// The paper's two criteria over a sweep: `table.md` and `table.parquet`.
    Table(TableArgs),
    /// Write the synthetic summarisation preferences (known gold strength) as JSON lines, with
    /// the generator config beside them (`<out>.config.toml`).
    SyntheticPrefs(SyntheticPrefsArgs),
    /// Check a preference file (JSON lines or parquet, TRL / HH-RLHF layout): count records,
    /// confidence levels and malformed rows.
    CheckPrefs(CheckPrefsArgs),
    /// The language study: SFT reference, then DPO / IPO / SLiC-HF / Ada-DPO / Ada-DPO-Quad on a
    /// small transformer; held-out accuracy, win rate against SFT by the gold reward, per-pair τ.
    /// Writes a run directory and resumes from its checkpoint; the SFT reference is cached in
    /// the parent folder (`sft-<key>/`) and shared by runs with the same data, model and SFT.
    Dpo(DpoArgs),
    /// Every run of the language figures (each loss on several seeds, DPO's β and Ada-DPO's ρ0
    /// sweeps) as `adapref dpo` jobs under `--out`; finished runs are skipped, interrupted ones
    /// resume.
    DpoStudy(DpoStudyArgs),
}

fn parse_list<T: std::str::FromStr>(s: &str, what: &str) -> Result<Vec<T>, String> {
    s.split(',')
        .map(|t| t.trim().parse::<T>().map_err(|_| format!("--{what}: '{t}' is not a valid value")))
        .collect()
}

/// Options of `adapref sweep`.
#[derive(Debug, Clone, clap::Args)]
pub struct SweepArgs {
    /// Task.
    #[arg(long, value_enum)]
    pub env: crate::envs::EnvName,
    /// Timesteps per run.
    #[arg(long, default_value_t = 3_000_000)]
    pub steps: usize,
    /// Losses, comma-separated (pref, ada-pref, ada-pref-quad).
    #[arg(long, default_value = "pref,ada-pref")]
    pub methods: String,
    /// Reward-model epochs, comma-separated (the paper: 1,3,5).
    #[arg(long, default_value = "1,3,5")]
    pub epochs: String,
    /// Learning rates, comma-separated (the paper: 5e-3,1e-3,5e-4,1e-4; Hopper 1e-2).
    #[arg(long, default_value = "5e-3,1e-3,5e-4,1e-4")]
    pub lrs: String,
    /// τmax values, comma-separated (the paper: 1,3).
    #[arg(long, default_value = "1,3")]
    pub tau_max: String,
    /// ρ0 values, comma-separated (the paper: 0.1,0.3,0.5).
    #[arg(long, default_value = "0.1,0.3,0.5")]
    pub rho0: String,
    /// Seeds, comma-separated.
    #[arg(long, default_value = "0,1,2,3,4,5,6,7,8,9")]
    pub seeds: String,
    /// Sweep directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Print the pending jobs, one `adapref rlhf` command per line, instead of running them.
    #[arg(long)]
    pub plan: bool,
    /// Jobs run at once on this machine.
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
}

/// Runs `adapref sweep`.
pub fn run_sweep(args: &SweepArgs) -> Result<(), String> {
    let methods: Vec<crate::rlhf::Method> = args
        .methods
        .split(',')
        .map(|m| {
            <crate::rlhf::Method as ValueEnum>::from_str(m.trim(), true)
                .map_err(|_| format!("--methods: '{m}' is not pref, ada-pref or ada-pref-quad"))
        })
        .collect::<Result<_, _>>()?;
    let mut base = crate::rlhf::presets::paper(
        args.env,
        crate::rlhf::Method::Pref,
        crate::rlhf::presets::Criterion::BestReturn,
        0,
    );
    base.ppo.total_timesteps = args.steps;
    let grid = crate::rlhf::sweep::SweepGrid {
        base,
        methods,
        epochs: parse_list(&args.epochs, "epochs")?,
        lrs: parse_list(&args.lrs, "lrs")?,
        tau_maxes: parse_list(&args.tau_max, "tau-max")?,
        rho0s: parse_list(&args.rho0, "rho0")?,
        seeds: parse_list(&args.seeds, "seeds")?,
    };
    let jobs = crate::rlhf::sweep::prepare(&args.out, &grid).map_err(|e| e.to_string())?;
    let pending: Vec<_> = jobs.iter().filter(|j| !j.2).collect();
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    if args.plan {
        for (_, run, _) in &pending {
            println!(
                "{} rlhf --config {} --out {}",
                exe.display(),
                run.join(file::CONFIG).display(),
                run.display()
            );
        }
        return Ok(());
    }
    eprintln!(
        "{} jobs, {} done, {} to run, {} at a time",
        jobs.len(),
        jobs.len() - pending.len(),
        pending.len(),
        args.jobs.max(1)
    );
    let pending: Vec<(String, PathBuf)> =
        pending.into_iter().map(|(j, r, _)| (j.id.clone(), r.clone())).collect();
    run_pool(&exe, pending, args.jobs)
}

/// Runs `adapref rlhf --config <run>/config.toml --out <run>` for every `(id, run)` with
/// `jobs` at a time, each logging to `<run>/log.txt`; a run with a `checkpoint.json` resumes.
fn run_pool(exe: &std::path::Path, pending: Vec<(String, PathBuf)>, jobs: usize) -> Result<(), String> {
    run_pool_of(exe, "rlhf", pending, jobs)
}

/// [`run_pool`] for the subcommand `sub` (an RLHF run with `checkpoint.json` gets `--resume`;
/// `dpo` runs resume from their `checkpoint/` folder by themselves).
fn run_pool_of(
    exe: &std::path::Path,
    sub: &str,
    pending: Vec<(String, PathBuf)>,
    jobs: usize,
) -> Result<(), String> {
    let total = pending.len();
    let started = std::time::Instant::now();
    let mut queue = pending.into_iter();
    let mut running: Vec<(std::process::Child, String)> = vec![];
    let (mut finished, mut failed) = (0usize, vec![]);
    loop {
        while running.len() < jobs.max(1) {
            let Some((id, run)) = queue.next() else { break };
            let log = std::fs::File::create(run.join(file::LOG)).map_err(|e| e.to_string())?;
            let mut cmd = std::process::Command::new(exe);
            cmd.args([sub, "--config"]).arg(run.join(file::CONFIG)).arg("--out").arg(&run);
            if run.join(file::CHECKPOINT).exists() {
                cmd.arg("--resume");
            }
            let child =
                cmd.stdout(std::process::Stdio::null()).stderr(log).spawn().map_err(|e| e.to_string())?;
            running.push((child, id));
        }
        if running.is_empty() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(200));
        let mut i = 0;
        while i < running.len() {
            if let Some(status) = running[i].0.try_wait().map_err(|e| e.to_string())? {
                let (_, id) = running.remove(i);
                finished += 1;
                if !status.success() {
                    failed.push(id.clone());
                }
                let done = 30 * finished / total.max(1);
                eprintln!(
                    "[{}{}] {finished}/{total} runs, {:.0} s  {id}: {}",
                    "#".repeat(done),
                    " ".repeat(30 - done),
                    started.elapsed().as_secs_f64(),
                    if status.success() { "done" } else { "FAILED (see its log.txt)" }
                );
            } else {
                i += 1;
            }
        }
    }
    if failed.is_empty() {
        Ok(())
    } else {
        Err(format!("{} jobs failed: {}", failed.len(), failed.join(", ")))
    }
}

/// Options of `adapref table`.
#[derive(Debug, Clone, clap::Args)]
pub struct TableArgs {
    /// Sweep directory.
    pub sweep: PathBuf,
    /// Share of the budget over which accuracy is averaged (the paper: 1M of 3M).
    #[arg(long, default_value_t = 1.0 / 3.0)]
    pub accuracy_fraction: f64,
}

/// Prints what [`regenerate`] did; returns the missing figures as `name: needs …` lines.
fn print_outcomes(outcomes: Vec<crate::figures::Outcome>) -> Vec<String> {
    let mut missing = vec![];
    for outcome in outcomes {
        match outcome {
            crate::figures::Outcome::Wrote(report) => {
                eprintln!("{}", report.name);
                for f in report.files {
                    eprintln!("  wrote {}", f.display());
                }
            }
            crate::figures::Outcome::Missing { name, needs } => {
                eprintln!("{name}\n  missing: needs {needs}");
                missing.push(format!("{name}: needs {needs}"));
            }
        }
    }
    missing
}

/// Options of `adapref report`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReportArgs {
    /// Report folder (notebook HTML files are expected in it).
    #[arg(long, default_value = "reports")]
    pub out: PathBuf,
    /// Folder of the frames and runs.
    #[arg(long, default_value = "data")]
    pub data_dir: PathBuf,
}

/// Runs `adapref report`.
pub fn run_report(args: &ReportArgs) -> Result<(), String> {
    let out = Outputs { data_dir: args.data_dir.clone(), figure_dir: args.out.join("figures") };
    let missing = print_outcomes(regenerate(&out).map_err(|e| e.to_string())?);
    let index = crate::report::write_index(&args.out, &missing).map_err(|e| e.to_string())?;
    eprintln!("wrote {}", index.display());
    Ok(())
}

/// Options of `adapref ppo-curves`.
#[derive(Debug, Clone, clap::Args)]
pub struct PpoCurvesArgs {
    /// Folder of run directories (`<env>-s<seed>/evals.parquet`).
    #[arg(long)]
    pub runs: PathBuf,
    /// Folder for the parquet frame.
    #[arg(long, default_value = "data")]
    pub data_dir: PathBuf,
    /// Folder for the figure.
    #[arg(long, default_value = "figures")]
    pub figure_dir: PathBuf,
}

/// Options of `adapref learnability`.
#[derive(Debug, Clone, clap::Args)]
pub struct LearnabilityArgs {
    /// Task.
    #[arg(long, value_enum)]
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
pub fn run_learnability(args: &LearnabilityArgs) -> Result<(), String> {
    if args.iterations == 0 || args.directions == 0 || args.top == 0 || args.top > args.directions {
        return Err(format!(
            "need iterations > 0 and 0 < top <= directions; got iterations {}, directions {}, top {}",
            args.iterations, args.directions, args.top
        ));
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
        crate::store::write_atomic(path, text.as_bytes()).map_err(|e| e.to_string())?;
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
    #[arg(long, value_enum, value_delimiter = ',')]
    pub envs: Vec<crate::envs::EnvName>,
    /// Folder for the frame (`parity_pybullet.parquet`).
    #[arg(long, default_value = "data")]
    pub data_dir: PathBuf,
    /// Folder for the figure and the table.
    #[arg(long, default_value = "figures")]
    pub figure_dir: PathBuf,
    /// Folder of the side-by-side learning runs (`adapref-<env>-s<seed>/` from `adapref ppo`,
    /// `sb3-pybullet-<env>-s<seed>.json` from `benches/pybullet/sb3_pybullet.py`); drawn when it
    /// exists.
    #[arg(long, default_value = "data/parity_learning")]
    pub learning: PathBuf,
}

/// Runs `adapref parity`: measures every task against its reference and writes the table,
/// figure and frame; prints the table.
pub fn run_parity(args: &ParityArgs, out: &mut impl Write) -> Result<(), String> {
    let envs = if args.envs.is_empty() { crate::envs::EnvName::ALL.to_vec() } else { args.envs.clone() };
    let mut all = vec![];
    for env in envs {
        eprintln!("measuring {} against PyBullet ...", env.as_str());
        let (reference, actions) =
            crate::envs::parity::load_reference(&args.fixtures, env).map_err(|e| e.to_string())?;
        all.push(crate::envs::parity::measure(env, &reference, &actions));
    }
    let outputs =
        crate::figures::Outputs { data_dir: args.data_dir.clone(), figure_dir: args.figure_dir.clone() };
    let mut files = crate::figures::parity::write_parity(&outputs, &all).map_err(|e| e.to_string())?.files;
    if args.learning.is_dir() {
        let learning =
            crate::figures::parity::write_learning(&outputs, &args.learning).map_err(|e| e.to_string())?;
        files.extend(learning.files);
    }
    for f in &files {
        eprintln!("wrote {}", f.display());
    }
    out.write_all(crate::figures::parity::parity_table(&all).as_bytes())
        .map_err(|e| format!("writing output: {e}"))
}

/// Options of `adapref env-server`.
#[derive(Debug, Clone, clap::Args)]
pub struct EnvServerArgs {
    /// Task.
    #[arg(long, value_enum)]
    pub name: crate::envs::EnvName,
}

/// Runs `adapref env-server` ([`crate::envs::serve`]).
pub fn run_env_server(
    args: &EnvServerArgs,
    input: impl std::io::BufRead,
    out: &mut impl Write,
) -> Result<(), String> {
    crate::envs::serve(&mut crate::envs::make(args.name), input, out).map_err(|e| e.to_string())
}

/// Options of `adapref env`.
#[derive(Debug, Clone, clap::Args)]
pub struct EnvArgs {
    /// Task.
    #[arg(long, value_enum)]
    pub name: crate::envs::EnvName,
    /// Environment steps to run (episodes reset automatically) [default: 10000, or every row of
    /// `--actions`].
    #[arg(long)]
    pub steps: Option<usize>,
    /// Seed of the reset noise and of the random policy.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Policy: uniform random actions or zero torque.
    #[arg(long, value_enum, default_value = "random")]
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
pub fn run_env(args: &EnvArgs, out: &mut impl Write) -> Result<(), String> {
    if let Some(path) = &args.gif {
        let mut env = crate::envs::make(args.name);
        let mut rng = crate::rng::Rng::new(args.seed ^ 0xA5A5);
        let random = args.policy == crate::envs::CheckPolicy::Random;
        let n = crate::envs::Env::spec(&env).act_dim;
        let policy =
            |_: &[f64]| (0..n).map(|_| if random { rng.uniform_in(-1.0, 1.0) } else { 0.0 }).collect();
        let frames = crate::figures::render_gif(&mut env, args.seed, 400, 4, policy, path)
            .map_err(|e| e.to_string())?;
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
                    ));
                }
                rows.truncate(n);
            }
            crate::envs::run_actions(args.name, &rows, args.seed)
                .map_err(|e| format!("{}: {e}", path.display()))?
        }
        None => crate::envs::run_policy(args.name, args.steps.unwrap_or(10_000), args.seed, args.policy),
    };
    let text = match args.format {
        EnvFormat::Json => serde_json::to_string(&r).expect("report serialises") + "\n",
        EnvFormat::Table => {
            let mean =
                |v: &[f64]| if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 };
            let lens: Vec<f64> = r.episode_lengths.iter().map(|&l| l as f64).collect();
            let t = &r.reward_terms;
            format!(
                "{} (obs {}, act {}): {} steps, {} episodes ({} terminated, {} truncated)\n\
                 mean episode return {:.2}, mean length {:.1}, mean torso x displacement {:.3} m\n\
                 mean reward terms per step: alive {:.4}, progress {:.4}, electricity {:.4}, joints_at_limit {:.4}\n\
                 {:.0} steps/s\n",
                r.env.as_str(),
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
    out.write_all(text.as_bytes()).map_err(|e| format!("writing output: {e}"))
}

/// Options of `adapref figures`.
#[derive(Debug, Clone, clap::Args)]
pub struct FiguresArgs {
    /// Folder of the frames and runs (default `data`, or `data/quick` with `--rerun quick`).
    #[arg(long)]
    pub data_dir: Option<PathBuf>,
    /// Folder for the figures and tables (default `figures`, or `figures/quick` with
    /// `--rerun quick`).
    #[arg(long)]
    pub figure_dir: Option<PathBuf>,
    /// First (re)compute the runs behind the figures, RLHF then language: `quick` (2 seeds ×
    /// 20k steps, and the tiny language model; minutes), `reduced` (the committed runs: 1M
    /// steps, 3 seeds, and the default language model; hours) or `paper` (3M steps, 10 seeds;
    /// days). Finished runs are skipped and interrupted ones resume.
    #[arg(long, value_enum)]
    pub rerun: Option<crate::rlhf::plan::Scale>,
    /// Runs at once for `--rerun`.
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
    /// Exit non-zero when a figure could not be drawn for want of data.
    #[arg(long)]
    pub strict: bool,
}

impl Default for FiguresArgs {
    fn default() -> Self {
        FiguresArgs { data_dir: None, figure_dir: None, rerun: None, jobs: 2, strict: false }
    }
}

/// Runs `adapref figures`.
pub fn run_figures(args: &FiguresArgs) -> Result<(), String> {
    use crate::rlhf::plan::{Scale, figure_runs};
    let quick = args.rerun == Some(Scale::Quick);
    let out = Outputs {
        data_dir: args.data_dir.clone().unwrap_or_else(|| if quick { "data/quick" } else { "data" }.into()),
        figure_dir: args
            .figure_dir
            .clone()
            .unwrap_or_else(|| if quick { "figures/quick" } else { "figures" }.into()),
    };
    if let Some(scale) = args.rerun {
        let mut pending = vec![];
        let planned = figure_runs(scale);
        for r in &planned {
            let dir = out.data_dir.join("rlhf").join(r.set).join(&r.name);
            if crate::store::is_done(&dir) {
                continue;
            }
            let text = toml::to_string(&r.config).expect("config serialises");
            crate::store::write_atomic(&dir.join(file::CONFIG), text.as_bytes())
                .map_err(|e| e.to_string())?;
            pending.push((format!("{}/{}", r.set, r.name), dir));
        }
        eprintln!(
            "--rerun {scale:?}: {} runs, {} done, {} to run, {} at a time (logs in each run's log.txt)",
            planned.len(),
            planned.len() - pending.len(),
            pending.len(),
            args.jobs.max(1)
        );
        let exe = std::env::current_exe().map_err(|e| e.to_string())?;
        run_pool(&exe, pending, args.jobs)?;
        lang::dpo_study(scale, &out.data_dir.join("lang/runs"), args.jobs, false)?;
    }
    let missing = print_outcomes(regenerate(&out).map_err(|e| e.to_string())?).len();
    if missing > 0 {
        eprintln!("{missing} figure(s) not drawn for want of data");
        if args.strict {
            return Err(format!("--strict: {missing} figure(s) missing"));
        }
    }
    Ok(())
}

/// Entry point of the binary.
pub fn main(args: impl IntoIterator<Item = OsString>) -> ExitCode {
    let cli = Cli::parse_from(args);
    let result = match cli.command.unwrap_or(Command::Figures(FiguresArgs::default())) {
        Command::Figures(a) => run_figures(&a),
        Command::Report(a) => run_report(&a),
        Command::Tau(a) => run_tau(&a, std::io::stdin().lock(), &mut std::io::stdout().lock()),
        Command::Env(a) => run_env(&a, &mut std::io::stdout().lock()),
        Command::Parity(a) => run_parity(&a, &mut std::io::stdout().lock()),
        Command::EnvServer(a) => run_env_server(&a, std::io::stdin().lock(), &mut std::io::stdout().lock()),
        Command::Learnability(a) => run_learnability(&a),
        Command::Ppo(a) => run_ppo(&a),
        Command::Rlhf(a) => run_rlhf(&a),
        Command::Sweep(a) => run_sweep(&a),
        Command::SyntheticPrefs(a) => run_synthetic_prefs(&a),
        Command::CheckPrefs(a) => run_check_prefs(&a),
        Command::Dpo(a) => run_dpo(&a),
        Command::DpoStudy(a) => run_dpo_study(&a),
        Command::Table(a) => crate::rlhf::sweep::write_table(&a.sweep, a.accuracy_fraction)
            .map_err(|e| e.to_string())
            .map(|md| print!("{md}")),
        Command::PpoCurves(a) => {
            let out = Outputs { data_dir: a.data_dir.clone(), figure_dir: a.figure_dir.clone() };
            crate::figures::ppo_curves(&out, Some(&a.runs)).map_err(|e| e.to_string()).map(|r| {
                for f in r.into_iter().flat_map(|r| r.files) {
                    eprintln!("wrote {}", f.display());
                }
            })
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("adapref: error: {message}");
            ExitCode::FAILURE
        }
    }
}
