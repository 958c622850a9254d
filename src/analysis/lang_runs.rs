//! The language study's runs: the run directories of `adapref dpo` under one folder (see
//! [`crate::experiments::study_runs`]) and their frames: [`lang_runs_frame`] (one row per run:
//! its loss and hyperparameters, final held-out accuracy and win rate against SFT),
//! [`lang_evals_frame`] (every evaluation) and [`lang_pairs_frame`] (every pair's final margin
//! and τ, with confidence and true preference probability); [`lang_cases_frame`] picks Figure
//! 6's pairs. And the selections the language figures and tables share: a run by its setting,
//! a sweep's settings, the defaults.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::stack::{Tagged, stack};
use crate::lang::LangConfig;
use crate::stats::mean_se;
use crate::store::col::lang as L;
use crate::store::file;
use crate::store::{StoreError, finished_runs, num_column, read_parquet, str_column};

/// One finished language run.
#[derive(Clone, Debug)]
pub struct LangRunMeta {
    /// Its directory.
    pub dir: PathBuf,
    /// Its configuration.
    pub config: LangConfig,
}

impl LangRunMeta {
    fn name(&self) -> String {
        self.dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
    }
}

/// Every finished run (its `done.json` written) under `root`, sorted by name; a missing root
/// is no runs.
pub fn lang_runs(root: &Path) -> Result<Vec<LangRunMeta>, StoreError> {
    if !root.exists() {
        return Ok(vec![]);
    }
    let mut v = vec![];
    for dir in finished_runs(root)? {
        let path = dir.join(file::CONFIG);
        let text =
            std::fs::read_to_string(&path).map_err(|source| StoreError::Io { path: path.clone(), source })?;
        let config = toml::from_str(&text)
            .map_err(|err| StoreError::Invalid { path: path.clone(), message: err.to_string() })?;
        v.push(LangRunMeta { dir, config });
    }
    Ok(v)
}

impl Tagged for LangRunMeta {
    fn dir(&self) -> &Path {
        &self.dir
    }

    /// `run, arm, condition, method, seed, beta, rho0, lr, label_smoothing`.
    fn tags(&self, rows: usize) -> Vec<Column> {
        let c = &self.config;
        vec![
            Column::new("run".into(), vec![self.name(); rows]),
            Column::new("arm".into(), vec![crate::experiments::arm_of(&self.name()).to_string(); rows]),
            Column::new("condition".into(), vec![condition(c).to_string(); rows]),
            Column::new("method".into(), vec![c.loss.method.as_str().to_string(); rows]),
            Column::new("seed".into(), vec![c.seed; rows]),
            Column::new("beta".into(), vec![c.loss.beta; rows]),
            Column::new("rho0".into(), vec![c.loss.adaptive.rho0; rows]),
            Column::new("lr".into(), vec![c.train.lr; rows]),
            Column::new("label_smoothing".into(), vec![c.loss.label_smoothing; rows]),
        ]
    }
}

/// The data condition of a run: [`ONE_BETA`] (every pair labelled with one rationality) or
/// [`MIXED`] (a mixture of annotators, each pair with its own βᵢ).
pub fn condition(c: &LangConfig) -> &'static str {
    if c.data.synthetic.labellers.is_empty() { ONE_BETA } else { MIXED }
}

/// The condition where DPO is correctly specified.
pub const ONE_BETA: &str = "one-beta";

/// The mis-specified condition.
pub const MIXED: &str = "mixed";

/// The tags every row of the language frames carries.
pub const TAGS: [&str; 9] =
    ["run", "arm", "condition", "method", "seed", "beta", "rho0", "lr", "label_smoothing"];

/// The per-split metrics a run's row carries, prefixed `val_` and `test_`.
pub const SPLIT_METRICS: [&str; 19] = [
    L::ACCURACY,
    L::GOLD_ACCURACY,
    L::BAYES_ACCURACY,
    L::MARGIN_MEAN,
    L::WIN_RATE,
    L::WINS,
    L::TIES,
    L::LOSSES,
    L::GOLD,
    L::GOLD_DIFF,
    L::GOLD_DIFF_SE,
    L::VALID_WORDS,
    L::EOS_RATE,
    L::REPEAT_RATE,
    L::KL,
    L::KL_SE,
    L::SFT_VALID_WORDS,
    L::SFT_EOS_RATE,
    L::SFT_REPEAT_RATE,
];

/// Every evaluation of every run, tagged with [`TAGS`].
pub fn lang_evals_frame(runs: &[LangRunMeta]) -> Result<DataFrame, StoreError> {
    stack(runs, file::EVALS, |_, df| Ok(df))
}

/// Every pair of every run (numbers only): `index, split, confidence, p_true, beta_true,
/// margin, tau`.
pub fn lang_pairs_frame(runs: &[LangRunMeta]) -> Result<DataFrame, StoreError> {
    stack(runs, file::PAIRS, |_, df| {
        df.select([L::INDEX, L::SPLIT, L::CONFIDENCE, L::P_TRUE, L::BETA_TRUE, L::MARGIN, L::TAU])
    })
}

/// One row per run: its tags, the last evaluation of each held-out split as `val_<metric>` and
/// `test_<metric>` ([`SPLIT_METRICS`]), and the mean τ of its training pairs. A run without both
/// splits' final evaluations is left out.
pub fn lang_runs_frame(evals: &DataFrame, pairs: &DataFrame) -> PolarsResult<DataFrame> {
    let runs = str_column(evals, "run")?;
    let splits = str_column(evals, L::SPLIT)?;
    let steps = num_column(evals, L::STEP)?;
    let mut first: BTreeMap<&str, usize> = BTreeMap::new();
    let mut last: BTreeMap<(&str, &str), usize> = BTreeMap::new();
    for (i, r) in runs.iter().enumerate() {
        first.entry(r).or_insert(i);
        let e = last.entry((r, splits[i].as_str())).or_insert(i);
        if steps[i] >= steps[*e] {
            *e = i;
        }
    }
    let keys: Vec<&str> = first
        .keys()
        .copied()
        .filter(|r| last.contains_key(&(*r, "val")) && last.contains_key(&(*r, "test")))
        .collect();
    let take =
        |rows: Vec<usize>| IdxCa::from_vec("i".into(), rows.into_iter().map(|i| i as IdxSize).collect());
    let mut out = evals.select(TAGS)?.take(&take(keys.iter().map(|r| first[r]).collect()))?;
    for split in ["val", "test"] {
        let part =
            evals.select(SPLIT_METRICS)?.take(&take(keys.iter().map(|r| last[&(*r, split)]).collect()))?;
        for c in part.columns() {
            let mut c = c.clone();
            c.rename(format!("{split}_{}", c.name()).into());
            out.with_column(c)?;
        }
    }
    let (pr, pt, ps) = (str_column(pairs, "run")?, num_column(pairs, L::TAU)?, str_column(pairs, L::SPLIT)?);
    let tau_mean: Vec<f64> = keys
        .iter()
        .map(|r| {
            let v: Vec<f64> = (0..pr.len())
                .filter(|&i| pr[i] == *r && ps[i] == "train" && !pt[i].is_nan())
                .map(|i| pt[i])
                .collect();
            mean_se(&v).0
        })
        .collect();
    out.with_column(Column::new("train_tau_mean".into(), tau_mean))?;
    Ok(out)
}

/// Rows of the one-β condition whose `(method, β, ρ0)` pass `pred`.
pub fn select_run(df: &DataFrame, pred: impl Fn(&str, f64, f64) -> bool) -> PolarsResult<Vec<usize>> {
    select_in(df, ONE_BETA, pred)
}

/// A sweep's runs: grouped by their setting (the bits of β or ρ0), and the seeds every setting
/// has (a setting is scored over these only, so no setting gains from extra seeds).
pub struct Sweep {
    /// Setting → its rows.
    pub settings: BTreeMap<u64, Vec<usize>>,
    /// The seeds every setting has, sorted.
    pub common: Vec<f64>,
}

impl Sweep {
    /// Groups `rows` by `setting[i]`, with `seed[i]` their seeds.
    pub fn new(rows: &[usize], setting: &[f64], seed: &[f64]) -> Sweep {
        let mut settings: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
        for &i in rows {
            settings.entry(setting[i].to_bits()).or_default().push(i);
        }
        let mut common: Vec<f64> = rows.iter().map(|&i| seed[i]).collect();
        common.sort_by(f64::total_cmp);
        common.dedup();
        common.retain(|x| settings.values().all(|rs| rs.iter().any(|&i| seed[i] == *x)));
        Sweep { settings, common }
    }

    /// `col` over the rows of `rs` whose seed is common.
    pub fn values(&self, rs: &[usize], seed: &[f64], col: &[f64]) -> Vec<f64> {
        rs.iter().filter(|&&i| self.common.contains(&seed[i])).map(|&i| col[i]).collect()
    }

    /// The setting whose mean of `col` over the common seeds is largest, with its rows; `None`
    /// when no setting has a finite score (no common seeds, or nothing measured).
    pub fn best(&self, seed: &[f64], col: &[f64]) -> Option<(f64, &[usize])> {
        let score = |rs: &[usize]| mean_se(&self.values(rs, seed, col)).0;
        self.settings
            .iter()
            .map(|(x, rs)| (score(rs), x, rs))
            .filter(|(s, ..)| s.is_finite())
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, x, rs)| (f64::from_bits(*x), rs.as_slice()))
    }
}

/// Rows of the study's main runs (the defaults and the β and ρ0 sweeps; not the arms,
/// [`crate::experiments::arm_of`]) in `condition` whose `(method, β, ρ0)` pass `pred`.
pub fn select_in(
    df: &DataFrame,
    condition: &str,
    pred: impl Fn(&str, f64, f64) -> bool,
) -> PolarsResult<Vec<usize>> {
    select_arm(df, "main", condition, pred)
}

/// Rows of `arm` in `condition` whose `(method, β, ρ0)` pass `pred`.
pub fn select_arm(
    df: &DataFrame,
    arm: &str,
    condition: &str,
    pred: impl Fn(&str, f64, f64) -> bool,
) -> PolarsResult<Vec<usize>> {
    let (m, b, r) = (str_column(df, "method")?, num_column(df, "beta")?, num_column(df, "rho0")?);
    let cond = str_column(df, "condition")?;
    // A frame saved before the arms existed has no `arm`: all its runs are main.
    let arms = str_column(df, "arm").ok();
    let arm_of = |i: usize| arms.as_ref().map_or("main", |a| a[i].as_str());
    Ok((0..df.height())
        .filter(|&i| arm_of(i) == arm && cond[i] == condition && pred(&m[i], b[i], r[i]))
        .collect())
}

pub fn is_default(method: &str, beta: f64, rho0: f64) -> bool {
    let d = crate::dpo::DpoConfig::default();
    let ada = method.starts_with("ada");
    (beta - d.beta).abs() < 1e-12 && (!ada || (rho0 - d.adaptive.rho0).abs() < 1e-12)
}

/// Figure 6's pairs: the `k` training pairs with the largest and the smallest τ in the Ada-DPO
/// run `ada` (a run directory), with their margins there and in the DPO run `dpo` of the same
/// seed (same split and pairs). Columns: `rank, tau, confidence, p_true, margin_ada,
/// margin_dpo, prompt, chosen, rejected`.
pub fn lang_cases_frame(ada: &Path, dpo: &Path, k: usize) -> Result<DataFrame, StoreError> {
    let (a, _) = read_parquet(&ada.join(file::PAIRS))?;
    let (d, _) = read_parquet(&dpo.join(file::PAIRS))?;
    let pol = |source| StoreError::Polars { path: ada.join(file::PAIRS), source };
    let (ai, at, am) = (
        num_column(&a, L::INDEX).map_err(pol)?,
        num_column(&a, L::TAU).map_err(pol)?,
        num_column(&a, L::MARGIN).map_err(pol)?,
    );
    let asplit = str_column(&a, L::SPLIT).map_err(pol)?;
    let (di, dm) = (num_column(&d, L::INDEX).map_err(pol)?, num_column(&d, L::MARGIN).map_err(pol)?);
    let dpo_margin: BTreeMap<u64, f64> = di.iter().zip(&dm).map(|(i, m)| (*i as u64, *m)).collect();
    let mut train: Vec<usize> =
        (0..a.height()).filter(|&i| asplit[i] == "train" && !at[i].is_nan()).collect();
    train.sort_by(|&x, &y| at[y].total_cmp(&at[x]).then(ai[x].total_cmp(&ai[y])));
    let n = train.len();
    let picked: Vec<(String, usize)> = train[..k.min(n)]
        .iter()
        .enumerate()
        .map(|(r, &i)| (format!("largest τ #{}", r + 1), i))
        .chain(
            train[n.saturating_sub(k)..]
                .iter()
                .rev()
                .enumerate()
                .map(|(r, &i)| (format!("smallest τ #{}", r + 1), i)),
        )
        .collect();
    let text = |col: &str| str_column(&a, col).map_err(pol);
    let (prompt, chosen, rejected) = (text(L::PROMPT)?, text(L::CHOSEN)?, text(L::REJECTED)?);
    let (conf, p) = (num_column(&a, L::CONFIDENCE).map_err(pol)?, num_column(&a, L::P_TRUE).map_err(pol)?);
    df!(
        "rank" => picked.iter().map(|x| x.0.clone()).collect::<Vec<_>>(),
        "tau" => picked.iter().map(|x| at[x.1]).collect::<Vec<_>>(),
        "confidence" => picked.iter().map(|x| conf[x.1] as u32).collect::<Vec<_>>(),
        "p_true" => picked.iter().map(|x| p[x.1]).collect::<Vec<_>>(),
        "margin_ada" => picked.iter().map(|x| am[x.1]).collect::<Vec<_>>(),
        "margin_dpo" => picked.iter().map(|x| dpo_margin.get(&(ai[x.1] as u64)).copied().unwrap_or(f64::NAN)).collect::<Vec<_>>(),
        "prompt" => picked.iter().map(|x| prompt[x.1].clone()).collect::<Vec<_>>(),
        "chosen" => picked.iter().map(|x| chosen[x.1].clone()).collect::<Vec<_>>(),
        "rejected" => picked.iter().map(|x| rejected[x.1].clone()).collect::<Vec<_>>(),
    )
    .map_err(pol)
}
