//! Sweeps: a grid of reward-model hyperparameters × seeds as independent, idempotent jobs, and
//! the paper's two tuning criteria over their results (Section 5.1, Tables 1–2).
//!
//! A sweep directory holds `jobs/<id>/config.toml` for every job; a job is done when its run
//! directory has its completion marker ([`crate::store::is_done`]), and a rerun skips it. Runs are plain
//! `adapref rlhf --config … --out …` commands, so they can run on a local pool or anywhere.

use std::path::{Path, PathBuf};

use polars::prelude::*;
use serde::{Deserialize, Serialize};

use super::jobs::{Job, JobKind};
use crate::rlhf::{Method, RlhfConfig};
use crate::store::{StoreError, f64_column, read_parquet, write_atomic};
use crate::store::{col, file};

/// The grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepGrid {
    /// The base run (task, budget, PPO settings); the grid overrides the reward model.
    pub base: RlhfConfig,
    /// Losses.
    pub methods: Vec<Method>,
    /// Reward-model epochs per stage.
    pub epochs: Vec<usize>,
    /// Learning rates.
    pub lrs: Vec<f32>,
    /// τmax values (Ada methods only).
    pub tau_maxes: Vec<f64>,
    /// ρ0 values (Ada methods only).
    pub rho0s: Vec<f64>,
    /// Seeds.
    pub seeds: Vec<u64>,
}

/// One run of the grid: its id (the run directory's name), hyperparameter label and config.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepRun {
    /// `<method>-e<epochs>-lr<lr>[-tm<τmax>-r<ρ0>]-s<seed>`.
    pub id: String,
    /// The same without the seed: the group whose seeds are averaged.
    pub setting: String,
    /// The run's configuration.
    pub config: RlhfConfig,
}

impl SweepGrid {
    /// The paper's grid on `env` (Appendix C.1): Pref and Ada-Pref, reward-model epochs 1, 3,
    /// 5, learning rates 5e-3, 1e-3, 5e-4, 1e-4 (the paper adds 1e-2 on Hopper), τmax 1, 3, ρ0
    /// 0.1, 0.3, 0.5, seeds 0–9, on the paper preset's run (3M timesteps).
    pub fn paper(env: crate::envs::EnvName) -> Self {
        SweepGrid {
            base: crate::rlhf::presets::paper(
                env,
                Method::Pref,
                crate::rlhf::presets::Criterion::BestReturn,
                0,
            ),
            methods: vec![Method::Pref, Method::AdaPref],
            epochs: vec![1, 3, 5],
            lrs: vec![5e-3, 1e-3, 5e-4, 1e-4],
            tau_maxes: vec![1.0, 3.0],
            rho0s: vec![0.1, 0.3, 0.5],
            seeds: (0..10).collect(),
        }
    }

    /// Every job of the grid (Pref ignores τmax and ρ0, so it is not repeated over them).
    pub fn jobs(&self) -> Vec<SweepRun> {
        let mut out = vec![];
        for &method in &self.methods {
            let ada = method != Method::Pref;
            let tms: Vec<Option<f64>> =
                if ada { self.tau_maxes.iter().map(|&t| Some(t)).collect() } else { vec![None] };
            let rs: Vec<Option<f64>> =
                if ada { self.rho0s.iter().map(|&r| Some(r)).collect() } else { vec![None] };
            for &epochs in &self.epochs {
                for &lr in &self.lrs {
                    for &tm in &tms {
                        for &r in &rs {
                            let mut setting = format!(
                                "{}-e{epochs}-lr{lr}",
                                serde_json::to_value(method).unwrap().as_str().unwrap()
                            );
                            if let (Some(tm), Some(r)) = (tm, r) {
                                setting.push_str(&format!("-tm{tm}-r{r}"));
                            }
                            for &seed in &self.seeds {
                                let mut config = self.base.clone();
                                config.ppo.seed = seed;
                                config.reward_model = config.reward_model.with_method(method);
                                let rm = &mut config.reward_model;
                                rm.epochs = epochs;
                                rm.lr = lr;
                                if let (Some(tm), Some(r)) = (tm, r) {
                                    rm.adaptive.tau_max = tm;
                                    rm.adaptive.rho0 = r;
                                }
                                out.push(SweepRun {
                                    id: format!("{setting}-s{seed}"),
                                    setting: setting.clone(),
                                    config,
                                });
                            }
                        }
                    }
                }
            }
        }
        out
    }
}

/// Writes every job's `config.toml` under `<dir>/jobs/<id>/` (existing ones are kept) and
/// returns `(job, run dir, done)`.
pub fn prepare(dir: &Path, grid: &SweepGrid) -> Result<Vec<(SweepRun, PathBuf, bool)>, StoreError> {
    write_atomic(
        &dir.join(file::GRID),
        serde_json::to_string_pretty(grid).expect("grid serialises").as_bytes(),
    )?;
    let mut out = vec![];
    for job in grid.jobs() {
        let run = dir.join(file::JOBS_DIR).join(&job.id);
        let cfg = run.join(file::CONFIG);
        if !cfg.exists() {
            write_atomic(&cfg, toml::to_string(&job.config).expect("config serialises").as_bytes())?;
        }
        let done = crate::store::is_done(&run);
        out.push((job, run, done));
    }
    Ok(out)
}

/// [`prepare`], keeping the unfinished runs as [`Job`]s of the pool; and the grid's size.
///
/// # Errors
/// A failed write.
pub fn pending_jobs(dir: &Path, grid: &SweepGrid) -> Result<(Vec<Job>, usize), StoreError> {
    let all = prepare(dir, grid)?;
    let total = all.len();
    let jobs = all
        .into_iter()
        .filter(|(_, dir, done)| !done && crate::store::claimed_by(dir).is_none())
        .map(|(run, dir, _)| Job::of(run.id, JobKind::Rlhf, &dir))
        .collect::<Result<_, _>>()?;
    Ok((jobs, total))
}

/// The numeric columns of [`summarise`], after `setting`, `method` and `seeds`.
pub const SWEEP_NUMERIC: [&str; 6] =
    ["return", "final_return", "final_ci_lo", "final_ci_hi", "final_iqm", "accuracy"];

/// Per setting, over its seeds: the paper's return (the maximum of the seed-mean evaluation
/// curve, `return`), the final return (mean of each seed's last 5 evaluations, its mean,
/// Student-t interval and IQM), and the mean reward-model test accuracy over the first
/// `accuracy_fraction` of the budget (the paper averages over the first 1M of 3M steps).
pub fn summarise(dir: &Path, accuracy_fraction: f64) -> Result<DataFrame, StoreError> {
    let grid: SweepGrid = crate::store::read_json(&dir.join(file::GRID), "a sweep grid")?;
    type Curves = Vec<Vec<(f64, f64)>>;
    let mut rows: std::collections::BTreeMap<String, (String, Curves, Vec<f64>)> = Default::default();
    for job in grid.jobs() {
        let run = dir.join(file::JOBS_DIR).join(&job.id);
        if !crate::store::is_done(&run) {
            continue;
        }
        let pol = |path: PathBuf| move |source| StoreError::Polars { path: path.clone(), source };
        let (ev, _) = read_parquet(&run.join(file::EVALS))?;
        let (st, _) = read_parquet(&run.join(file::STAGES))?;
        let ret = f64_column(&ev, col::eval::MEAN_RETURN).map_err(pol(run.clone()))?;
        let ev_t = crate::store::num_column(&ev, col::TIMESTEPS).map_err(pol(run.clone()))?;
        let acc = f64_column(&st, col::stage::TEST_ACCURACY).map_err(pol(run.clone()))?;
        let ts = crate::store::num_column(&st, col::TIMESTEPS).map_err(pol(run.clone()))?;
        let limit = accuracy_fraction * job.config.ppo.total_timesteps as f64;
        // Stages without test pairs (NaN accuracy) carry no information.
        let early: Vec<f64> =
            acc.iter().zip(&ts).filter(|(a, t)| **t <= limit && !a.is_nan()).map(|(a, _)| *a).collect();
        let entry = rows.entry(job.setting.clone()).or_insert_with(|| {
            (
                serde_json::to_value(job.config.reward_model.method).unwrap().as_str().unwrap().to_string(),
                vec![],
                vec![],
            )
        });
        entry.1.push(ev_t.into_iter().zip(ret).collect());
        entry.2.push(if early.is_empty() {
            f64::NAN
        } else {
            early.iter().sum::<f64>() / early.len() as f64
        });
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let (mut setting, mut method, mut seeds) = (vec![], vec![], vec![]);
    let mut num = crate::store::NumColumns::new(SWEEP_NUMERIC);
    for (s, (m, curves, a)) in rows {
        let c: Vec<&[(f64, f64)]> = curves.iter().map(Vec::as_slice).collect();
        let [ret, _, _, fin, lo, hi, iqm] = crate::stats::summarise(&c, None).values();
        setting.push(s);
        method.push(m);
        seeds.push(curves.len() as u32);
        num.push([ret, fin, lo, hi, iqm, mean(&a)]);
    }
    let mut cols = vec![
        Column::new("setting".into(), setting),
        Column::new("method".into(), method),
        Column::new("seeds".into(), seeds),
    ];
    cols.extend(num.into_columns());
    Ok(DataFrame::new_infer_height(cols).expect("equal lengths"))
}

/// One row of a sweep's table.
#[derive(Clone, Debug, PartialEq)]
pub struct CriterionRow {
    /// Loss.
    pub method: String,
    /// 1: best return (its accuracy reported); 2: best accuracy (its return reported).
    pub criterion: u8,
    /// The chosen setting.
    pub setting: String,
    /// Its paper return (maximum of the seed-mean evaluation curve).
    pub ret: f64,
    /// Its final return: mean over seeds of each seed's last 5 evaluations.
    pub final_return: f64,
    /// The 95% Student-t interval of `final_return`.
    pub final_ci: crate::stats::Interval,
    /// The IQM of the seeds' final returns.
    pub final_iqm: f64,
    /// Its mean early reward-model accuracy.
    pub accuracy: f64,
    /// Seeds averaged.
    pub seeds: u32,
}

/// The paper's criteria per method: (1) the setting with the best return and its accuracy,
/// (2) the setting with the best accuracy and its return.
pub fn criteria(summary: &DataFrame) -> Result<Vec<CriterionRow>, PolarsError> {
    let setting: Vec<String> =
        summary.column("setting")?.str()?.iter().flatten().map(str::to_string).collect();
    let method: Vec<String> = summary.column("method")?.str()?.iter().flatten().map(str::to_string).collect();
    let seeds: Vec<u32> = summary.column("seeds")?.u32()?.into_no_null_iter().collect();
    let ret = f64_column(summary, "return")?;
    let acc = f64_column(summary, "accuracy")?;
    let (fin, lo, hi, iqm) = (
        f64_column(summary, "final_return")?,
        f64_column(summary, "final_ci_lo")?,
        f64_column(summary, "final_ci_hi")?,
        f64_column(summary, "final_iqm")?,
    );
    let mut methods = method.clone();
    methods.sort();
    methods.dedup();
    let mut out = vec![];
    for m in methods {
        let idx: Vec<usize> = (0..setting.len()).filter(|&i| method[i] == m).collect();
        let best = |key: &[f64]| *idx.iter().max_by(|&&a, &&b| key[a].total_cmp(&key[b])).expect("non-empty");
        for (c, i) in [(1u8, best(&ret)), (2u8, best(&acc))] {
            out.push(CriterionRow {
                method: m.clone(),
                criterion: c,
                setting: setting[i].clone(),
                ret: ret[i],
                final_return: fin[i],
                final_ci: crate::stats::Interval { lo: lo[i], hi: hi[i] },
                final_iqm: iqm[i],
                accuracy: acc[i],
                seeds: seeds[i],
            });
        }
    }
    Ok(out)
}
