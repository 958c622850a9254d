//! Experiments: what to run for the paper's tables and figures, and running it. A floor above
//! training ([`crate::rlhf`], [`crate::lang`]) and below the figures that read the results.
//!
//! - [`Scale`]: the same study at three budgets (quick, reduced, the paper's).
//! - [`figure_runs`]: the robotic-control runs behind Figures 2, 4, 7, 8.
//! - [`study_runs`]: the language study's runs (every loss × seeds, the β and ρ0 sweeps).
//! - [`sweep`]: a grid of reward-model settings × seeds as idempotent jobs and the paper's two
//!   tuning criteria over its results (the table is drawn a floor above, `figures::tables::sweep`).
//! - [`jobs`]: a typed [`Job`] (run directory + command), a local process pool, shell lines.
//! - [`model_rerun`]: committed runs staged again on the current simulator model, beside the old
//!   ones until their set is complete.
//! - [`restate`]: one-off corrections of committed runs' metadata (the quadratic runs' stated
//!   regulariser, the first simulator model of the Ant runs), rewriting no number.

mod figure_runs;
pub mod jobs;
mod lang_study;
pub mod model_rerun;
pub mod restate;
mod scale;
pub mod sweep;

pub use figure_runs::{PlannedRun, figure_runs};
pub use jobs::{
    Job, JobKind, JobsError, PlanFormat, figure_jobs, lang_study_jobs, print_plan, run_pool, shell_quote,
    slurm_script,
};
pub use lang_study::{
    ARMS, BASELINE_BETAS, BETAS, EPSILONS, LRS, LangRun, METHODS, RHO0S, StudyConfig, TAU_MAX_BETA, arm_of,
    study_runs, study_seeds, tiny,
};
pub use scale::{ExperimentSet, Scale};
