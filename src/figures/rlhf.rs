//! Figures 2, 4 and 7 of the robotic-control study, drawn from the frames of
//! [`crate::analysis::rlhf_runs`].

use plotters::coord::Shift;
use plotters::prelude::*;
use polars::prelude::*;

use super::style::{
    FAMILY, Plot, e, legend, mesh, method_colour, method_label, range, tau_histogram, with_footer,
};
use crate::analysis::{
    CurveSummary, EMA_ALPHA, FINAL_EVALS, STRENGTH_BINS, StrengthBin, distinct, env_order, pair_bins, select,
    summarise_curves,
};
use crate::store::num_column;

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
