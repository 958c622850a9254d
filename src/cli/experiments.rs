//! The study commands: `adapref sweep` (a grid × seeds on a local pool, or printed as one
//! command per job), `adapref table` and `adapref dpo-study`; the pool's progress display.

use super::CliError;
use std::path::PathBuf;

use super::parse_list;
use crate::experiments::jobs::Finished;
use crate::experiments::{Job, run_pool};

/// Options of `adapref sweep`.
#[derive(Debug, Clone, clap::Args)]
pub struct SweepArgs {
    /// A TOML file of the grid (`--print-config` writes one); flags override it. Without it,
    /// the paper's grid on --env.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Print the whole resolved grid as TOML (it round-trips through --config) and exit.
    #[arg(long)]
    pub print_config: bool,
    /// Task (required without --config).
    #[arg(long, value_parser = super::ident::<crate::envs::EnvName>(), required_unless_present = "config")]
    pub env: Option<crate::envs::EnvName>,
    /// Timesteps per run.
    #[arg(long)]
    pub steps: Option<usize>,
    /// Losses, comma-separated (pref, ada-pref, ada-pref-quad).
    #[arg(long)]
    pub methods: Option<String>,
    /// Reward-model epochs per stage, comma-separated (the paper: 1,3,5).
    #[arg(long)]
    pub rm_epochs: Option<String>,
    /// Reward-model learning rates, comma-separated (the paper: 5e-3,1e-3,5e-4,1e-4; Hopper 1e-2).
    #[arg(long)]
    pub rm_lrs: Option<String>,
    /// τmax values, comma-separated (the paper: 1,3).
    #[arg(long)]
    pub tau_max: Option<String>,
    /// ρ0 values, comma-separated (the paper: 0.1,0.3,0.5).
    #[arg(long)]
    pub rho0: Option<String>,
    /// Seeds, comma-separated.
    #[arg(long)]
    pub seeds: Option<String>,
    /// Renamed `--rm-epochs` (refused).
    #[arg(long = "epochs", hide = true, allow_hyphen_values = true)]
    pub renamed_epochs: Option<String>,
    /// Renamed `--rm-lrs` (refused).
    #[arg(long = "lrs", hide = true, allow_hyphen_values = true)]
    pub renamed_lrs: Option<String>,
    /// Sweep directory (required unless --print-config).
    #[arg(long, required_unless_present = "print_config")]
    pub out: Option<PathBuf>,
    /// Print the pending jobs instead of running them: `--plan` (or `--plan lines`) one command
    /// per line, for `parallel -j N` or any scheduler; `--plan slurm` a Slurm job-array script
    /// (`sbatch`). Gather the results with `adapref table`.
    #[arg(long, num_args = 0..=1, default_missing_value = "lines", value_parser = super::ident::<crate::experiments::PlanFormat>())]
    pub plan: Option<crate::experiments::PlanFormat>,
    /// Jobs run at once on this machine.
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
}

/// A comma-separated list flag, when given.
fn list<T: std::str::FromStr>(v: &Option<String>, what: &str) -> Result<Option<Vec<T>>, CliError> {
    v.as_deref().map(|s| parse_list(s, what)).transpose()
}

/// Runs `adapref sweep`.
pub fn run_sweep(args: &SweepArgs) -> Result<(), CliError> {
    for (given, old, new) in
        [(&args.renamed_epochs, "--epochs", "--rm-epochs"), (&args.renamed_lrs, "--lrs", "--rm-lrs")]
    {
        if given.is_some() {
            return Err(CliError::Usage(format!(
                "{old} was renamed so that no flag means two things: use {new} (the reward model's)"
            )));
        }
    }
    let mut grid: crate::experiments::sweep::SweepGrid = match &args.config {
        Some(p) => super::training::read_config(p)?,
        None => crate::experiments::sweep::SweepGrid::paper(
            args.env.expect("clap requires --env without --config"),
        ),
    };
    if let Some(env) = args.env {
        grid.base.ppo.env = env;
    }
    if let Some(s) = args.steps {
        grid.base.ppo.total_timesteps = s;
    }
    if let Some(m) = &args.methods {
        grid.methods = m
            .split(',')
            .map(|m| {
                m.trim()
                    .parse::<crate::rlhf::Method>()
                    .map_err(|e| CliError::Usage(format!("--methods: {e}")))
            })
            .collect::<Result<_, _>>()?;
    }
    if let Some(v) = list(&args.rm_epochs, "rm-epochs")? {
        grid.epochs = v;
    }
    if let Some(v) = list(&args.rm_lrs, "rm-lrs")? {
        grid.lrs = v;
    }
    if let Some(v) = list(&args.tau_max, "tau-max")? {
        grid.tau_maxes = v;
    }
    if let Some(v) = list(&args.rho0, "rho0")? {
        grid.rho0s = v;
    }
    if let Some(v) = list(&args.seeds, "seeds")? {
        grid.seeds = v;
    }
    if args.print_config {
        return super::training::print_config(&grid);
    }
    let out = args.out.as_ref().ok_or("--out is required")?;
    let (jobs, total) = crate::experiments::sweep::pending_jobs(out, &grid)?;
    let exe = super::exe()?;
    if let Some(format) = args.plan {
        let name = format!("adapref-sweep-{}", grid.base.ppo.env.as_str());
        crate::experiments::print_plan(&exe, &jobs, format, &name);
        return Ok(());
    }
    eprintln!(
        "{total} jobs, {} done, {} to run, {} at a time",
        total - jobs.len(),
        jobs.len(),
        args.jobs.max(1)
    );
    pool(&exe, &jobs, args.jobs)
}

/// Options of `adapref job`.
#[derive(Debug, Clone, clap::Args)]
pub struct JobArgs {
    /// Planned runs' `job.toml` (written beside their `config.toml` by `sweep`, `figures
    /// --rerun`, `dpo-study` and `examples/plan_sim_rerun.rs`). One runs here; several run on the
    /// local pool (as does one with `--parallel`), each as `adapref job <spec>` logging to its
    /// `log.txt`, finished ones (`done.json`) skipped.
    #[arg(required = true)]
    pub specs: Vec<PathBuf>,
    /// Run the specs on the local pool, this many at a time [default with several specs: 1].
    #[arg(long)]
    pub parallel: Option<usize>,
    /// RLHF: write `checkpoint.json` every this many updates (0: never). One spec only.
    #[arg(long, default_value_t = super::training::CHECKPOINT_EVERY)]
    pub checkpoint_every: usize,
    /// RLHF: run the evaluations on a second thread (the numbers are the same either way). One
    /// spec only.
    #[arg(long)]
    pub eval_thread: bool,
}

/// Runs `adapref job`: the typed spec says which trainer runs the directory's config; an RLHF
/// job resumes from its checkpoint when one exists, a language job from its checkpoint folder.
/// Several specs run on the local pool ([`run_pool`]), the unfinished ones only.
pub fn run_job(args: &JobArgs) -> Result<(), CliError> {
    use crate::experiments::JobKind;
    let ([spec], None) = (args.specs.as_slice(), args.parallel) else {
        if args.eval_thread || args.checkpoint_every != super::training::CHECKPOINT_EVERY {
            return Err(CliError::Usage(
                "--eval-thread and --checkpoint-every apply to one spec run here; the pool runs each with the \
                 defaults"
                    .into(),
            ));
        }
        let parallel = args.parallel.unwrap_or(1).max(1);
        let jobs = args.specs.iter().map(|s| Job::read(s)).collect::<Result<Vec<_>, _>>()?;
        let todo: Vec<Job> = jobs.into_iter().filter(|j| !crate::store::is_done(&j.dir)).collect();
        eprintln!("{} of {} jobs to run, {parallel} at a time", todo.len(), args.specs.len());
        return pool(&super::exe()?, &todo, parallel);
    };
    let job = Job::read(spec)?;
    let text = std::fs::read_to_string(job.config())
        .map_err(|e| CliError::Input { path: job.config(), message: e.to_string() })?;
    let bad = |e: toml::de::Error| CliError::Input { path: job.config(), message: e.to_string() };
    match job.kind {
        JobKind::Rlhf => {
            let config: crate::rlhf::RlhfConfig = toml::from_str(&text).map_err(bad)?;
            let checkpoint = super::CheckpointArgs {
                resume: job.resumes(),
                checkpoint_every: args.checkpoint_every,
                eval_thread: args.eval_thread,
            };
            super::training::train_rlhf(&config, &job.dir, &checkpoint)
        }
        JobKind::Dpo => {
            let config: crate::lang::LangConfig = toml::from_str(&text).map_err(bad)?;
            config.validate()?;
            super::lang::train_dpo(&config, &job.dir, "flex")
        }
    }
}

/// Runs `jobs` on the local pool, `parallel` at a time, with a progress line per finished job.
pub(super) fn pool(exe: &std::path::Path, jobs: &[Job], parallel: usize) -> Result<(), CliError> {
    Ok(run_pool(exe, jobs, parallel, progress)?)
}

fn progress(f: Finished<'_>) {
    let done = 30 * f.finished / f.total.max(1);
    eprintln!(
        "[{}{}] {}/{} runs, {:.0} s  {}: {}",
        "#".repeat(done),
        " ".repeat(30 - done),
        f.finished,
        f.total,
        f.seconds,
        f.job.id,
        if f.ok { "done" } else { "FAILED (see its log.txt)" }
    );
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

/// Runs `adapref table`: writes the sweep's `table.md`, `table.html` and `table.parquet`, prints
/// the markdown.
pub fn run_table(args: &TableArgs) -> Result<(), CliError> {
    print!(
        "{}",
        crate::figures::tables::sweep::write_sweep_table(&args.sweep, args.accuracy_fraction)?.markdown()
    );
    Ok(())
}

/// Options of `adapref dpo-study`.
#[derive(Debug, Clone, clap::Args)]
pub struct DpoStudyArgs {
    /// A TOML file of the study's settings (`--print-config` writes one); flags override it.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Print the resolved settings as TOML (they round-trip through --config) and exit.
    #[arg(long)]
    pub print_config: bool,
    /// quick (tiny model, minutes), reduced (5 seeds, 3-seed sweeps) or paper (10 seeds, 5-seed
    /// sweeps, both data conditions: the committed runs, about 45 minutes on 2 cores).
    #[arg(long, value_parser = super::ident::<crate::experiments::Scale>())]
    pub scale: Option<crate::experiments::Scale>,
    /// Runs folder.
    #[arg(long, default_value = "data/lang/runs")]
    pub out: PathBuf,
    /// Runs at a time.
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
    /// Write the unfinished runs' configs and print them instead of running them: `--plan` (or
    /// `--plan lines`) one `adapref job <dir>/job.toml` line per run, `--plan slurm` a Slurm job-array
    /// script. The first run of each seed and data condition trains the SFT reference the others
    /// load: run those first (they are printed first).
    #[arg(long, num_args = 0..=1, default_missing_value = "lines", value_parser = super::ident::<crate::experiments::PlanFormat>())]
    pub plan: Option<crate::experiments::PlanFormat>,
}

/// Runs `adapref dpo-study`.
pub fn run_dpo_study(a: &DpoStudyArgs) -> Result<(), CliError> {
    let mut config: crate::experiments::StudyConfig = match &a.config {
        Some(p) => super::training::read_config(p)?,
        None => crate::experiments::StudyConfig::default(),
    };
    if let Some(s) = a.scale {
        config.scale = s;
    }
    if a.print_config {
        return super::training::print_config(&config);
    }
    dpo_study(config.scale, &a.out, a.jobs, a.plan)
}

/// The language study's unfinished runs at `scale` under `out`, `jobs` at a time (or printed
/// as commands, `plan`): the first run of every SFT reference (seed and data condition), then the rest.
pub(super) fn dpo_study(
    scale: crate::experiments::Scale,
    out: &std::path::Path,
    jobs: usize,
    plan: Option<crate::experiments::PlanFormat>,
) -> Result<(), CliError> {
    let ([first, rest], total) = crate::experiments::lang_study_jobs(scale, out)?;
    let exe = super::exe()?;
    if let Some(format) = plan {
        let all: Vec<Job> = first.iter().chain(&rest).cloned().collect();
        crate::experiments::print_plan(&exe, &all, format, "adapref-dpo-study");
        return Ok(());
    }
    eprintln!("language study: {} of {total} runs to do under {}", first.len() + rest.len(), out.display());
    pool(&exe, &first, jobs)?;
    pool(&exe, &rest, jobs)
}
