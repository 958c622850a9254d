//! The study's analysis: the frames every consumer reads, and the statistics, claims and
//! verdicts computed from them. Nothing here draws or formats; [`crate::figures`] draws what
//! this floor computes and [`crate::report`] words it.
//!
//! - **Frames**, loaded one way ([`RlhfFrames`], [`LangFrames`]): built from the run
//!   directories under a data folder and saved there, or read back from the saved files.
//!   The robotic runs ([`rlhf_runs()`], [`rlhf_curves_frame`], …) and the language runs
//!   ([`lang_runs()`], [`lang_runs_frame`], …) are tagged with what made them and stacked
//!   ([`stack`]).
//! - **Queries** on those frames: rows by set, task and method ([`select()`]), a method's curves
//!   summarised over seeds ([`summarise_curves`]), τ per bin of preference strength
//!   ([`pair_bins`]).
//! - **Claims and verdicts**, one module per claim family, each a frame with the statistic,
//!   its interval, the test's p (Holm-adjusted over the table's family) and the verdict by
//!   [`crate::stats::Verdict`]: the paper's Tables 1–4 and the quadratic table
//!   ([`paper_tables`]), the τ claims of Figure 4 ([`tau_claims`]), what PPO receives from
//!   each reward model ([`reward_signal`], [`signal_across_sets`]), the authors' code beside
//!   ours ([`peer_authors`]), their code on our robot ([`peer_swap`]), the three stacks' reward-model
//!   accuracy ([`peer_accuracy`]) and the reward model on one policy's data from both robots
//!   ([`same_policy`]), the runs table ([`runs_table`]), the language study
//!   ([`lang_methods`], [`lang_criteria`], [`lang_paired`], [`lang_frontier`], [`tau_levels`],
//!   and the study's arms, [`lang_arms`]),
//!   the loop study ([`loop_study`]), PyBullet parity ([`parity`]), PPO's hop rate against
//!   SB3's ([`hop_rate`]), HalfCheetah's level against SB3's ([`cheetah_learning`]) and
//!   Ant's plateau placed in the simulator or the learner ([`ant_placement`]), all read by
//!   [`final_evals`] and compared by [`finals_comparison`]; trained policies moved between the
//!   two simulators ([`policy_transfer`]); and quick run summaries ([`summary`]).

pub mod ant_placement;
pub mod cheetah_learning;
mod curves;
pub mod final_evals;
pub mod finals_comparison;
mod frames;
pub mod hop_rate;
pub mod lang_arms;
pub mod lang_criteria;
pub mod lang_frontier;
pub mod lang_methods;
pub mod lang_paired;
mod lang_runs;
pub mod loop_study;
pub mod model_probe;
pub mod paper_tables;
pub mod parity;
pub mod peer_accuracy;
pub mod peer_authors;
pub mod peer_swap;
pub mod policy_transfer;
mod ppo_curves;
pub mod reward_signal;
mod rlhf_runs;
pub mod runs_table;
pub mod same_policy;
mod select;
pub mod signal_across_sets;
mod stack;
mod stage_windows;
mod strength;
pub mod summary;
pub mod tau_claims;
pub mod tau_levels;

pub use curves::{CurveSummary, EMA_ALPHA, FINAL_EVALS, ema, final_lengths, summarise_curves};
pub use frames::{LangFrames, RlhfFrames, has_all, has_method, read_frame};
pub use lang_criteria::lang_criteria_frame;
pub use lang_frontier::lang_frontier_frame;
pub use lang_methods::lang_methods_table_frame;
pub use lang_paired::lang_paired_frame;
pub use lang_runs::{
    LangRunMeta, MIXED, ONE_BETA, SPLIT_METRICS, Sweep, TAGS, condition, is_default, lang_cases_frame,
    lang_evals_frame, lang_pairs_frame, lang_runs, lang_runs_frame, select_arm, select_in, select_run,
};
pub use ppo_curves::ppo_curves_frame;
pub use rlhf_runs::{
    RunMeta, loop_label, models_by_set, rlhf_curves_frame, rlhf_pairs_frame, rlhf_runs, rlhf_stages_frame,
    rlhf_updates_frame,
};
pub use runs_table::runs_table_frame;
pub use select::{distinct, env_order, has_rows, select};
pub use stack::{Tagged, stack};
pub use strength::{STRENGTH_BINS, StrengthBin, pair_bins};
pub use tau_levels::{TauLevel, confidence_levels, formula_tau, tau_levels};
