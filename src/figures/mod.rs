//! One function per paper figure, each from a polars frame saved under `data/`, drawn with
//! plotters to `figures/` as PNG and SVG (Section 3 of the SPEC's figure list).
//!
//! [`regenerate`] rebuilds every figure that exists so far; `cargo run --release` calls it.

mod fig1_loss_shape;
mod ppo_curves;
mod style;

use std::path::PathBuf;

pub use fig1_loss_shape::{LossShapeConfig, LossShapePlot, loss_shape_frame};
pub use ppo_curves::{PpoCurvesPlot, ppo_curves_frame};
pub use style::{ADAPTIVE, BASELINE, FAMILY, Plot, register_fonts, render_png_svg};

use crate::results::{ResultsError, write_parquet};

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
    Results(#[from] ResultsError),
}

/// Figure 1: computes the loss-shape frame, saves it and draws it.
pub fn figure1(out: &Outputs, config: &LossShapeConfig) -> Result<FigureReport, FigureError> {
    let mut df = loss_shape_frame(config)?;
    let parquet = out.data_dir.join("fig1_loss_shape.parquet");
    let provenance = provenance("figure1", config);
    write_parquet(&mut df, &parquet, &provenance)?;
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
            write_parquet(&mut df, &parquet, &provenance("ppo_learning_curves", &dir.display().to_string()))?;
            df
        }
        None if parquet.exists() => crate::results::read_parquet(&parquet)?.0,
        None => return Ok(None),
    };
    let mut files = vec![parquet];
    files.extend(render_png_svg(
        &out.figure_dir.join("ppo_learning_curves"),
        (1100, 420),
        &PpoCurvesPlot(&df),
    )?);
    Ok(Some(FigureReport { name: "PPO learning curves on the true reward (issue 4)", files }))
}

/// Regenerates every figure implemented so far, in paper order, then the validation figures
/// whose data frames exist under `data/`.
pub fn regenerate(out: &Outputs) -> Result<Vec<FigureReport>, FigureError> {
    let mut reports = vec![figure1(out, &LossShapeConfig::default())?];
    reports.extend(ppo_curves(out, None)?);
    Ok(reports)
}

/// The provenance stored with a result: what made it, with which config, by which version.
pub fn provenance(what: &str, config: &impl serde::Serialize) -> serde_json::Value {
    serde_json::json!({
        "result": what,
        "config": config,
        "adapref_version": env!("CARGO_PKG_VERSION"),
    })
}
