//! One function per paper figure, each from a polars frame saved under `data/`, drawn with
//! plotters to `figures/` as PNG and SVG (Section 3 of the SPEC's figure list).
//!
//! [`regenerate`] rebuilds every figure whose data exists and reports the others as missing;
//! `cargo run --release` calls it.

mod fig1_loss_shape;
pub mod frames;
pub mod lang;
pub mod loop_study;
pub mod parity;
mod ppo_curves;
mod render;
pub mod rlhf;
mod runs_table;
mod sensitivity;
mod session;
mod stats;
mod style;
pub mod summary;
pub mod sweep_table;
pub mod table;
mod trajectory;

use std::path::PathBuf;

use polars::prelude::DataFrame;

pub use crate::store::{commit, provenance};
pub use render::{render_gif, render_png};

pub use fig1_loss_shape::{LossShapeConfig, LossShapePlot, loss_shape_frame, tau_frame};
pub use lang::{ConfidencePlot, CriteriaPlot, Rho0WinPlot};
pub use ppo_curves::{PpoCurvesPlot, ppo_curves_frame};
pub use rlhf::{LearningCurvesPlot, SensitivityPlot, TauAnalysisPlot};
pub use session::Session;
pub use style::{
    ADAPTIVE, BASELINE, FAMILY, Plot, QUADRATIC, method_colour, method_label, register_fonts, render_png_svg,
};
pub use trajectory::{Inline, inline_svg, trajectory_gif};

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
    Ok(Some(FigureReport { name: "PPO learning curves on the true reward (issue 4)", files }))
}

/// The RLHF frames of every run under `<data>/rlhf/<set>/<run>/`, rebuilt from the runs and
/// saved as `<data>/rlhf_{curves,stages,pairs}.parquet` (read back from those files when the
/// run directories are absent).
pub struct RlhfFrames {
    /// [`rlhf::rlhf_curves_frame`].
    pub curves: DataFrame,
    /// [`rlhf::rlhf_stages_frame`].
    pub stages: DataFrame,
    /// [`rlhf::rlhf_pairs_frame`].
    pub pairs: DataFrame,
}

const RLHF_FRAMES: [&str; 3] = ["rlhf_curves", "rlhf_stages", "rlhf_pairs"];

/// `<data_dir>/<name>.parquet`, or an empty frame when it was never saved.
fn read_frame(data_dir: &std::path::Path, name: &str) -> Result<DataFrame, FigureError> {
    let p = data_dir.join(format!("{name}.parquet"));
    Ok(if p.exists() { crate::store::read_parquet(&p)?.0 } else { DataFrame::empty() })
}

/// Saves each non-empty frame as `<data_dir>/<name>.parquet` with `prov`; `files` gets them.
fn save_frames<'a>(
    data_dir: &std::path::Path,
    frames: impl IntoIterator<Item = (&'a mut DataFrame, &'a str)>,
    prov: &serde_json::Value,
    files: &mut Vec<PathBuf>,
) -> Result<(), FigureError> {
    for (df, name) in frames {
        if df.height() > 0 {
            let p = data_dir.join(format!("{name}.parquet"));
            write_derived(df, &p, prov)?;
            files.push(p);
        }
    }
    Ok(())
}

impl RlhfFrames {
    /// Builds (and saves) or loads the frames; `files` gets what was written.
    pub fn load(out: &Outputs, files: &mut Vec<PathBuf>) -> Result<Self, FigureError> {
        let runs = rlhf::rlhf_runs(&out.data_dir.join("rlhf"))?;
        if runs.is_empty() {
            return Self::read(&out.data_dir);
        }
        let mut frames = RlhfFrames {
            curves: rlhf::rlhf_curves_frame(&runs)?,
            stages: rlhf::rlhf_stages_frame(&runs)?,
            pairs: rlhf::rlhf_pairs_frame(&runs)?,
        };
        let dirs: Vec<String> = runs.iter().map(|r| format!("{}/{}", r.set, r.dir.display())).collect();
        let dfs = [&mut frames.curves, &mut frames.stages, &mut frames.pairs];
        save_frames(
            &out.data_dir,
            dfs.into_iter().zip(RLHF_FRAMES),
            &provenance("rlhf frames", &dirs),
            files,
        )?;
        Ok(frames)
    }

    /// Reads the frames saved under `data_dir` by the main command (for notebooks: nothing is
    /// written); a frame that was never saved is empty.
    pub fn read(data_dir: impl AsRef<std::path::Path>) -> Result<Self, FigureError> {
        let d = data_dir.as_ref();
        Ok(RlhfFrames {
            curves: read_frame(d, RLHF_FRAMES[0])?,
            stages: read_frame(d, RLHF_FRAMES[1])?,
            pairs: read_frame(d, RLHF_FRAMES[2])?,
        })
    }
}

/// Whether `frame` has rows of every one of `methods` on `env` in `set` (empty `env`: any task).
fn has_all(frame: &DataFrame, set: &str, env: &str, methods: &[&str]) -> bool {
    methods.iter().all(|m| rlhf::has_rows(frame, set, env, m).unwrap_or(false))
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

fn missing_runs(set: &str, what: &str) -> String {
    format!(
        "RLHF runs under data/rlhf/{set}/ ({what}); make them with `adapref figures --rerun quick|reduced|paper`"
    )
}

/// Figure 2 for one set (`seg1`: the main tables' segment length 1; `seg25`: Appendix D).
pub fn figure2(out: &Outputs, f: &RlhfFrames, set: &str) -> Result<Outcome, FigureError> {
    let name = if set == ExperimentSet::Seg25.as_str() {
        "Figure 2 (segment length 25): learning curves and percentile plots"
    } else {
        "Figure 2: learning curves and percentile plots, Pref vs Ada-Pref"
    };
    if !has_all(&f.curves, set, "", &[Method::Pref.as_str(), Method::AdaPref.as_str()]) {
        return Ok(Outcome::Missing { name, needs: missing_runs(set, "pref and ada-pref") });
    }
    let title = format!("Pref vs Ada-Pref, online RLHF ({set})");
    let plot = LearningCurvesPlot {
        curves: &f.curves,
        set,
        methods: &[Method::Pref.as_str(), Method::AdaPref.as_str()],
        envs: &[],
        title: &title,
    };
    let cols = plot.envs().len().max(1) as u32;
    let files = render_png_svg(
        &out.figure_dir.join(format!("fig2_learning_curves_{set}")),
        (420 * cols, 700),
        &plot,
    )?;
    Ok(Outcome::Wrote(FigureReport { name, files }))
}

/// Figure 4: Ant's τ histogram and preference strength against τ and the learned gap.
pub fn figure4(out: &Outputs, f: &RlhfFrames, env: &str) -> Result<Outcome, FigureError> {
    tau_figure(
        out,
        f,
        env,
        Method::AdaPref.as_str(),
        "Figure 4: τ analysis (histogram, strength vs τ, strength vs gap)",
        "fig4_tau_analysis",
    )
}

fn tau_figure(
    out: &Outputs,
    f: &RlhfFrames,
    env: &str,
    adaptive: &str,
    name: &'static str,
    stem: &str,
) -> Result<Outcome, FigureError> {
    if !has_all(&f.pairs, ExperimentSet::Seg1.as_str(), env, &[Method::Pref.as_str(), adaptive]) {
        return Ok(Outcome::Missing {
            name,
            needs: missing_runs(
                ExperimentSet::Seg1.as_str(),
                &format!("pref and {adaptive} on {env}, with pairs.parquet"),
            ),
        });
    }
    let title = format!(
        "{env}: learned τ and preference strength, {} vs {}",
        method_label(Method::Pref.as_str()),
        method_label(adaptive)
    );
    let plot = TauAnalysisPlot {
        pairs: &f.pairs,
        set: ExperimentSet::Seg1.as_str(),
        env,
        adaptive,
        baseline: Method::Pref.as_str(),
        title: &title,
    };
    let files = render_png_svg(&out.figure_dir.join(format!("{stem}_{env}")), (1260, 440), &plot)?;
    Ok(Outcome::Wrote(FigureReport { name, files }))
}

/// Figure 7: the quadratic variant on Ant, learning curves and τ analysis.
pub fn figure7(out: &Outputs, f: &RlhfFrames, env: &str) -> Result<Vec<Outcome>, FigureError> {
    let name = "Figure 7 (left): Ada-Pref-Quad learning curve and percentile plot";
    let curves = if has_all(
        &f.curves,
        ExperimentSet::Seg1.as_str(),
        env,
        &[Method::Pref.as_str(), Method::AdaPrefQuad.as_str()],
    ) {
        let title = format!("{env}: Pref vs Ada-Pref-Quad");
        let envs = [env];
        let plot = LearningCurvesPlot {
            curves: &f.curves,
            set: ExperimentSet::Seg1.as_str(),
            methods: &[Method::Pref.as_str(), Method::AdaPrefQuad.as_str()],
            envs: &envs,
            title: &title,
        };
        let files =
            render_png_svg(&out.figure_dir.join(format!("fig7_quadratic_curves_{env}")), (620, 700), &plot)?;
        Outcome::Wrote(FigureReport { name, files })
    } else {
        Outcome::Missing {
            name,
            needs: missing_runs(ExperimentSet::Seg1.as_str(), &format!("pref and ada-pref-quad on {env}")),
        }
    };
    let tau = tau_figure(
        out,
        f,
        env,
        Method::AdaPrefQuad.as_str(),
        "Figure 7 (right): Ada-Pref-Quad τ analysis",
        "fig7_quadratic_tau",
    )?;
    Ok(vec![curves, tau])
}

/// Figure 8 (robotic half): Ant's final return against ρ0.
pub fn figure8(out: &Outputs, f: &RlhfFrames, env: &str) -> Result<Outcome, FigureError> {
    let name = "Figure 8 (left): sensitivity to ρ0";
    let plot = SensitivityPlot {
        curves: &f.curves,
        sets: &[ExperimentSet::Seg1.as_str(), ExperimentSet::Rho0.as_str()],
        env,
        title: "Ada-Pref: sensitivity to ρ0",
    };
    let (ada, _) = if f.curves.height() > 0 { plot.points()? } else { (vec![], None) };
    if ada.len() < 2 {
        return Ok(Outcome::Missing {
            name,
            needs: missing_runs(
                ExperimentSet::Rho0.as_str(),
                &format!("ada-pref on {env} at two or more ρ0"),
            ),
        });
    }
    let files =
        render_png_svg(&out.figure_dir.join(format!("fig8_rho0_sensitivity_{env}")), (640, 460), &plot)?;
    Ok(Outcome::Wrote(FigureReport { name, files }))
}

/// Per-set runs tables (final return, accuracy, τ per task and method): markdown in
/// `figures/table_runs_<set>.md`, the frame in `data/table_runs_<set>.parquet`.
pub fn runs_tables(out: &Outputs, f: &RlhfFrames) -> Result<Vec<Outcome>, FigureError> {
    let mut sets = if f.curves.height() > 0 { crate::store::str_column(&f.curves, "set")? } else { vec![] };
    sets.sort();
    sets.dedup();
    let mut v = vec![];
    for set in sets {
        let mut frame = rlhf::runs_table_frame(&f.curves, &f.stages, &set)?;
        let caption = format!(
            "Online RLHF runs in `data/rlhf/{set}/` (the paper's Table 5 hyperparameters{}). {} Loop: `authors` \
             (lagged relabelling, sampled action input, buffer labels: the paper's), `port` (fresh, clipped, env: \
             this port's original loop). Test accuracy: mean over all stages.",
            if set == ExperimentSet::Seg25.as_str() {
                ", chosen for segment length 1, with segments of 25 steps"
            } else {
                ""
            },
            crate::stats::CAPTION,
        );
        let doc = TableDoc::captioned(caption, rlhf::runs_table_table(&frame)?);
        v.push(write_table(
            "Runs table: return, accuracy and τ per task and method",
            out.figure_dir.join(format!("table_runs_{set}.md")),
            &doc,
            Some((
                &mut frame,
                out.data_dir.join(format!("table_runs_{set}.parquet")),
                provenance("runs table", &set),
            )),
        )?);
    }
    Ok(v)
}

/// Tables 1–2 (the two tuning criteria) of every sweep under `<data>/sweeps/`.
pub fn sweep_tables(out: &Outputs) -> Result<Vec<Outcome>, FigureError> {
    let root = out.data_dir.join("sweeps");
    let dirs = if root.is_dir() { crate::store::run_dirs(&root, file::GRID)? } else { vec![] };
    if dirs.is_empty() {
        return Ok(vec![Outcome::Missing {
            name: "Tables 1–2: the two tuning criteria",
            needs: "a sweep under data/sweeps/ (`adapref sweep --env … --out data/sweeps/NAME`)".into(),
        }]);
    }
    let mut v = vec![];
    for dir in dirs {
        let doc = sweep_table::write_sweep_table(&dir, 1.0 / 3.0)?;
        let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        // Its frame is the sweep's own `table.parquet`, written by `write_sweep_table` above.
        let path = out.figure_dir.join(format!("table1_2_{name}.md"));
        v.push(write_table("Tables 1–2: the two tuning criteria (sweep)", path, &doc, None)?);
    }
    Ok(v)
}

/// Trajectory GIFs of the policy saved as `<data>/policies/<env>.json`, or else of the final
/// policy of the `seg1` Ada-Pref run of seed 0 on the task (found by its config, not its name).
pub fn trajectories(out: &Outputs) -> Result<Vec<Outcome>, FigureError> {
    let mut v = vec![];
    let root = out.data_dir.join("rlhf");
    let runs = if root.is_dir() { rlhf::rlhf_runs(&root)? } else { vec![] };
    for env in crate::envs::EnvName::ALL {
        let name = "Trajectory of a trained policy (GIF)";
        let saved = out.data_dir.join("policies").join(format!("{}.json", env.as_str()));
        let run = runs
            .iter()
            .find(|r| {
                r.set == ExperimentSet::Seg1.as_str()
                    && r.config.ppo.env == env
                    && r.config.reward_model.method == Method::AdaPref
                    && r.config.ppo.seed == 0
            })
            .map(|r| r.dir.join(file::POLICY));
        let Some(policy) = std::iter::once(saved.clone()).chain(run).find(|p| p.exists()) else {
            v.push(Outcome::Missing {
                name,
                needs: format!("{} or an RLHF run's policy.json", saved.display()),
            });
            continue;
        };
        let gif = out.figure_dir.join(format!("trajectory_{}.gif", env.as_str()));
        trajectory_gif(env, &policy, &gif)?;
        v.push(Outcome::Wrote(FigureReport { name, files: vec![gif] }));
    }
    Ok(v)
}

/// The language frames of every run under `<data>/lang/runs/<run>/`, rebuilt from the runs and
/// saved as `<data>/lang_{runs,evals,pairs,cases}.parquet` (read back from those files when the
/// run directories are absent, as in a fresh clone).
pub struct LangFrames {
    /// [`lang::lang_runs_frame`].
    pub runs: DataFrame,
    /// [`lang::lang_evals_frame`].
    pub evals: DataFrame,
    /// [`lang::lang_pairs_frame`].
    pub pairs: DataFrame,
    /// [`lang::lang_cases_frame`] of the seed-0 Ada-DPO and DPO runs.
    pub cases: DataFrame,
}

const LANG_FRAMES: [&str; 4] = ["lang_runs", "lang_evals", "lang_pairs", "lang_cases"];

impl LangFrames {
    /// Builds (and saves) or loads the frames; `files` gets what was written.
    pub fn load(out: &Outputs, files: &mut Vec<PathBuf>) -> Result<Self, FigureError> {
        let root = out.data_dir.join("lang/runs");
        let runs = lang::lang_runs(&root)?;
        if runs.is_empty() {
            return Self::read(&out.data_dir);
        }
        let evals = lang::lang_evals_frame(&runs)?;
        let pairs = lang::lang_pairs_frame(&runs)?;
        // The seed-0 runs of Ada-DPO and DPO at the default settings, found by their configs.
        let default_run = |method: DpoMethod| {
            let d = crate::dpo::DpoConfig::default();
            runs.iter()
                .find(|r| {
                    let l = &r.config.loss;
                    r.config.seed == 0
                        && l.method == method
                        && l.beta == d.beta
                        && (method == DpoMethod::Dpo || l.adaptive.rho0 == d.adaptive.rho0)
                })
                .map(|r| r.dir.clone())
        };
        let cases = match (default_run(DpoMethod::AdaDpo), default_run(DpoMethod::Dpo)) {
            (Some(ada), Some(dpo)) if ada.join(file::PAIRS).exists() && dpo.join(file::PAIRS).exists() => {
                lang::lang_cases_frame(&ada, &dpo, 4)?
            }
            _ => DataFrame::empty(),
        };
        let mut frames = LangFrames { runs: lang::lang_runs_frame(&evals, &pairs)?, evals, pairs, cases };
        let names: Vec<String> = runs.iter().map(|r| r.dir.display().to_string()).collect();
        let dfs = [&mut frames.runs, &mut frames.evals, &mut frames.pairs, &mut frames.cases];
        save_frames(
            &out.data_dir,
            dfs.into_iter().zip(LANG_FRAMES),
            &provenance("language frames", &names),
            files,
        )?;
        Ok(frames)
    }

    /// Reads the frames saved under `data_dir` (nothing is written); a frame never saved is empty.
    pub fn read(data_dir: impl AsRef<std::path::Path>) -> Result<Self, FigureError> {
        let d = data_dir.as_ref();
        Ok(LangFrames {
            runs: read_frame(d, LANG_FRAMES[0])?,
            evals: read_frame(d, LANG_FRAMES[1])?,
            pairs: read_frame(d, LANG_FRAMES[2])?,
            cases: read_frame(d, LANG_FRAMES[3])?,
        })
    }
}

fn lang_missing(name: &'static str, what: &str) -> Outcome {
    Outcome::Missing {
        name,
        needs: format!("{what} under data/lang/runs/ (`adapref dpo-study`, then `adapref figures`)"),
    }
}

fn has_method(runs: &DataFrame, method: &str) -> bool {
    runs.height() > 0 && crate::store::str_column(runs, "method").is_ok_and(|m| m.iter().any(|x| x == method))
}

/// Figure 3: DPO and Ada-DPO under the two selection criteria (also as a table).
pub fn figure3(out: &Outputs, l: &LangFrames) -> Result<Outcome, FigureError> {
    let name = "Figure 3: DPO vs Ada-DPO, win rate and accuracy under both criteria";
    if !(has_method(&l.runs, DpoMethod::Dpo.as_str()) && has_method(&l.runs, DpoMethod::AdaDpo.as_str())) {
        return Ok(lang_missing(name, "DPO and Ada-DPO runs"));
    }
    let mut frame = lang::lang_criteria_frame(&l.runs)?;
    let plot = CriteriaPlot {
        criteria: &frame,
        title: "Language: the two selection criteria (synthetic summarisation)",
    };
    let mut files = render_png_svg(&out.figure_dir.join("fig3_criteria_language"), (980, 460), &plot)?;
    let caption = "Selection criteria over the seed-0 runs of `data/lang/runs/` (DPO over β, Ada-DPO over ρ0 at \
         β = 0.1): the run with the best win rate against SFT and its accuracy, and the run with the best \
         held-out accuracy and its win rate.";
    let doc = TableDoc::captioned(caption, lang::lang_criteria_table(&frame)?);
    files.extend(table_files(
        out.figure_dir.join("table_criteria_language.md"),
        &doc,
        Some((
            &mut frame,
            out.data_dir.join("table_criteria_language.parquet"),
            provenance("language criteria", &"seed 0"),
        )),
    )?);
    Ok(Outcome::Wrote(FigureReport { name, files }))
}

/// Figure 5: Ada-DPO's τ histogram and mean τ per confidence level.
pub fn figure5(out: &Outputs, l: &LangFrames) -> Result<Outcome, FigureError> {
    let name = "Figure 5: summarization τ histogram and confidence vs τ";
    if !has_method(&l.runs, DpoMethod::AdaDpo.as_str()) {
        return Ok(lang_missing(name, "Ada-DPO runs"));
    }
    let plot = ConfidencePlot {
        pairs: &l.pairs,
        method: DpoMethod::AdaDpo.as_str(),
        title: "Ada-DPO: τ and the labellers' confidence",
    };
    let files = render_png_svg(&out.figure_dir.join("fig5_tau_confidence_language"), (980, 440), &plot)?;
    Ok(Outcome::Wrote(FigureReport { name, files }))
}

/// Figure 6: the pairs with the largest and smallest τ, with their DPO and Ada-DPO margins.
pub fn figure6(out: &Outputs, l: &LangFrames) -> Result<Outcome, FigureError> {
    let name = "Figure 6: case study of the largest and smallest τ";
    if l.cases.height() == 0 {
        return Ok(lang_missing(name, "the seed-0 runs ada-dpo-s0 and dpo-s0"));
    }
    let caption = "Training pairs of `ada-dpo-s0` with the largest and smallest τ (at each pair's last step), with \
         the implicit reward margin βh of the final policy under Ada-DPO and under DPO (`dpo-s0`, same \
         split).";
    let doc = TableDoc::captioned(caption, lang::lang_cases_table(&l.cases)?);
    write_table(name, out.figure_dir.join("fig6_case_study_language.md"), &doc, None)
}

/// Figure 8 (right): Ada-DPO's win rate against ρ0.
pub fn figure8_language(out: &Outputs, l: &LangFrames) -> Result<Outcome, FigureError> {
    let name = "Figure 8 (right): summarization win rate against ρ0";
    let plot = Rho0WinPlot { runs: &l.runs, title: "Ada-DPO: sensitivity to ρ0 (language)" };
    let (pts, _) =
        if has_method(&l.runs, DpoMethod::AdaDpo.as_str()) { plot.points()? } else { (vec![], None) };
    if pts.len() < 2 {
        return Ok(lang_missing(name, "seed-0 Ada-DPO runs at two or more ρ0"));
    }
    let files = render_png_svg(&out.figure_dir.join("fig8_rho0_sensitivity_language"), (900, 420), &plot)?;
    Ok(Outcome::Wrote(FigureReport { name, files }))
}

/// The language methods table: every loss at the defaults over seeds.
pub fn lang_methods_table(out: &Outputs, l: &LangFrames) -> Result<Outcome, FigureError> {
    let name = "Language table: accuracy and win rate per loss";
    if l.runs.height() == 0 {
        return Ok(lang_missing(name, "runs of the DPO family"));
    }
    let mut frame = lang::lang_methods_table_frame(&l.runs)?;
    let caption = "The DPO family on the synthetic summarisation task (`data/lang/runs/`, default config: β = 0.1, \
         τ0 = 0.1, ρ0 = 0.1, 5 Newton steps). Held-out accuracy: share of the 400 held-out pairs with \
         implicit reward margin > 0; win rate: one sampled response per held-out prompt against the SFT \
         model's, judged by the gold reward, ties as ½. Mean ± s.e. over seeds.";
    let doc = TableDoc::captioned(caption, lang::lang_methods_table(&frame)?);
    write_table(
        name,
        out.figure_dir.join("table_lang_methods.md"),
        &doc,
        Some((
            &mut frame,
            out.data_dir.join("table_lang_methods.parquet"),
            provenance("language table", &"defaults"),
        )),
    )
}

/// Regenerates every figure and table in paper order from the frames and runs under `data/`;
/// a figure whose data is missing is reported as [`Outcome::Missing`], never drawn.
pub fn regenerate(out: &Outputs) -> Result<Vec<Outcome>, FigureError> {
    let mut v = vec![Outcome::Wrote(figure1(out, &LossShapeConfig::default())?)];
    let mut frame_files = vec![];
    let f = RlhfFrames::load(out, &mut frame_files)?;
    if !frame_files.is_empty() {
        v.push(Outcome::Wrote(FigureReport {
            name: "RLHF frames (curves, stages, pairs)",
            files: frame_files,
        }));
    }
    v.push(figure2(out, &f, ExperimentSet::Seg1.as_str())?);
    v.push(figure2(out, &f, ExperimentSet::Seg25.as_str())?);
    let mut lang_files = vec![];
    let l = LangFrames::load(out, &mut lang_files)?;
    if !lang_files.is_empty() {
        v.push(Outcome::Wrote(FigureReport {
            name: "Language frames (runs, evaluations, pairs, case study)",
            files: lang_files,
        }));
    }
    v.push(figure3(out, &l)?);
    v.push(figure4(out, &f, "ant")?);
    v.push(figure5(out, &l)?);
    v.push(figure6(out, &l)?);
    v.extend(figure7(out, &f, "ant")?);
    v.push(figure8(out, &f, "ant")?);
    v.push(figure8_language(out, &l)?);
    v.push(lang_methods_table(out, &l)?);
    v.extend(sweep_tables(out)?);
    v.extend(runs_tables(out, &f)?);
    v.extend(loop_study::loop_tables(out)?);
    v.extend(trajectories(out)?);
    if let Some(r) = ppo_curves(out, None)? {
        v.push(Outcome::Wrote(r));
    }
    Ok(v)
}
