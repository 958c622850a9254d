//! One function per paper figure, each from a polars frame saved under `data/`, drawn with
//! plotters to `figures/` as PNG and SVG (Section 3 of the SPEC's figure list), and the study's
//! tables written as markdown and HTML ([`tables`]). What is drawn is computed one floor down,
//! in [`crate::analysis`]: this floor plots, styles, renders and writes.
//!
//! [`regenerate`] rebuilds every figure whose data exists and reports the others as missing;
//! `cargo run --release` calls it.

pub mod cells;
mod fig1_loss_shape;
mod fig2_curves;
mod fig3_criteria;
mod fig4_tau;
mod fig5_confidence;
mod fig6_cases;
mod fig7_quadratic;
mod fig8_rho0;
mod fig_frontier;
mod frontier;
mod lang;
mod lang_criteria;
pub mod learning_parity;
pub mod loop_study;
mod missing;
pub mod parity;
mod ppo_curves;
mod render;
mod rlhf;
mod sensitivity;
mod session;
mod style;
pub mod table;
pub mod tables;
mod tau_control;
mod trajectory;

use std::path::PathBuf;

use polars::prelude::DataFrame;

pub use crate::store::{commit, provenance};
pub use render::{render_gif, render_png, render_rgb};

pub use fig_frontier::figure_frontier;
pub use fig1_loss_shape::{LossShapeConfig, LossShapePlot, loss_shape_frame, tau_frame};
pub use fig2_curves::figure2;
pub use fig3_criteria::figure3;
pub use fig4_tau::figure4;
pub use fig5_confidence::{figure5, figure5_mixed};
pub use fig6_cases::figure6;
pub use fig7_quadratic::figure7;
pub use fig8_rho0::{figure8, figure8_language};
pub use frontier::FrontierPlot;
pub use lang::{ConfidenceLevel, ConfidencePlot, Rho0Points, Rho0WinPlot};
pub use lang_criteria::CriteriaPlot;
use missing::{lang_missing, missing_runs};
pub use ppo_curves::PpoCurvesPlot;
pub use rlhf::{LearningCurvesPlot, TauAnalysisPlot};
pub use sensitivity::{SensitivityPlot, SensitivityPoints};
pub use session::Session;
pub use style::{
    ADAPTIVE, BASELINE, FAMILY, Plot, QUADRATIC, method_colour, method_label, register_fonts, render_png_svg,
};
pub use tables::{
    lang_methods_table, lang_mixed_table, lang_paired_table, paper_tables, peer_tables, reward_signal_tables,
    runs_tables, signal_across_sets_tables, sweep_tables, tau_claims_tables,
};
pub use tau_control::RationalityPlot;
pub use trajectory::trajectories;
pub use trajectory::{Inline, inline_svg, trajectory_gif};

use crate::analysis::{LangFrames, RlhfFrames, has_all, has_method, ppo_curves_frame};
use crate::dpo::DpoMethod;
use crate::experiments::ExperimentSet;
use crate::rlhf::Method;
use crate::store::file;
use crate::store::{StoreError, write_derived};
use table::TableDoc;

/// Where the figures and their frames go.
#[derive(Clone, Debug)]
pub struct Outputs {
    /// Folder for parquet frames (`data/`).
    pub data_dir: PathBuf,
    /// Folder for PNG and SVG figures (`figures/`).
    pub figure_dir: PathBuf,
}

impl Default for Outputs {
    fn default() -> Self {
        Outputs { data_dir: PathBuf::from("data"), figure_dir: PathBuf::from("figures") }
    }
}

/// What one figure produced.
#[derive(Clone, Debug)]
pub struct FigureReport {
    /// The paper's figure name.
    pub name: &'static str,
    /// Files written (parquet, PNG, SVG).
    pub files: Vec<PathBuf>,
}

/// A failure of one figure.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// Invalid loss configuration.
    #[error(transparent)]
    Config(#[from] crate::loss::ConfigError),
    /// Writing a result or image failed.
    #[error(transparent)]
    Results(#[from] StoreError),
    /// A frame lacks a column or has the wrong type.
    #[error(transparent)]
    Polars(#[from] polars::prelude::PolarsError),
}

/// What regenerating one figure gave.
#[derive(Clone, Debug)]
pub enum Outcome {
    /// Drawn.
    Wrote(FigureReport),
    /// Not drawn: its data is not under `data/` yet.
    Missing {
        /// The paper's figure name.
        name: &'static str,
        /// What is needed and how to make it.
        needs: String,
    },
}

/// Figure 1: computes the loss-shape frame, saves it and draws it.
pub fn figure1(out: &Outputs, config: &LossShapeConfig) -> Result<FigureReport, FigureError> {
    let mut df = loss_shape_frame(config)?;
    let parquet = out.data_dir.join("fig1_loss_shape.parquet");
    let provenance = provenance("figure1", config);
    write_derived(&mut df, &parquet, &provenance)?;
    let mut files = vec![parquet];
    files.extend(render_png_svg(&out.figure_dir.join("fig1_loss_shape"), (1200, 480), &LossShapePlot(&df))?);
    Ok(FigureReport { name: "Figure 1: loss and gradient vs reward difference", files })
}

/// PPO learning curves: from run directories under `runs` (when given, the frame is rebuilt
/// and saved to `data/ppo_learning_curves.parquet`), else from that saved frame.
pub fn ppo_curves(
    out: &Outputs,
    runs: Option<&std::path::Path>,
) -> Result<Option<FigureReport>, FigureError> {
    let parquet = out.data_dir.join("ppo_learning_curves.parquet");
    let df = match runs {
        Some(dir) => {
            let mut df = ppo_curves_frame(dir)?;
            write_derived(&mut df, &parquet, &provenance("ppo_learning_curves", &dir.display().to_string()))?;
            df
        }
        None if parquet.exists() => crate::store::read_parquet(&parquet)?.0,
        None => return Ok(None),
    };
    let mut files = vec![parquet];
    files.extend(render_png_svg(
        &out.figure_dir.join("ppo_learning_curves"),
        (1100, 420),
        &PpoCurvesPlot(&df),
    )?);
    Ok(Some(FigureReport { name: "PPO learning curves on the true reward", files }))
}

/// Writes a table document as markdown and HTML (and, when given, its frame as parquet) and
/// reports them.
fn write_table(
    name: &'static str,
    md_path: PathBuf,
    doc: &TableDoc,
    frame: Option<(&mut DataFrame, PathBuf, serde_json::Value)>,
) -> Result<Outcome, FigureError> {
    Ok(Outcome::Wrote(FigureReport { name, files: table_files(md_path, doc, frame)? }))
}

/// Writes a table document as markdown and HTML and, when given, its frame; returns the paths.
fn table_files(
    md_path: PathBuf,
    doc: &TableDoc,
    frame: Option<(&mut DataFrame, PathBuf, serde_json::Value)>,
) -> Result<Vec<PathBuf>, FigureError> {
    let mut files = table::write_doc(doc, &md_path)?;
    if let Some((df, path, prov)) = frame {
        write_derived(df, &path, &prov)?;
        files.push(path);
    }
    Ok(files)
}

/// The robotic-control frames ([`RlhfFrames::load`]), with what loading them wrote.
fn rlhf_frames(out: &Outputs, v: &mut Vec<Outcome>) -> Result<RlhfFrames, FigureError> {
    let mut files = vec![];
    let f = RlhfFrames::load(&out.data_dir, &mut files)?;
    if !files.is_empty() {
        v.push(Outcome::Wrote(FigureReport { name: "RLHF frames (curves, stages, pairs, updates)", files }));
    }
    Ok(f)
}

/// The robotic-control tables: the runs table of every set, Tables 1–4 and the quadratic
/// table, the τ claims, and what PPO receives from each reward model, per set and across sets.
fn robotic_tables(out: &Outputs, f: &RlhfFrames) -> Result<Vec<Outcome>, FigureError> {
    let mut v = runs_tables(out, f)?;
    v.extend(paper_tables(out, f)?);
    v.extend(tau_claims_tables(out, f)?);
    v.extend(reward_signal_tables(out, f)?);
    v.extend(signal_across_sets_tables(out, f)?);
    Ok(v)
}

/// Regenerates the robotic-control figures and tables only (Figures 2, 4, 7, 8 and
/// [`robotic_tables`]) from the runs under `<data>/rlhf/`.
pub fn regenerate_robotic(out: &Outputs) -> Result<Vec<Outcome>, FigureError> {
    Ok(robotic(out)?.0)
}

/// [`regenerate_robotic`], and the frames it drew from.
fn robotic(out: &Outputs) -> Result<(Vec<Outcome>, RlhfFrames), FigureError> {
    let mut v = vec![];
    let f = rlhf_frames(out, &mut v)?;
    v.push(figure2(out, &f, ExperimentSet::Seg1.as_str())?);
    v.push(figure2(out, &f, ExperimentSet::Seg25.as_str())?);
    v.push(figure4(out, &f, "ant")?);
    v.extend(figure7(out, &f, "ant")?);
    v.push(figure8(out, &f, "ant")?);
    v.extend(robotic_tables(out, &f)?);
    Ok((v, f))
}

/// The folder under `<data>/` and `<figures>/` that holds the committed paper-scale robotic study.
pub const PAPER_STUDY: &str = "paper";

/// Where the robotic-control study of `out` lives: `out` itself when `<data>/rlhf/` holds runs
/// (a rerun's own folder, e.g. `data/quick`), else the committed paper-scale study, read from
/// `<data>/paper/` and drawn into `<figures>/paper/` (the one generation of robotic results).
pub fn robotic_outputs(out: &Outputs) -> Outputs {
    if out.data_dir.join("rlhf").is_dir() {
        return out.clone();
    }
    Outputs { data_dir: out.data_dir.join(PAPER_STUDY), figure_dir: out.figure_dir.join(PAPER_STUDY) }
}

/// Regenerates every figure and table in paper order from the frames and runs under `data/`
/// (the robotic study from [`robotic_outputs`], the authors' peer runs from `<data>/authors/`
/// beside it); a figure whose data is missing is reported as [`Outcome::Missing`], never drawn.
pub fn regenerate(out: &Outputs) -> Result<Vec<Outcome>, FigureError> {
    let mut v = vec![Outcome::Wrote(figure1(out, &LossShapeConfig::default())?)];
    let mut lang_files = vec![];
    let l = LangFrames::load(&out.data_dir, &mut lang_files)?;
    if !lang_files.is_empty() {
        v.push(Outcome::Wrote(FigureReport {
            name: "Language frames (runs, evaluations, pairs, case study)",
            files: lang_files,
        }));
    }
    v.push(figure3(out, &l)?);
    v.push(figure5(out, &l)?);
    v.push(figure5_mixed(out, &l)?);
    v.push(figure6(out, &l)?);
    v.push(figure8_language(out, &l)?);
    v.push(lang_methods_table(out, &l)?);
    v.push(lang_mixed_table(out, &l)?);
    v.push(figure_frontier(out, &l)?);
    v.push(lang_paired_table(out, &l)?);
    v.extend(tables::lang_arms_tables(out, &l)?);
    v.extend(sweep_tables(out)?);
    let study = robotic_outputs(out);
    let (robotic, frames) = robotic(&study)?;
    v.extend(robotic);
    if study.data_dir != out.data_dir {
        // The authors' own code beside the study, where its peer runs are committed.
        v.extend(peer_tables(&study, &frames, &out.data_dir.join("authors"))?);
    }
    v.extend(loop_study::loop_tables(out)?);
    v.extend(trajectories(out)?);
    if let Some(r) = ppo_curves(out, None)? {
        v.push(Outcome::Wrote(r));
    }
    Ok(v)
}
