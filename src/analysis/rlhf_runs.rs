//! The robotic-control study's runs: RLHF run directories laid out as `<root>/<set>/<run>/`
//! (each finished, with `done.json`, and holding `config.toml`, `evals.parquet`,
//! `stages.parquet` and optionally `pairs.parquet`), where a set is one experiment (`seg1`,
//! `seg25`, `rho0`, …), and their frames ([`rlhf_curves_frame`], [`rlhf_stages_frame`],
//! [`rlhf_updates_frame`], [`rlhf_pairs_frame`]): long tables with one row per evaluation,
//! stage, PPO update or pair, each tagged with its run's set, task, method, seed and
//! hyperparameters.

use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::stack::{Tagged, stack};
use crate::envs::Sim;
use crate::rlhf::RlhfConfig;
use crate::store::{StoreError, col, file, finished_runs};

/// One run directory and what made it.
#[derive(Clone, Debug)]
pub struct RunMeta {
    /// The experiment (the subfolder of the root).
    pub set: String,
    /// The run's directory.
    pub dir: PathBuf,
    /// Its configuration.
    pub config: RlhfConfig,
}

impl RunMeta {
    fn env(&self) -> String {
        self.config.ppo.env.as_str().to_string()
    }
    fn method(&self) -> String {
        self.config.reward_model.method.as_str().to_string()
    }
}

/// Every finished RLHF run under `root/<set>/<run>/` (its `done.json` written, with
/// `stages.parquet`), sorted by set and name. A missing root is no runs.
pub fn rlhf_runs(root: &Path) -> Result<Vec<RunMeta>, StoreError> {
    if !root.is_dir() {
        return Ok(vec![]);
    }
    let mut sets: Vec<PathBuf> = std::fs::read_dir(root)
        .map_err(|source| StoreError::Io { path: root.into(), source })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    sets.sort();
    let mut out = vec![];
    for set_dir in sets {
        let set = set_dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        for dir in finished_runs(&set_dir)? {
            if !dir.join(file::STAGES).exists() {
                continue;
            }
            let path = dir.join(file::CONFIG);
            let text = std::fs::read_to_string(&path)
                .map_err(|source| StoreError::Io { path: path.clone(), source })?;
            let config = toml::from_str::<RlhfConfig>(&text)
                .map_err(|e| StoreError::Invalid { path: path.clone(), message: e.to_string() })?;
            out.push(RunMeta { set: set.clone(), dir, config });
        }
    }
    Ok(out)
}

/// The simulator models (`ppo.sim`) of the runs of `runs` on the task `env`, per set: `(set,
/// model, runs)` in the order the sets first appear, a set made on two models listed once per
/// model. A set's figures are drawn from one model only once every run of it is on that model;
/// the report states this census so a reader sees which rows are on which model.
pub fn models_by_set(runs: &[RunMeta], env: &str) -> Vec<(String, Sim, usize)> {
    let mut out: Vec<(String, Sim, usize)> = vec![];
    for run in runs.iter().filter(|r| r.env() == env) {
        let sim = run.config.ppo.sim;
        match out.iter_mut().find(|(set, s, _)| *set == run.set && *s == sim) {
            Some(row) => row.2 += 1,
            None => out.push((run.set.clone(), sim, 1)),
        }
    }
    out
}

impl Tagged for RunMeta {
    fn dir(&self) -> &Path {
        &self.dir
    }

    /// `set, env, method, seed, segment_len, rho0, tau0, tau_max, budget, loop`.
    fn tags(&self, rows: usize) -> Vec<Column> {
        let run = self;
        let rm = &run.config.reward_model;
        vec![
            Column::new("set".into(), vec![run.set.clone(); rows]),
            Column::new("env".into(), vec![run.env(); rows]),
            Column::new("method".into(), vec![run.method(); rows]),
            Column::new("seed".into(), vec![run.config.ppo.seed; rows]),
            Column::new("segment_len".into(), vec![rm.segment_len as u32; rows]),
            Column::new("rho0".into(), vec![rm.adaptive.rho0; rows]),
            Column::new("tau0".into(), vec![rm.adaptive.tau0; rows]),
            Column::new("tau_max".into(), vec![rm.adaptive.tau_max; rows]),
            Column::new("budget".into(), vec![run.config.ppo.total_timesteps as u64; rows]),
            Column::new("loop".into(), vec![loop_label(&run.config); rows]),
        ]
    }
}

/// A short name for a run's loop: `authors` (lagged, sampled, buffer: the paper's), `port`
/// (fresh, clipped, env: this port's original loop), or the settings spelled out, with any
/// remedy beyond the paper appended (`+fixed-horizon`, `+standardize`, …).
pub fn loop_label(config: &RlhfConfig) -> String {
    use crate::rlhf::{ActionInput as A, LabelReward as L, Relabel as R, RewardTransform as T};
    let rm = &config.reward_model;
    fn name<V: serde::Serialize>(v: &V) -> String {
        serde_json::to_value(v).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default()
    }
    let mut label = match (rm.relabel, rm.action_input, rm.label_reward) {
        (R::Lagged, A::Sampled, L::Buffer) => "authors".to_string(),
        (R::Fresh, A::Clipped, L::Env) => "port".to_string(),
        _ => format!("{}/{}/{}", name(&rm.relabel), name(&rm.action_input), name(&rm.label_reward)),
    };
    if config.ppo.fixed_horizon {
        label.push_str("+fixed-horizon");
    }
    if rm.transform != T::None {
        label.push('+');
        label.push_str(&name(&rm.transform));
    }
    label
}

/// `set, env, method, seed, segment_len, rho0, tau0, tau_max, budget, timesteps, mean_return,
/// mean_length`: every evaluation (on the true reward) of every run.
pub fn rlhf_curves_frame(runs: &[RunMeta]) -> Result<DataFrame, StoreError> {
    stack(runs, file::EVALS, |_, df| {
        let t = df.column(col::TIMESTEPS)?.cast(&DataType::Float64)?;
        let r = df.column(col::eval::MEAN_RETURN)?.clone();
        let l = df.column(col::eval::MEAN_LENGTH)?.cast(&DataType::Float64)?;
        DataFrame::new_infer_height(vec![
            t.with_name("timesteps".into()),
            r.with_name("mean_return".into()),
            l.with_name("mean_length".into()),
        ])
    })
}

/// The tags and `timesteps, test_accuracy, test_ece, tau_mean, tau_at_min, tau_at_max,
/// test_pairs` and the offset fit `rhat_slope, rhat_intercept, rhat_offset, rhat_live_mean,
/// rhat_terminal_mean, rhat_live_true_mean` (NaN in older runs) of every reward-model stage of
/// every run.
pub fn rlhf_stages_frame(runs: &[RunMeta]) -> Result<DataFrame, StoreError> {
    stack(runs, file::STAGES, |_, df| {
        use col::stage as S;
        let mut cols = vec![df.column(col::TIMESTEPS)?.cast(&DataType::Float64)?];
        for (stored, name) in [
            (S::TEST_ACCURACY, "test_accuracy"),
            (S::TEST_ECE, "test_ece"),
            (S::TAU_MEAN, "tau_mean"),
            (S::TAU_AT_MIN, "tau_at_min"),
            (S::TAU_AT_MAX, "tau_at_max"),
        ] {
            cols.push(df.column(stored)?.clone().with_name(name.into()));
        }
        // Older runs do not record the number of test pairs per stage.
        let pairs = match df.column(col::stage::TEST_PAIRS) {
            Ok(c) => c.cast(&DataType::Float64)?,
            Err(_) => Column::new("p".into(), vec![f64::NAN; df.height()]),
        };
        cols.push(pairs.with_name("test_pairs".into()));
        // Runs made before issue 13 have no offset fit.
        for (stored, name) in [
            (S::SLOPE, "rhat_slope"),
            (S::INTERCEPT, "rhat_intercept"),
            (S::OFFSET, "rhat_offset"),
            (S::LIVE_MEAN, "rhat_live_mean"),
            (S::TERMINAL_MEAN, "rhat_terminal_mean"),
            (S::LIVE_TRUE_MEAN, "rhat_live_true_mean"),
        ] {
            let c = match df.column(stored) {
                Ok(c) => c.cast(&DataType::Float64)?,
                Err(_) => Column::new("x".into(), vec![f64::NAN; df.height()]),
            };
            cols.push(c.with_name(name.into()));
        }
        DataFrame::new_infer_height(cols)
    })
}

/// The tags and `timesteps, value_loss, explained_variance, approx_kl, clipfrac` of every PPO
/// update of every run: what PPO made of each reward model's signal.
pub fn rlhf_updates_frame(runs: &[RunMeta]) -> Result<DataFrame, StoreError> {
    stack(runs, file::UPDATES, |_, df| {
        use col::update as U;
        let mut cols = vec![df.column(col::TIMESTEPS)?.cast(&DataType::Float64)?];
        for (stored, name) in [
            (U::VALUE_LOSS, "value_loss"),
            (U::EXPLAINED_VARIANCE, "explained_variance"),
            (U::APPROX_KL, "approx_kl"),
            (U::CLIPFRAC, "clipfrac"),
        ] {
            cols.push(df.column(stored)?.cast(&DataType::Float64)?.with_name(name.into()));
        }
        DataFrame::new_infer_height(cols)
    })
}

/// The tags and `stage, true_diff, learned_diff, tau, tau_exact` of the last recorded stage of
/// every run that stored pairs: the data of Figures 4 and 7. `tau_exact` is the exact minimiser
/// τ* of the run's adaptive loss at the pair's learned difference
/// ([`crate::loss::AdaptiveLoss::solve_exact`]), beside the `tau` its solver found (NaN for Pref).
pub fn rlhf_pairs_frame(runs: &[RunMeta]) -> Result<DataFrame, StoreError> {
    stack(runs, file::PAIRS, |run, df| {
        use col::rlhf_pair as P;
        let stage = df.column(P::STAGE)?.clone();
        let last = stage.u32()?.max().unwrap_or(0);
        let df = df.filter(&stage.u32()?.equal(last))?;
        // Kept as stored (stage u32, the rest f32): the frame is large.
        let cols = [P::STAGE, P::TRUE_DIFF, P::LEARNED_DIFF, P::TAU].map(|name| df.column(name).cloned());
        let mut cols = cols.into_iter().collect::<PolarsResult<Vec<_>>>()?;
        let loss = run
            .config
            .reward_model
            .adaptive_loss()
            .map_err(|e| PolarsError::ComputeError(format!("{}: {e}", run.dir.display()).into()))?;
        let learned = df.column(P::LEARNED_DIFF)?.f32()?;
        let exact: Vec<f32> = match loss {
            None => vec![f32::NAN; df.height()],
            Some(l) => {
                learned.iter().map(|d| d.map_or(f32::NAN, |d| l.solve_exact(d.into()).tau as f32)).collect()
            }
        };
        cols.push(Column::new("tau_exact".into(), exact));
        DataFrame::new_infer_height(cols)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::EnvName;

    fn run(set: &str, env: EnvName, sim: Sim) -> RunMeta {
        let mut config = RlhfConfig::default();
        config.ppo.env = env;
        config.ppo.sim = sim;
        RunMeta { set: set.into(), dir: PathBuf::from(set), config }
    }

    #[test]
    fn the_model_census_counts_each_sets_runs_per_model_and_task() {
        let runs = [
            run("seg1", EnvName::Ant, Sim::BulletAnkles),
            run("seg1", EnvName::Hopper, Sim::MotorOnlyAnkles),
            run("seg1", EnvName::Ant, Sim::BulletAnkles),
            run("seg1-acc", EnvName::Ant, Sim::MotorOnlyAnkles),
            run("seg1-acc", EnvName::Ant, Sim::BulletAnkles),
            run("seg1-acc", EnvName::Ant, Sim::MotorOnlyAnkles),
        ];
        assert_eq!(
            models_by_set(&runs, "ant"),
            vec![
                ("seg1".to_string(), Sim::BulletAnkles, 2),
                ("seg1-acc".to_string(), Sim::MotorOnlyAnkles, 2),
                ("seg1-acc".to_string(), Sim::BulletAnkles, 1),
            ]
        );
        assert_eq!(models_by_set(&runs, "hopper"), vec![("seg1".to_string(), Sim::MotorOnlyAnkles, 1)]);
        assert!(models_by_set(&runs, "half-cheetah").is_empty());
    }
}
