//! Figures 3, 5, 6 and 8 (right) and the methods table of the language study, from the run
//! directories of `adapref dpo` under one folder (see [`crate::experiments::study_runs`]).
//!
//! Frames: [`lang_runs_frame`] (one row per run: its loss and hyperparameters, final held-out
//! accuracy and win rate against SFT), [`lang_evals_frame`] (every evaluation) and
//! [`lang_pairs_frame`] (every pair's final margin and τ, with confidence and true preference
//! probability); [`lang_cases_frame`] picks Figure 6's pairs.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use polars::prelude::*;

use super::frames::{Tagged, stack};
use super::stats::mean_se;
use super::style::{FAMILY, Plot, method_colour, method_label};
use super::style::{e, legend, mesh, range, tau_histogram, with_footer};
use super::table::{Align, Table};
use crate::dpo::DpoMethod;
use crate::lang::train::LangConfig;
use crate::store::col::lang as L;
use crate::store::file;
use crate::store::{StoreError, finished_runs, num_column, num_columns, read_parquet, str_column};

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

    /// `run, condition, method, seed, beta, rho0`.
    fn tags(&self, rows: usize) -> Vec<Column> {
        let c = &self.config;
        vec![
            Column::new("run".into(), vec![self.name(); rows]),
            Column::new("condition".into(), vec![condition(c).to_string(); rows]),
            Column::new("method".into(), vec![c.loss.method.as_str().to_string(); rows]),
            Column::new("seed".into(), vec![c.seed; rows]),
            Column::new("beta".into(), vec![c.loss.beta; rows]),
            Column::new("rho0".into(), vec![c.loss.adaptive.rho0; rows]),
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

/// The per-split metrics a run's row carries, prefixed `val_` and `test_`.
pub const SPLIT_METRICS: [&str; 17] = [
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
    L::KL,
    L::KL_SE,
    L::SFT_VALID_WORDS,
    L::SFT_EOS_RATE,
];

/// Every evaluation of every run, tagged `run, condition, method, seed, beta, rho0`.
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
    let mut out = evals
        .select(["run", "condition", "method", "seed", "beta", "rho0"])?
        .take(&take(keys.iter().map(|r| first[r]).collect()))?;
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
pub(super) fn select_run(df: &DataFrame, pred: impl Fn(&str, f64, f64) -> bool) -> PolarsResult<Vec<usize>> {
    select_in(df, ONE_BETA, pred)
}

/// A sweep's runs: grouped by their setting (the bits of β or ρ0), and the seeds every setting
/// has (a setting is scored over these only, so no setting gains from extra seeds).
pub(super) struct Sweep {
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

/// Rows of `condition` whose `(method, β, ρ0)` pass `pred`.
pub(super) fn select_in(
    df: &DataFrame,
    condition: &str,
    pred: impl Fn(&str, f64, f64) -> bool,
) -> PolarsResult<Vec<usize>> {
    let (m, b, r) = (str_column(df, "method")?, num_column(df, "beta")?, num_column(df, "rho0")?);
    let cond = str_column(df, "condition")?;
    Ok((0..df.height()).filter(|&i| cond[i] == condition && pred(&m[i], b[i], r[i])).collect())
}

pub(super) fn is_default(method: &str, beta: f64, rho0: f64) -> bool {
    let d = crate::dpo::DpoConfig::default();
    let ada = method.starts_with("ada");
    (beta - d.beta).abs() < 1e-12 && (!ada || (rho0 - d.adaptive.rho0).abs() < 1e-12)
}

/// The methods table's statistics, each a mean over seeds of the run's final test evaluation
/// (`_se`: standard error over seeds).
const TABLE_STATS: [&str; 9] = [
    "accuracy",
    "gold_accuracy",
    "bayes_accuracy",
    "win_rate",
    "gold_diff",
    "kl",
    "valid_words",
    "eos_rate",
    "sft_valid_words",
];

/// Per loss at the default hyperparameters in `condition`: seeds, and on the test split the
/// label accuracy, gold accuracy, Bayes ceiling, win rate against SFT, mean paired gold-reward
/// difference against SFT, KL(π‖πref), valid-word share, EOS rate and SFT's valid-word share
/// (each the mean over seeds, `_se` its standard error over seeds), pooled wins/ties/losses and
/// the mean training τ.
pub fn lang_methods_table_frame(runs: &DataFrame, condition: &str) -> PolarsResult<DataFrame> {
    let rows = select_in(runs, condition, is_default)?;
    let m = str_column(runs, "method")?;
    let keys: Vec<String> = TABLE_STATS.iter().map(|k| format!("test_{k}")).collect();
    let key_refs: Vec<&str> = keys.iter().map(String::as_str).collect();
    let stats = num_columns(runs, &key_refs)?;
    let counts = num_columns(runs, &["test_wins", "test_ties", "test_losses", "train_tau_mean"])?;
    let mut name = vec![];
    let mut seeds = vec![];
    let mut cols: Vec<(Vec<f64>, Vec<f64>)> = vec![(vec![], vec![]); TABLE_STATS.len()];
    let mut wtl: Vec<Vec<f64>> = vec![vec![]; 3];
    let mut tau = vec![];
    for method in crate::experiments::METHODS.map(crate::dpo::DpoMethod::as_str) {
        let r: Vec<usize> = rows.iter().copied().filter(|&i| m[i] == method).collect();
        if r.is_empty() {
            continue;
        }
        name.push(method.to_string());
        seeds.push(r.len() as u32);
        for (k, c) in cols.iter_mut().enumerate() {
            let (mean, se) = mean_se(&r.iter().map(|&i| stats[k][i]).collect::<Vec<_>>());
            c.0.push(mean);
            c.1.push(se);
        }
        for (k, c) in wtl.iter_mut().enumerate() {
            c.push(r.iter().map(|&i| counts[k][i]).sum());
        }
        let t = mean_se(&r.iter().map(|&i| counts[3][i]).collect::<Vec<_>>()).0;
        tau.push(if method.starts_with("ada") { t } else { f64::NAN });
    }
    let mut columns = vec![Column::new("method".into(), name), Column::new("seeds".into(), seeds)];
    for (k, (mean, se)) in TABLE_STATS.iter().zip(cols) {
        columns.push(Column::new((*k).into(), mean));
        columns.push(Column::new(format!("{k}_se").into(), se));
    }
    for (k, c) in ["wins", "ties", "losses"].iter().zip(wtl) {
        columns.push(Column::new((*k).into(), c));
    }
    columns.push(Column::new("train_tau_mean".into(), tau));
    DataFrame::new_infer_height(columns)
}

/// [`lang_methods_table_frame`] as markdown.
pub fn lang_methods_table_markdown(f: &DataFrame) -> PolarsResult<String> {
    Ok(lang_methods_table(f)?.markdown() + "\n")
}

/// `m% ± s` of a share and its standard error.
pub(super) fn pct(m: f64, se: f64) -> String {
    if m.is_nan() { "–".into() } else { format!("{:.1}% ± {:.1}", 100.0 * m, 100.0 * se) }
}

/// [`lang_methods_table_frame`] as a [`Table`].
pub fn lang_methods_table(f: &DataFrame) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let mut t = Table::new(&[
        ("loss", L),
        ("seeds", R),
        ("accuracy (labels)", R),
        ("accuracy (gold)", R),
        ("Bayes ceiling", R),
        ("win rate vs SFT", R),
        ("gold diff vs SFT", R),
        ("KL(π‖πref)", R),
        ("valid words", R),
        ("EOS", R),
        ("mean τ (train)", R),
    ]);
    let m = str_column(f, "method")?;
    let get = |k: &str| num_column(f, k);
    let seeds = get("seeds")?;
    let s: Vec<(Vec<f64>, Vec<f64>)> =
        TABLE_STATS.iter().map(|k| Ok((get(k)?, get(&format!("{k}_se"))?))).collect::<PolarsResult<_>>()?;
    let tau = get("train_tau_mean")?;
    for i in 0..f.height() {
        let p = |k: usize| pct(s[k].0[i], s[k].1[i]);
        t.row(vec![
            method_label(&m[i]).to_string(),
            format!("{}", seeds[i]),
            p(0),
            p(1),
            format!("{:.1}%", 100.0 * s[2].0[i]),
            p(3),
            format!("{:+.3} ± {:.3}", s[4].0[i], s[4].1[i]),
            format!("{:.2} ± {:.2}", s[5].0[i], s[5].1[i]),
            format!("{:.1}% (SFT {:.1}%)", 100.0 * s[6].0[i], 100.0 * s[8].0[i]),
            format!("{:.1}%", 100.0 * s[7].0[i]),
            if tau[i].is_nan() { "–".into() } else { format!("{:.3}", tau[i]) },
        ]);
    }
    Ok(t)
}

pub use super::lang_criteria::{
    CriteriaPlot, lang_criteria_frame, lang_criteria_markdown, lang_criteria_table,
};

/// Figure 5: the Ada-DPO τ histogram over training pairs, and mean τ per confidence level
/// (1 = near-tie … 4 = clear), pooled over the seeds at the default hyperparameters.
pub struct ConfidencePlot<'a> {
    /// A [`lang_pairs_frame`].
    pub pairs: &'a DataFrame,
    /// The adaptive loss (`ada-dpo`).
    pub method: &'a str,
    /// Title.
    pub title: &'a str,
}

/// `(confidence, mean τ, s.e., pairs)` of one confidence level.
pub type ConfidenceLevel = (u32, f64, f64, usize);
/// Ada-DPO's `(ρ0, win rate, accuracy)` points and DPO's `(win rate, accuracy)`.
pub type Rho0Points = (Vec<(f64, f64, f64)>, Option<(f64, f64)>);

impl ConfidencePlot<'_> {
    /// Training-pair τ of the default runs, and `(confidence, mean τ, s.e., pairs)` per level.
    pub fn points(&self) -> PolarsResult<(Vec<f64>, Vec<ConfidenceLevel>)> {
        let rows = select_run(self.pairs, |m, b, r| m == self.method && is_default(m, b, r))?;
        let (tau, conf) = (num_column(self.pairs, "tau")?, num_column(self.pairs, "confidence")?);
        let split = str_column(self.pairs, L::SPLIT)?;
        let rows: Vec<usize> =
            rows.into_iter().filter(|&i| split[i] == "train" && !tau[i].is_nan()).collect();
        let taus: Vec<f64> = rows.iter().map(|&i| tau[i]).collect();
        let levels = (1..=4)
            .map(|c| {
                let v: Vec<f64> =
                    rows.iter().filter(|&&i| conf[i] == f64::from(c)).map(|&i| tau[i]).collect();
                let (m, se) = mean_se(&v);
                (c, m, se, v.len())
            })
            .filter(|p| p.3 > 0)
            .collect();
        Ok((taus, levels))
    }
}

impl Plot for ConfidencePlot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (taus, levels) = self.points().map_err(e)?;
        let (_, control) = super::tau_control::confidence_levels(self.pairs).map_err(e)?;
        let footer = format!(
            "{} training pairs (τ at each pair's last step), pooled over seeds; confidence 1–4 bins |p − ½| of \
             the gold preference probability p at 0.1, 0.2, 0.35. Dashed: the control, τ*(d) of eq. 6 applied to \
             DPO's final margins (τ* is a function of the margin alone). Mean ± 1 s.e.",
            taus.len()
        );
        let body = with_footer(root, self.title, &footer)?;
        let panels = body.split_evenly((1, 2));
        let (t0, t1) = range(taus.iter().copied());
        tau_histogram(&panels[0], &taus, (t0, t1), (t0, t1), &[], self.method)?;
        let as_levels: Vec<super::tau_control::TauLevel> =
            levels.iter().map(|l| (f64::from(l.0), l.1, l.2, l.3)).collect();
        let series: Vec<(&str, RGBColor, bool, &[super::tau_control::TauLevel])> = vec![
            (method_label(self.method), method_colour(self.method), false, &as_levels),
            ("τ* on DPO margins", method_colour(DpoMethod::Dpo.as_str()), true, &control),
        ];
        super::tau_control::draw_levels(
            &panels[1],
            "confidence vs τ",
            "confidence (1 = near tie, 4 = clear)",
            &series,
            &|k| format!("{k}"),
        )
    }
}

/// Figure 8 (right): Ada-DPO's test win rate and accuracy against ρ0 (means over the sweep's
/// seeds, one-β condition), with DPO at the same β over the same seeds.
pub struct Rho0WinPlot<'a> {
    /// A [`lang_runs_frame`].
    pub runs: &'a DataFrame,
    /// Title.
    pub title: &'a str,
}

impl Rho0WinPlot<'_> {
    /// `(ρ0, win rate, accuracy)` of Ada-DPO, and `(win rate, accuracy)` of DPO at the default
    /// β, each a mean over the seeds that every ρ0 has.
    pub fn points(&self) -> PolarsResult<Rho0Points> {
        let beta = crate::dpo::DpoConfig::default().beta;
        let seed = num_column(self.runs, "seed")?;
        let (w, a, r) = (
            num_column(self.runs, "test_win_rate")?,
            num_column(self.runs, "test_accuracy")?,
            num_column(self.runs, "rho0")?,
        );
        let ada =
            select_run(self.runs, |m, b, _| m == DpoMethod::AdaDpo.as_str() && (b - beta).abs() < 1e-12)?;
        let sweep = Sweep::new(&ada, &r, &seed);
        let common = &sweep.common;
        let avg = |rows: &[usize], col: &[f64]| mean_se(&sweep.values(rows, &seed, col)).0;
        let pts: Vec<(f64, f64, f64)> = sweep
            .settings
            .iter()
            .map(|(k, rows)| (f64::from_bits(*k), avg(rows, &w), avg(rows, &a)))
            .collect();
        let dpo_rows =
            select_run(self.runs, |m, b, _| m == DpoMethod::Dpo.as_str() && (b - beta).abs() < 1e-12)?;
        let dpo =
            (!dpo_rows.is_empty() && !common.is_empty()).then(|| (avg(&dpo_rows, &w), avg(&dpo_rows, &a)));
        Ok((pts, dpo))
    }
}

impl Plot for Rho0WinPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (pts, dpo) = self.points().map_err(e)?;
        let body = with_footer(
            root,
            self.title,
            "Test split, means over the sweep's seeds, β = 0.1; dashed: DPO at the same β and seeds. Win rate against the \
             SFT model by the gold reward, ties as ½.",
        )?;
        let panels = body.split_evenly((1, 2));
        for (p, (label, k)) in [("win rate vs SFT", 1usize), ("held-out accuracy", 2)].into_iter().enumerate()
        {
            let val = |q: &(f64, f64, f64)| if k == 1 { q.1 } else { q.2 };
            let base = dpo.map(|d| if k == 1 { d.0 } else { d.1 });
            let (y0, y1) = range(pts.iter().map(val).chain(base));
            let (x0, x1) = range(pts.iter().map(|q| q.0).chain([0.0]));
            let mut chart = ChartBuilder::on(&panels[p])
                .caption(label, (FAMILY, 16))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(56)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(e)?;
            mesh(&mut chart, "ρ0", label)?;
            let c = method_colour(DpoMethod::AdaDpo.as_str());
            chart
                .draw_series(LineSeries::new(pts.iter().map(|q| (q.0, val(q))), c.stroke_width(2)))
                .map_err(e)?
                .label("Ada-DPO")
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 22, y)], c.stroke_width(2)));
            chart.draw_series(pts.iter().map(|q| Circle::new((q.0, val(q)), 5, c.filled()))).map_err(e)?;
            if let Some(b) = base {
                let d = method_colour(DpoMethod::Dpo.as_str());
                chart
                    .draw_series(DashedLineSeries::new([(x0, b), (x1, b)], 6, 4, d.stroke_width(2)))
                    .map_err(e)?
                    .label("DPO")
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 22, y)], d.stroke_width(2)));
            }
            let pos = if k == 1 { SeriesLabelPosition::LowerRight } else { SeriesLabelPosition::UpperRight };
            legend(&mut chart, pos)?;
        }
        Ok(())
    }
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

/// [`lang_cases_frame`] as markdown.
pub fn lang_cases_markdown(f: &DataFrame) -> PolarsResult<String> {
    Ok(lang_cases_table(f)?.markdown() + "\n")
}

/// [`lang_cases_frame`] as a [`Table`].
pub fn lang_cases_table(f: &DataFrame) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let mut t = Table::new(&[
        ("pair", L),
        ("τ (Ada-DPO)", R),
        ("confidence", R),
        ("p(chosen ≻ rejected)", R),
        ("margin Ada-DPO", R),
        ("margin DPO", R),
        ("prompt", L),
        ("chosen", L),
        ("rejected", L),
    ]);
    let (rank, prompt, chosen, rejected) = (
        str_column(f, "rank")?,
        str_column(f, "prompt")?,
        str_column(f, "chosen")?,
        str_column(f, "rejected")?,
    );
    let c: Vec<Vec<f64>> = num_columns(f, &["tau", "confidence", "p_true", "margin_ada", "margin_dpo"])?;
    for i in 0..f.height() {
        t.row(vec![
            rank[i].clone(),
            format!("{:.3}", c[0][i]),
            format!("{}", c[1][i]),
            format!("{:.3}", c[2][i]),
            format!("{:+.3}", c[3][i]),
            format!("{:+.3}", c[4][i]),
            prompt[i].clone(),
            chosen[i].clone(),
            rejected[i].clone(),
        ]);
    }
    Ok(t)
}
