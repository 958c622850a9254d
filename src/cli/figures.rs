//! The output commands: `adapref figures` (the main job), `adapref report` and
//! `adapref ppo-curves`.

use std::path::PathBuf;

use super::CliError;
use crate::figures::{Outputs, regenerate, regenerate_robotic};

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
pub fn run_report(args: &ReportArgs) -> Result<(), CliError> {
    let out = Outputs { data_dir: args.data_dir.clone(), figure_dir: args.out.join("figures") };
    let missing = print_outcomes(regenerate(&out)?);
    let report = crate::report::reproduction_report(&args.data_dir, "figures")?;
    let index = crate::report::write_index(&args.out, &missing, Some(&report.html()))?;
    eprintln!("wrote {}", index.display());
    Ok(())
}

/// Options of `adapref ppo-curves`.
#[derive(Debug, Clone, clap::Args)]
pub struct PpoCurvesArgs {
    /// Folder of finished run directories (`<env>-s<seed>/`, each with its `done.json`).
    #[arg(long)]
    pub runs: PathBuf,
    /// Folder for the parquet frame.
    #[arg(long, default_value = "data")]
    pub data_dir: PathBuf,
    /// Folder for the figure.
    #[arg(long, default_value = "figures")]
    pub figure_dir: PathBuf,
}

/// Options of `adapref figures`.
#[derive(Debug, Clone, clap::Args)]
pub struct FiguresArgs {
    /// Folder of the frames and runs (default `data`, or `data/quick` with `--rerun quick`). A
    /// finished run of another scale under a planned name is refused: give each scale its own
    /// folder (e.g. `--rerun paper --data-dir data/paper`).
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
    #[arg(long, value_parser = super::ident::<crate::experiments::Scale>())]
    pub rerun: Option<crate::experiments::Scale>,
    /// Compute (with `--rerun`) and draw only the robotic-control runs and figures, not the
    /// language study (whose committed runs are already at 10 seeds, `adapref dpo-study`).
    #[arg(long)]
    pub rlhf_only: bool,
    /// Runs at once for `--rerun`.
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
    /// Exit non-zero when a figure could not be drawn for want of data.
    #[arg(long)]
    pub strict: bool,
}

impl Default for FiguresArgs {
    fn default() -> Self {
        FiguresArgs {
            data_dir: None,
            figure_dir: None,
            rerun: None,
            rlhf_only: false,
            jobs: 2,
            strict: false,
        }
    }
}

/// Runs `adapref figures`.
pub fn run_figures(args: &FiguresArgs) -> Result<(), CliError> {
    use crate::experiments::Scale;
    let quick = args.rerun == Some(Scale::Quick);
    let out = Outputs {
        data_dir: args.data_dir.clone().unwrap_or_else(|| if quick { "data/quick" } else { "data" }.into()),
        figure_dir: args
            .figure_dir
            .clone()
            .unwrap_or_else(|| if quick { "figures/quick" } else { "figures" }.into()),
    };
    if let Some(scale) = args.rerun {
        let (jobs, total) = crate::experiments::figure_jobs(scale, &out.data_dir)?;
        eprintln!(
            "--rerun {scale:?}: {total} runs, {} finished or held by another live process, {} to run, {} at a \
             time (logs in each run's log.txt)",
            total - jobs.len(),
            jobs.len(),
            args.jobs.max(1)
        );
        let exe = super::exe()?;
        super::experiments::pool(&exe, &jobs, args.jobs)?;
        if !args.rlhf_only {
            super::experiments::dpo_study(scale, &out.data_dir.join("lang/runs"), args.jobs, None)?;
        }
    }
    let outcomes = if args.rlhf_only {
        regenerate_robotic(&crate::figures::robotic_outputs(&out))?
    } else {
        regenerate(&out)?
    };
    let mut outcomes = outcomes;
    if args.data_dir.is_none() && args.figure_dir.is_none() && args.rerun.is_none() && !args.rlhf_only {
        // The reproduction report, at the root beside `data/` and `figures/`.
        outcomes.push(crate::report::write_reproduction_report(&out.data_dir, std::path::Path::new("."))?);
    }
    let missing = print_outcomes(outcomes).len();
    if missing > 0 {
        eprintln!("{missing} figure(s) not drawn for want of data");
        if args.strict {
            return Err(CliError::Usage(format!("--strict: {missing} figure(s) missing")));
        }
    }
    Ok(())
}

/// Runs `adapref ppo-curves`.
pub fn run_ppo_curves(a: &PpoCurvesArgs) -> Result<(), CliError> {
    let out = Outputs { data_dir: a.data_dir.clone(), figure_dir: a.figure_dir.clone() };
    super::report_written(crate::figures::ppo_curves(&out, Some(&a.runs))?.into_iter().flat_map(|r| r.files));
    Ok(())
}
