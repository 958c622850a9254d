//! Figures 2, 4, 7 and 8 and the runs table of the robotic-control study, from RLHF run
//! directories laid out as `<root>/<set>/<run>/` (each finished, with `done.json`, and holding
//! `config.toml`, `evals.parquet`, `stages.parquet` and optionally `pairs.parquet`), where a set
//! is one experiment (`seg1`, `seg25`, `rho0`, …).
//!
//! The frames ([`rlhf_curves_frame`], [`rlhf_stages_frame`], [`rlhf_updates_frame`],
//! [`rlhf_pairs_frame`]) are long tables with one row per evaluation, stage, PPO update or pair, each tagged with its run's set, task,
//! method, seed and hyperparameters; the plots take those frames.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use polars::prelude::*;

use super::frames::{Tagged, stack};
use super::style::{
    FAMILY, Plot, e, legend, mesh, method_colour, method_label, range, tau_histogram, with_footer,
};
use crate::rlhf::RlhfConfig;
use crate::store::{StoreError, finished_runs, num_column, str_column};
use crate::store::{col, file};

/// EMA weight of the newest point in the paper's smoothed curves.
pub const EMA_ALPHA: f64 = 0.1;
/// Evaluations averaged into a run's final return.
pub const FINAL_EVALS: usize = crate::stats::FINAL_EVALS;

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

/// Each seed's final mean episode length (the mean over its last [`FINAL_EVALS`] evaluations
/// of their mean episode lengths) for `method` on `env` in `set`, by seed.
///
/// # Errors
/// A frame without the expected columns.
pub fn final_lengths(df: &DataFrame, set: &str, env: &str, method: &str) -> PolarsResult<BTreeMap<u64, f64>> {
    let d = select(df, set, env, method)?;
    if d.height() == 0 {
        return Ok(BTreeMap::new());
    }
    let (seeds, t, l) =
        (num_column(&d, "seed")?, num_column(&d, "timesteps")?, num_column(&d, "mean_length")?);
    let mut per_seed: BTreeMap<u64, Vec<(f64, f64)>> = BTreeMap::new();
    for ((&s, &t), &l) in seeds.iter().zip(&t).zip(&l) {
        per_seed.entry(s as u64).or_default().push((t, l));
    }
    Ok(per_seed
        .into_iter()
        .map(|(s, mut pts)| {
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            (s, crate::stats::final_return(&pts, FINAL_EVALS))
        })
        .collect())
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

pub use super::stats::{ema, mean_se};

/// Rows of a frame matching `set`, `env` (either may be empty: any) and `method`.
pub(super) fn select(df: &DataFrame, set: &str, env: &str, method: &str) -> PolarsResult<DataFrame> {
    let mut mask = BooleanChunked::full("m".into(), true, df.height());
    for (col, want) in [("set", set), ("env", env), ("method", method)] {
        if !want.is_empty() {
            mask = &mask & &df.column(col)?.str()?.equal(want);
        }
    }
    df.filter(&mask)
}

/// Whether a frame has rows of `method` on `env` in `set` (empty `env`: any task).
pub fn has_rows(df: &DataFrame, set: &str, env: &str, method: &str) -> PolarsResult<bool> {
    if df.height() == 0 {
        return Ok(false);
    }
    Ok(select(df, set, env, method)?.height() > 0)
}

/// One method's curves on one task, summarised over seeds.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveSummary {
    /// `pref`, `ada-pref`, `ada-pref-quad`.
    pub method: String,
    /// `(timesteps, mean, population std)` over seeds of the EMA-smoothed returns, at the
    /// evaluation times every seed reached (the paper's learning curve and band).
    pub points: Vec<(f64, f64, f64)>,
    /// Each seed's final return (mean of its last [`FINAL_EVALS`] raw evaluations), sorted.
    pub finals: Vec<f64>,
    /// Each seed's best raw evaluation, sorted (the paper's percentile plot).
    pub bests: Vec<f64>,
    /// The paper's headline: the maximum of the seed-mean raw curve, ± std over seeds.
    pub paper: Option<crate::stats::PaperReturn>,
    /// Each seed's raw evaluations `(timesteps, mean return)`, by seed.
    pub curves: Vec<Vec<(f64, f64)>>,
    /// The seeds of [`CurveSummary::curves`], ascending.
    pub seeds: Vec<u64>,
}

/// Summarises the evaluation curves of `method` on `env` in `set` of a [`rlhf_curves_frame`]
/// (`None` when there is no run).
pub fn summarise_curves(
    df: &DataFrame,
    set: &str,
    env: &str,
    method: &str,
) -> PolarsResult<Option<CurveSummary>> {
    if df.height() == 0 {
        return Ok(None);
    }
    let d = select(df, set, env, method)?;
    let (seeds, t, r) =
        (num_column(&d, "seed")?, num_column(&d, "timesteps")?, num_column(&d, "mean_return")?);
    let mut per_seed: BTreeMap<u64, Vec<(f64, f64)>> = BTreeMap::new();
    for ((&s, &t), &r) in seeds.iter().zip(&t).zip(&r) {
        per_seed.entry(s as u64).or_default().push((t, r));
    }
    if per_seed.is_empty() {
        return Ok(None);
    }
    let mut smoothed = vec![];
    let mut finals = vec![];
    for pts in per_seed.values_mut() {
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let raw: Vec<f64> = pts.iter().map(|p| p.1).collect();
        finals.push(crate::stats::final_return(pts, FINAL_EVALS));
        smoothed.push(pts.iter().map(|p| p.0).zip(ema(&raw, EMA_ALPHA)).collect::<Vec<_>>());
    }
    finals.sort_by(f64::total_cmp);
    let raw: Vec<&[(f64, f64)]> = per_seed.values().map(Vec::as_slice).collect();
    let ema_curves: Vec<&[(f64, f64)]> = smoothed.iter().map(Vec::as_slice).collect();
    Ok(Some(CurveSummary {
        method: method.to_string(),
        points: crate::stats::seed_mean_curve(&ema_curves),
        finals,
        bests: crate::stats::best_per_seed(&raw),
        paper: crate::stats::paper_return(&raw),
        seeds: per_seed.keys().copied().collect(),
        curves: per_seed.into_values().collect(),
    }))
}

pub(super) fn distinct(df: &DataFrame, col: &str) -> Vec<String> {
    let mut v = str_column(df, col).unwrap_or_default();
    v.sort();
    v.dedup();
    v
}

/// Tasks in the paper's order.
pub(super) fn env_order(mut envs: Vec<String>) -> Vec<String> {
    let rank = |e: &String| ["half-cheetah", "ant", "hopper"].iter().position(|n| n == e).unwrap_or(9);
    envs.sort_by_key(|e| (rank(e), e.clone()));
    envs
}

/// Figure 2 (and 7's left half): per task, learning curves (mean over seeds of EMA-smoothed
/// evaluation returns, band ± 1 std over seeds, as the paper draws them) over percentile plots
/// (each seed's best evaluation, sorted, as the paper; and each seed's final return, dashed),
/// one colour per method.
pub struct LearningCurvesPlot<'a> {
    /// A [`rlhf_curves_frame`].
    pub curves: &'a DataFrame,
    /// The set to draw.
    pub set: &'a str,
    /// Methods, baseline first.
    pub methods: &'a [&'a str],
    /// Tasks to draw (empty: every task of the set).
    pub envs: &'a [&'a str],
    /// Title.
    pub title: &'a str,
}

impl LearningCurvesPlot<'_> {
    /// The tasks drawn.
    pub fn envs(&self) -> Vec<String> {
        if !self.envs.is_empty() {
            return self.envs.iter().map(|s| s.to_string()).collect();
        }
        let d = select(self.curves, self.set, "", "").unwrap_or_default();
        env_order(distinct(&d, "env"))
    }

    fn footer(&self) -> String {
        let d = select(self.curves, self.set, "", "").unwrap_or_default();
        let budget = num_column(&d, "budget").unwrap_or_default().into_iter().fold(0.0, f64::max);
        let seg = num_column(&d, "segment_len").unwrap_or_default().first().copied().unwrap_or(1.0);
        format!(
            "Top: mean over each method's seeds (counted in the legend) of EMA(α = {EMA_ALPHA})-smoothed returns \
             (20 deterministic episodes, true reward), band ± 1 std over seeds (the paper's).  Bottom: each \
             seed's best evaluation, sorted (solid, the paper's percentile plot), and its final return, the mean \
             of its last {FINAL_EVALS} evaluations (dashed).  Budget {:.2}M timesteps, segment length {seg}.",
            budget / 1e6
        )
    }
}

impl Plot for LearningCurvesPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let body = with_footer(root, self.title, &self.footer())?;
        let envs = self.envs();
        let cols = envs.len().max(1);
        let rows = body.split_evenly((2, cols));
        for (k, env) in envs.iter().enumerate() {
            let sums: Vec<CurveSummary> = self
                .methods
                .iter()
                .filter_map(|m| summarise_curves(self.curves, self.set, env, m).ok().flatten())
                .collect();
            // Learning curves.
            let x1 = sums.iter().flat_map(|s| s.points.iter().map(|p| p.0)).fold(1.0, f64::max);
            let (y0, y1) =
                range(sums.iter().flat_map(|s| s.points.iter().flat_map(|p| [p.1 - p.2, p.1 + p.2])));
            let mut chart = ChartBuilder::on(&rows[k])
                .caption(env.as_str(), (FAMILY, 17))
                .margin(10)
                .x_label_area_size(36)
                .y_label_area_size(56)
                .build_cartesian_2d(0.0..x1, y0..y1)
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc("timesteps")
                .y_desc("return")
                .x_labels(5)
                .x_label_formatter(&|x| format!("{:.1}M", x / 1e6))
                .y_label_formatter(&|y| format!("{y:.0}"))
                .light_line_style(WHITE.mix(0.0))
                .label_style((FAMILY, 13))
                .axis_desc_style((FAMILY, 14))
                .draw()
                .map_err(e)?;
            for s in &sums {
                let c = method_colour(&s.method);
                let mut band: Vec<(f64, f64)> = s.points.iter().map(|p| (p.0, p.1 + p.2)).collect();
                band.extend(s.points.iter().rev().map(|p| (p.0, p.1 - p.2)));
                chart.draw_series(std::iter::once(Polygon::new(band, c.mix(0.18).filled()))).map_err(e)?;
                chart
                    .draw_series(LineSeries::new(s.points.iter().map(|p| (p.0, p.1)), c.stroke_width(2)))
                    .map_err(e)?
                    .label(format!("{} ({} seeds)", method_label(&s.method), s.finals.len()))
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 22, y)], c.stroke_width(2)));
            }
            if !sums.is_empty() {
                legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
            }
            // Percentile plots: each seed's best evaluation (the paper's), and its final return.
            let (f0, f1) = range(sums.iter().flat_map(|s| s.finals.iter().chain(&s.bests).copied()));
            let mut chart = ChartBuilder::on(&rows[cols + k])
                .margin(10)
                .x_label_area_size(36)
                .y_label_area_size(56)
                .build_cartesian_2d(-5.0..105.0, f0..f1)
                .map_err(e)?;
            mesh(&mut chart, "percentile of seeds (%)", "best (solid) / final (dashed) return")?;
            for s in &sums {
                let c = method_colour(&s.method);
                let at = |v: &[f64]| -> Vec<(f64, f64)> {
                    let n = v.len();
                    v.iter()
                        .enumerate()
                        .map(|(i, &f)| (if n > 1 { 100.0 * i as f64 / (n - 1) as f64 } else { 50.0 }, f))
                        .collect()
                };
                let best = at(&s.bests);
                chart.draw_series(LineSeries::new(best.clone(), c.stroke_width(2))).map_err(e)?;
                chart.draw_series(best.into_iter().map(|p| Circle::new(p, 4, c.filled()))).map_err(e)?;
                chart
                    .draw_series(DashedLineSeries::new(at(&s.finals), 6, 4, c.stroke_width(1)))
                    .map_err(e)?;
            }
        }
        Ok(())
    }
}

/// One strength bin: `(mean true difference, mean τ, mean learned difference)`.
pub type StrengthBin = (f64, f64, f64);

/// Mean τ and mean learned difference per equal-count bin of the preference strength, from
/// rows of a [`rlhf_pairs_frame`]: `(mean true diff, mean τ, mean learned diff)`, weakest first.
pub fn pair_bins(
    df: &DataFrame,
    set: &str,
    env: &str,
    method: &str,
    bins: usize,
) -> PolarsResult<Vec<(f64, f64, f64)>> {
    let d = select(df, set, env, method)?;
    let (t, l, tau) = (num_column(&d, "true_diff")?, num_column(&d, "learned_diff")?, num_column(&d, "tau")?);
    let pairs: Vec<crate::rlhf::PairRecord> = t
        .iter()
        .zip(&l)
        .zip(&tau)
        .map(|((&t, &l), &tau)| crate::rlhf::PairRecord {
            true_diff: t as f32,
            learned_diff: l as f32,
            tau: tau as f32,
        })
        .collect();
    Ok(crate::rlhf::strength_bins(&pairs, bins))
}

/// Figures 4 and 7 (right half): the adaptive method's τ histogram (τ0 and τmax marked),
/// preference strength (5 equal-count bins of the true reward difference) against mean τ, and
/// against the mean learned reward difference for the baseline and the adaptive method.
pub struct TauAnalysisPlot<'a> {
    /// A [`rlhf_pairs_frame`].
    pub pairs: &'a DataFrame,
    /// The set.
    pub set: &'a str,
    /// The task.
    pub env: &'a str,
    /// `ada-pref` or `ada-pref-quad`.
    pub adaptive: &'a str,
    /// `pref`.
    pub baseline: &'a str,
    /// Title.
    pub title: &'a str,
}

/// Bins of the preference-strength panels.
pub const STRENGTH_BINS: usize = 5;

impl Plot for TauAnalysisPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let ada = select(self.pairs, self.set, self.env, self.adaptive).map_err(e)?;
        let taus = num_column(&ada, "tau").map_err(e)?;
        let tau0 = num_column(&ada, "tau0").map_err(e)?.first().copied().unwrap_or(0.1);
        let tau_max = num_column(&ada, "tau_max").map_err(e)?.first().copied().unwrap_or(1.0);
        let seeds = {
            let mut s = num_column(&ada, "seed").map_err(e)?;
            s.sort_by(f64::total_cmp);
            s.dedup();
            s.len()
        };
        // The quadratic form has no upper bound: its histogram spans τ0 to the largest τ.
        let quadratic = self.adaptive == crate::rlhf::Method::AdaPrefQuad.as_str();
        let upper = if quadratic { taus.iter().copied().fold(tau0, f64::max) } else { tau_max };
        let tol = 1e-3 * (tau_max - tau0);
        let share = |at: f64| {
            100.0 * taus.iter().filter(|t| (**t - at).abs() <= tol).count() as f64 / taus.len().max(1) as f64
        };
        let shares = if quadratic {
            format!("τ at τ0: {:.0}%; the quadratic form has no τmax", share(tau0))
        } else {
            format!(
                "τ at τ0: {:.0}%, at τmax: {:.0}% (the paper's Ant: ~10% and ~60%)",
                share(tau0),
                share(tau_max)
            )
        };
        let footer = format!(
            "{} test pairs of the last reward-model stage, pooled over {seeds} seeds; strength bins are \
             quintiles of the true reward difference (winner − loser). {shares}.",
            taus.len(),
        );
        let body = with_footer(root, self.title, &footer)?;
        let panels = body.split_evenly((1, 3));
        let pad = 0.04 * (upper - tau0);
        let mut marks = vec![(tau0, "τ0")];
        if !quadratic {
            marks.push((tau_max, "τmax"));
        }
        tau_histogram(&panels[0], &taus, (tau0, upper), (tau0 - pad, upper + pad), &marks, self.adaptive)?;
        let c = method_colour(self.adaptive);
        // Strength vs τ.
        let bins = pair_bins(self.pairs, self.set, self.env, self.adaptive, STRENGTH_BINS).map_err(e)?;
        let (t0, t1) = range(bins.iter().map(|b| b.1));
        let mut chart = ChartBuilder::on(&panels[1])
            .caption("preference strength vs τ", (FAMILY, 16))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(0.5..(STRENGTH_BINS as f64 + 0.5), t0..t1)
            .map_err(e)?;
        mesh(&mut chart, "strength bin (weakest → strongest)", "mean τ")?;
        let pts: Vec<(f64, f64)> = bins.iter().enumerate().map(|(i, b)| (i as f64 + 1.0, b.1)).collect();
        chart.draw_series(LineSeries::new(pts.clone(), c.stroke_width(2))).map_err(e)?;
        chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 4, c.filled()))).map_err(e)?;
        // Strength vs learned difference.
        let both: Vec<(&str, Vec<StrengthBin>)> = [self.baseline, self.adaptive]
            .iter()
            .map(|m| Ok((*m, pair_bins(self.pairs, self.set, self.env, m, STRENGTH_BINS)?)))
            .collect::<PolarsResult<_>>()
            .map_err(e)?;
        let (d0, d1) = range(both.iter().flat_map(|(_, b)| b.iter().map(|x| x.2)));
        let mut chart = ChartBuilder::on(&panels[2])
            .caption("preference strength vs learned gap", (FAMILY, 16))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(0.5..(STRENGTH_BINS as f64 + 0.5), d0.min(0.0)..d1)
            .map_err(e)?;
        mesh(&mut chart, "strength bin (weakest → strongest)", "mean learned reward difference")?;
        for (m, b) in both {
            let c = method_colour(m);
            let pts: Vec<(f64, f64)> = b.iter().enumerate().map(|(i, x)| (i as f64 + 1.0, x.2)).collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), c.stroke_width(2)))
                .map_err(e)?
                .label(method_label(m))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 22, y)], c.stroke_width(2)));
            chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 4, c.filled()))).map_err(e)?;
        }
        legend(&mut chart, SeriesLabelPosition::UpperLeft)
    }
}

pub use super::runs_table::{runs_table, runs_table_frame, runs_table_markdown, runs_table_table};
pub use super::sensitivity::{SensitivityPlot, SensitivityPoints};
