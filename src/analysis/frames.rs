//! The study's frames, loaded one way for every consumer (the main job, the report, the
//! notebooks): the robotic-control frames ([`RlhfFrames`]) and the language frames
//! ([`LangFrames`]), built from the runs under a data folder and saved there, or read back
//! from the saved files when the runs are absent (as in a fresh clone).

use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::{lang_runs as lang, rlhf_runs as rlhf, select};
use crate::dpo::DpoMethod;
use crate::store::{StoreError, file, provenance, read_parquet, write_derived};

/// The RLHF frames of every run under `<data>/rlhf/<set>/<run>/`, rebuilt from the runs and
/// saved as `<data>/rlhf_{curves,stages,pairs,updates}.parquet` (read back from those files when the
/// run directories are absent).
pub struct RlhfFrames {
    /// [`rlhf::rlhf_curves_frame`].
    pub curves: DataFrame,
    /// [`rlhf::rlhf_stages_frame`].
    pub stages: DataFrame,
    /// [`rlhf::rlhf_pairs_frame`].
    pub pairs: DataFrame,
    /// [`rlhf::rlhf_updates_frame`].
    pub updates: DataFrame,
}

const RLHF_FRAMES: [&str; 4] = ["rlhf_curves", "rlhf_stages", "rlhf_pairs", "rlhf_updates"];

/// `<data_dir>/<name>.parquet`, or an empty frame when it was never saved.
pub fn read_frame(data_dir: &Path, name: &str) -> Result<DataFrame, StoreError> {
    let p = data_dir.join(format!("{name}.parquet"));
    Ok(if p.exists() { read_parquet(&p)?.0 } else { DataFrame::empty() })
}

/// Saves each non-empty frame as `<data_dir>/<name>.parquet` with `prov`; `files` gets them.
pub fn save_frames<'a>(
    data_dir: &Path,
    frames: impl IntoIterator<Item = (&'a mut DataFrame, &'a str)>,
    prov: &serde_json::Value,
    files: &mut Vec<PathBuf>,
) -> Result<(), StoreError> {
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
    /// Builds the frames from the runs under `<data_dir>/rlhf/` and saves them in `data_dir`, or,
    /// when there are no runs, reads the saved ones ([`RlhfFrames::read`]); `files` gets what
    /// was written.
    pub fn load(data_dir: &Path, files: &mut Vec<PathBuf>) -> Result<Self, StoreError> {
        let runs = rlhf::rlhf_runs(&data_dir.join("rlhf"))?;
        if runs.is_empty() {
            return Self::read(data_dir);
        }
        let mut frames = RlhfFrames {
            curves: rlhf::rlhf_curves_frame(&runs)?,
            stages: rlhf::rlhf_stages_frame(&runs)?,
            pairs: rlhf::rlhf_pairs_frame(&runs)?,
            updates: rlhf::rlhf_updates_frame(&runs)?,
        };
        let dirs: Vec<String> = runs.iter().map(|r| format!("{}/{}", r.set, r.dir.display())).collect();
        let dfs = [&mut frames.curves, &mut frames.stages, &mut frames.pairs, &mut frames.updates];
        save_frames(data_dir, dfs.into_iter().zip(RLHF_FRAMES), &provenance("rlhf frames", &dirs), files)?;
        Ok(frames)
    }

    /// Reads the frames the main command saved under `data_dir`, or, when they were never saved
    /// there but `<data_dir>/rlhf/` holds runs, builds and saves them once (as
    /// [`RlhfFrames::load`]) so that later reads are quick.
    pub fn read_or_build(data_dir: impl AsRef<Path>) -> Result<Self, StoreError> {
        let d = data_dir.as_ref();
        if d.join(format!("{}.parquet", RLHF_FRAMES[0])).exists() || !d.join("rlhf").is_dir() {
            return Self::read(d);
        }
        Self::load(d, &mut vec![])
    }

    /// Reads the frames saved under `data_dir` by the main command (nothing is written); a
    /// frame that was never saved is empty.
    pub fn read(data_dir: impl AsRef<Path>) -> Result<Self, StoreError> {
        let d = data_dir.as_ref();
        Ok(RlhfFrames {
            curves: read_frame(d, RLHF_FRAMES[0])?,
            stages: read_frame(d, RLHF_FRAMES[1])?,
            pairs: read_frame(d, RLHF_FRAMES[2])?,
            updates: read_frame(d, RLHF_FRAMES[3])?,
        })
    }
}

/// Whether `frame` has rows of every one of `methods` on `env` in `set` (empty `env`: any task).
pub fn has_all(frame: &DataFrame, set: &str, env: &str, methods: &[&str]) -> bool {
    methods.iter().all(|m| select::has_rows(frame, set, env, m).unwrap_or(false))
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
    pub fn load(data_dir: &Path, files: &mut Vec<PathBuf>) -> Result<Self, StoreError> {
        let root = data_dir.join("lang/runs");
        let runs = lang::lang_runs(&root)?;
        if runs.is_empty() {
            return Self::read(data_dir);
        }
        let evals = lang::lang_evals_frame(&runs)?;
        let pairs = lang::lang_pairs_frame(&runs)?;
        // The seed-0 runs of Ada-DPO and DPO at the default settings, found by their configs.
        let default_run = |method: DpoMethod| {
            runs.iter()
                .find(|r| {
                    let l = &r.config.loss;
                    r.config.seed == 0
                        && lang::condition(&r.config) == lang::ONE_BETA
                        && l.method == method
                        && lang::is_default(method.as_str(), l.beta, l.adaptive.rho0)
                })
                .map(|r| r.dir.clone())
        };
        let cases = match (default_run(DpoMethod::AdaDpo), default_run(DpoMethod::Dpo)) {
            (Some(ada), Some(dpo)) if ada.join(file::PAIRS).exists() && dpo.join(file::PAIRS).exists() => {
                lang::lang_cases_frame(&ada, &dpo, 4)?
            }
            _ => DataFrame::empty(),
        };
        let mut frames = LangFrames {
            runs: lang::lang_runs_frame(&evals, &pairs)
                .map_err(|source| StoreError::Polars { path: root.clone(), source })?,
            evals,
            pairs,
            cases,
        };
        let names: Vec<String> = runs.iter().map(|r| r.dir.display().to_string()).collect();
        let dfs = [&mut frames.runs, &mut frames.evals, &mut frames.pairs, &mut frames.cases];
        save_frames(
            data_dir,
            dfs.into_iter().zip(LANG_FRAMES),
            &provenance("language frames", &names),
            files,
        )?;
        Ok(frames)
    }

    /// Reads the frames saved under `data_dir` (nothing is written); a frame never saved is empty.
    pub fn read(data_dir: impl AsRef<Path>) -> Result<Self, StoreError> {
        let d = data_dir.as_ref();
        Ok(LangFrames {
            runs: read_frame(d, LANG_FRAMES[0])?,
            evals: read_frame(d, LANG_FRAMES[1])?,
            pairs: read_frame(d, LANG_FRAMES[2])?,
            cases: read_frame(d, LANG_FRAMES[3])?,
        })
    }
}

pub fn has_method(runs: &DataFrame, method: &str) -> bool {
    runs.height() > 0 && crate::store::str_column(runs, "method").is_ok_and(|m| m.iter().any(|x| x == method))
}
