//! Figures 5 and 8 (right) of the language study, drawn from the frames of
//! [`crate::analysis::lang_runs`].

use plotters::coord::Shift;
use plotters::prelude::*;
use polars::prelude::*;

use super::style::{FAMILY, Plot, method_colour, method_label};
use super::style::{e, legend, mesh, range, tau_histogram, with_footer};
use crate::analysis::{Sweep, is_default, select_run};
use crate::dpo::DpoMethod;
use crate::stats::mean_se;
use crate::store::col::lang as L;
use crate::store::{num_column, str_column};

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
        let (_, control) = crate::analysis::confidence_levels(self.pairs).map_err(e)?;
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
        let as_levels: Vec<crate::analysis::TauLevel> =
            levels.iter().map(|l| (f64::from(l.0), l.1, l.2, l.3)).collect();
        let series: Vec<(&str, RGBColor, bool, &[crate::analysis::TauLevel])> = vec![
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
