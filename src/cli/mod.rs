//! The `adapref` command line: thin callers of the library, one file per family of
//! subcommands.
//!
//! - [`figures`]: `adapref` / `adapref figures` (the main job), `report`, `ppo-curves`.
//! - [`tau`]: the τ explorer. [`envs`]: `env`, `parity`, `env-server`, `learnability`.
//! - [`training`]: `ppo`, `rlhf`, `rm-probe`. [`lang`]: `dpo`, `synthetic-prefs`, `check-prefs`.
//! - [`experiments`]: `sweep`, `table`, `dpo-study`, `job` (the job pool lives in
//!   [`crate::experiments::jobs`]).
//!
//! Every command returns a [`CliError`], printed as `adapref: error: …` with a failing exit.

use std::ffi::OsString;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod envs;
mod error;
mod experiments;
mod figures;
mod lang;
mod tau;
mod training;

pub use envs::{
    EnvArgs, EnvFormat, EnvServerArgs, LearnabilityArgs, ParityArgs, run_env, run_env_server,
    run_learnability, run_parity,
};
pub use error::CliError;
pub use experiments::{
    DpoStudyArgs, JobArgs, SweepArgs, TableArgs, run_dpo_study, run_job, run_sweep, run_table,
};
pub use figures::{FiguresArgs, PpoCurvesArgs, ReportArgs, run_figures, run_ppo_curves, run_report};

pub use lang::{
    CheckPrefsArgs, DpoArgs, JudgeImportArgs, SyntheticPrefsArgs, dpo_config, dpo_progress, run_check_prefs,
    run_dpo, run_judge_import, run_synthetic_prefs,
};
pub use tau::{
    Format, RegularizerArg, SolverArg, TauArgs, format_csv, format_table, parse_reward_diff,
    read_reward_diffs, run_tau,
};
pub use training::{
    CheckpointArgs, PRECEDENCE, PpoArgs, PpoOverrides, Preset, RenamedRlhfFlags, RlhfArgs, RmOverrides,
    RmProbeArgs, run_ppo, run_rlhf, run_rm_probe,
};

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
    #[command(after_help = PRECEDENCE)]
    Ppo(PpoArgs),
    /// Draw PPO learning curves from run directories named `<env>-s<seed>` under `--runs`.
    PpoCurves(PpoCurvesArgs),
    /// Online RLHF: PPO on a reward model learned from synthetic preferences, in the authors' loop
    /// order by default (`--print-config` shows every setting; `--relabel fresh` etc. change it).
    #[command(after_help = PRECEDENCE)]
    Rlhf(RlhfArgs),
    /// Pref's and Ada-Pref's reward models (Table 5) trained from scratch on one fixed policy's
    /// recorded rollouts (`benches/authors/same_policy_rollouts.py`): the same policy on
    /// PyBullet's robot and on ours tells the simulator's data from the gait PPO found on it.
    RmProbe(RmProbeArgs),
    /// A grid of reward-model hyperparameters × seeds as idempotent RLHF jobs: run them on a
    /// local pool, or print them one command per line (`--plan`).
    #[command(after_help = PRECEDENCE)]
    Sweep(SweepArgs),
    /// The paper's two criteria over a sweep: `table.md`, `table.html` and `table.parquet`.
    Table(TableArgs),
    /// Run one planned job: a run directory's `job.toml` (which trainer, on its `config.toml`),
    /// as the local pool and the `--plan` lines do.
    Job(JobArgs),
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
    #[command(after_help = PRECEDENCE)]
    Dpo(DpoArgs),
    /// Every run of the language figures (each loss on several seeds, DPO's β and Ada-DPO's ρ0
    /// sweeps; at the reduced and paper scales also the tuned baselines, learning rates,
    /// noisy-label losses and β = 1 arms) as `adapref dpo` jobs under `--out`; finished runs are
    /// skipped, interrupted ones resume.
    #[command(after_help = PRECEDENCE)]
    DpoStudy(DpoStudyArgs),
    /// Read an external judge's verdicts on a run's `judge_requests.jsonl` (written by `adapref
    /// dpo` on a user's data: the policy's and SFT's samples of held-out prompts, pairwise) and
    /// compute the win rate against SFT per split with its 95% interval.
    JudgeImport(JudgeImportArgs),
}

fn parse_list<T: std::str::FromStr>(s: &str, what: &str) -> Result<Vec<T>, CliError> {
    s.split(',')
        .map(|t| {
            t.trim()
                .parse::<T>()
                .map_err(|_| CliError::Usage(format!("--{what}: '{t}' is not a valid value")))
        })
        .collect()
}

/// A clap value parser for an [`Identity`](crate::ident::Identity): its names are the
/// possible values (listed by `--help`), parsed back to the variant.
fn ident<T: crate::ident::Identity + Clone>() -> impl clap::builder::TypedValueParser<Value = T> {
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(T::all().iter().map(|v| v.as_str()))
        .map(|s| crate::ident::parse::<T>(&s).expect("clap admits only the possible values"))
}

/// This `adapref` executable, which the job pool runs.
fn exe() -> Result<std::path::PathBuf, CliError> {
    std::env::current_exe().map_err(|e| CliError::Usage(format!("cannot locate the adapref executable: {e}")))
}

/// Prints `wrote <file>` for each file a command wrote.
fn report_written(files: impl IntoIterator<Item = std::path::PathBuf>) {
    for f in files {
        eprintln!("wrote {}", f.display());
    }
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
        Command::RmProbe(a) => run_rm_probe(&a),
        Command::Sweep(a) => run_sweep(&a),
        Command::Job(a) => run_job(&a),
        Command::SyntheticPrefs(a) => run_synthetic_prefs(&a),
        Command::CheckPrefs(a) => run_check_prefs(&a),
        Command::Dpo(a) => run_dpo(&a),
        Command::DpoStudy(a) => run_dpo_study(&a),
        Command::JudgeImport(a) => run_judge_import(&a),
        Command::Table(a) => run_table(&a),
        Command::PpoCurves(a) => run_ppo_curves(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("adapref: error: {message}");
            ExitCode::FAILURE
        }
    }
}
