//! Staging committed runs again on the current simulator model, beside the old ones.
//!
//! When a robot's model changes (the Ant's ankles, `Sim::BulletAnkles`), the committed runs made on
//! the old model stay in place until their whole set has been rerun: a set is drawn from one model.
//! For every planned run (`figure_runs`) whose committed `config.toml` under
//! `<data>/rlhf/<set>/<name>` names another `ppo.sim`, [`stage_model_rerun`] writes the planned job
//! into `<staging>/<set>/<name>` (its `config.toml` and `job.toml`, run by `adapref job`). The
//! planned config must equal the committed one in everything but `ppo.sim`, so the rerun is the same
//! run on the new model; anything else is refused by name. `bash benches/sim_rerun.sh plan|run|swap`
//! drives it (`examples/plan_sim_rerun.rs` calls this).

use std::path::{Path, PathBuf};

use super::{Job, JobKind, PlannedRun};
use crate::rlhf::RlhfConfig;
use crate::store::{StoreError, file};

/// What [`stage_model_rerun`] found.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Staged {
    /// Runs whose committed run is on another model: their jobs are in the staging folder.
    pub staged: usize,
    /// Runs already committed on their planned model.
    pub current: usize,
    /// Planned runs with no committed run (left to the figure planner).
    pub absent: usize,
}

/// Why a run cannot be staged.
#[derive(Debug, thiserror::Error)]
pub enum ModelRerunError {
    /// A file could not be read or written.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// A committed config does not parse.
    #[error("{path}: {message}")]
    Config {
        /// The config.
        path: PathBuf,
        /// The parser's message.
        message: String,
    },
    /// A committed config differs from its plan in more than `ppo.sim`: a rerun would not be the
    /// same run on a new model.
    #[error("{path}: differs from the planned run in more than `ppo.sim`; not staged")]
    Differs {
        /// The committed config.
        path: PathBuf,
    },
}

/// Stages every run of `runs` whose committed run under `<data>/rlhf/<set>/<name>` was made on
/// another `ppo.sim` (see the module doc). A job already staged is left as it is (its run may
/// be under way), so planning again is idempotent.
///
/// # Errors
/// [`ModelRerunError`] naming the committed config that cannot be read or differs from its plan,
/// or the staging file that cannot be written.
pub fn stage_model_rerun(
    runs: &[PlannedRun],
    data: &Path,
    staging: &Path,
) -> Result<Staged, ModelRerunError> {
    let mut out = Staged::default();
    for run in runs {
        let path = data.join("rlhf").join(run.set.as_str()).join(&run.name).join(file::CONFIG);
        let Ok(text) = std::fs::read_to_string(&path) else {
            out.absent += 1;
            continue;
        };
        let held: RlhfConfig = toml::from_str(&text)
            .map_err(|e| ModelRerunError::Config { path: path.clone(), message: e.to_string() })?;
        if held.ppo.sim == run.config.ppo.sim {
            out.current += 1;
            continue;
        }
        let mut same = held;
        same.ppo.sim = run.config.ppo.sim;
        if same != run.config {
            return Err(ModelRerunError::Differs { path });
        }
        let dir = staging.join(run.set.as_str()).join(&run.name);
        if !dir.join(file::JOB).exists() {
            Job::prepare(format!("{}/{}", run.set, run.name), JobKind::Rlhf, &dir, &run.config)?;
        }
        out.staged += 1;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::{EnvName, Sim};
    use crate::experiments::{Scale, figure_runs};

    fn ant_runs() -> Vec<PlannedRun> {
        figure_runs(Scale::Quick).into_iter().filter(|r| r.config.ppo.env == EnvName::Ant).take(3).collect()
    }

    fn commit(data: &Path, run: &PlannedRun, config: &RlhfConfig) {
        let dir = data.join("rlhf").join(run.set.as_str()).join(&run.name);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(file::CONFIG), toml::to_string(config).unwrap()).unwrap();
    }

    /// A run committed on the first model is staged with its planned config (the same run on
    /// the current model); one committed on the current model and one never committed are not.
    #[test]
    fn only_runs_committed_on_another_model_are_staged() {
        let (data, staging) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
        let runs = ant_runs();
        let mut old = runs[0].config.clone();
        old.ppo.sim = Sim::MotorOnlyAnkles;
        commit(data.path(), &runs[0], &old);
        commit(data.path(), &runs[1], &runs[1].config);
        let got = stage_model_rerun(&runs, data.path(), staging.path()).unwrap();
        assert_eq!(got, Staged { staged: 1, current: 1, absent: 1 });
        let dir = staging.path().join(runs[0].set.as_str()).join(&runs[0].name);
        let staged: RlhfConfig =
            toml::from_str(&std::fs::read_to_string(dir.join(file::CONFIG)).unwrap()).unwrap();
        assert_eq!(staged, runs[0].config);
        assert!(dir.join(file::JOB).exists());
        let again = stage_model_rerun(&runs, data.path(), staging.path()).unwrap();
        assert_eq!(again, got, "planning again changes nothing");
    }

    /// A committed run that differs from its plan in anything but the model is refused by name:
    /// rerunning it would change two things at once.
    #[test]
    fn a_run_differing_in_more_than_the_model_is_refused() {
        let (data, staging) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
        let runs = ant_runs();
        let mut other = runs[0].config.clone();
        other.ppo.sim = Sim::MotorOnlyAnkles;
        other.ppo.learning_rate *= 2.0;
        commit(data.path(), &runs[0], &other);
        let err = stage_model_rerun(&runs[..1], data.path(), staging.path()).unwrap_err();
        assert!(matches!(err, ModelRerunError::Differs { .. }), "{err}");
        assert!(err.to_string().contains(&runs[0].name), "{err}");
        assert!(!staging.path().join(runs[0].set.as_str()).exists(), "nothing staged");
    }
}
