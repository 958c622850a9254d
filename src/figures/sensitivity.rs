//! Figure 8 (robotic half): Ada-Pref's final return against ρ0, from a
//! [`super::rlhf::rlhf_curves_frame`].

use std::collections::BTreeMap;

use plotters::coord::Shift;
use plotters::prelude::*;
use polars::prelude::*;

use super::style::{FAMILY, Plot, method_colour};
use super::style::{e, legend, mesh, range, with_footer};
use crate::analysis::{FINAL_EVALS, select, summarise_curves};
use crate::rlhf::Method;
use crate::stats::mean_se;
use crate::store::num_column;

/// Figure 8's points: per ρ0 `(ρ0, mean final return, s.e., seeds)` of the adaptive method,
/// and `(mean, s.e., seeds)` of the baseline.
pub type SensitivityPoints = (Vec<(f64, f64, f64, usize)>, Option<(f64, f64, usize)>);

/// Figure 8 (robotic half): final return against ρ0 for the adaptive method on one task
/// (mean ± 1 s.e. over seeds), with the baseline's mean as a horizontal line. Runs of every
/// set in `sets` are pooled, so the ρ0 of the main set joins the sensitivity set's.
pub struct SensitivityPlot<'a> {
    /// A [`super::rlhf::rlhf_curves_frame`].
    pub curves: &'a DataFrame,
    /// Sets pooled.
    pub sets: &'a [&'a str],
    /// The task.
    pub env: &'a str,
    /// Title.
    pub title: &'a str,
}

impl SensitivityPlot<'_> {
    /// `(ρ0, mean final return, s.e., seeds)` of Ada-Pref and `(mean, s.e., seeds)` of Pref,
    /// from runs of equal budget (the largest present).
    pub fn points(&self) -> PolarsResult<SensitivityPoints> {
        let mut finals: BTreeMap<(String, u64), Vec<f64>> = BTreeMap::new();
        let mut budget = 0.0f64;
        for set in self.sets {
            let d = select(self.curves, set, self.env, "")?;
            budget = num_column(&d, "budget")?.into_iter().fold(budget, f64::max);
        }
        for set in self.sets {
            for m in [Method::Pref.as_str(), Method::AdaPref.as_str()] {
                let d = select(self.curves, set, self.env, m)?;
                if d.height() == 0 {
                    continue;
                }
                let rho: Vec<f64> = num_column(&d, "rho0")?;
                let b = num_column(&d, "budget")?;
                let mut rhos: Vec<f64> =
                    rho.iter().zip(&b).filter(|(_, b)| **b == budget).map(|(r, _)| *r).collect();
                rhos.sort_by(f64::total_cmp);
                rhos.dedup();
                for r in rhos {
                    let mask = d.column("rho0")?.f64()?.equal(r);
                    let dr = d.filter(&mask)?;
                    if let Some(s) = summarise_curves(&dr, set, self.env, m)? {
                        let key = (
                            m.to_string(),
                            if m == Method::Pref.as_str() { 0 } else { (r * 1e6).round() as u64 },
                        );
                        finals.entry(key).or_default().extend(s.finals);
                    }
                }
            }
        }
        let mut ada = vec![];
        let mut pref = None;
        for ((m, r), v) in finals {
            let (mean, se) = mean_se(&v);
            if m == Method::Pref.as_str() {
                pref = Some((mean, se, v.len()));
            } else {
                ada.push((r as f64 / 1e6, mean, se, v.len()));
            }
        }
        Ok((ada, pref))
    }
}

impl Plot for SensitivityPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let (ada, pref) = self.points().map_err(e)?;
        let seeds: Vec<String> = ada.iter().map(|p| format!("ρ0 {}: {}", p.0, p.3)).collect();
        let footer = format!(
            "Final return (mean of last {FINAL_EVALS} evaluations) per seed, mean ± 1 s.e.; seeds {}{}.",
            seeds.join(", "),
            pref.map_or(String::new(), |p| format!(", Pref: {}", p.2))
        );
        let body = with_footer(root, self.title, &footer)?;
        let (x0, x1) = range(ada.iter().map(|p| p.0).chain([0.0, 0.6]));
        let (y0, y1) = range(
            ada.iter()
                .flat_map(|p| [p.1 - p.2, p.1 + p.2])
                .chain(pref.iter().flat_map(|p| [p.0 - p.1, p.0 + p.1])),
        );
        let mut chart = ChartBuilder::on(&body)
            .caption(self.env, (FAMILY, 16))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e)?;
        mesh(&mut chart, "ρ0", "final return")?;
        let c = method_colour(Method::AdaPref.as_str());
        chart
            .draw_series(
                ada.iter().map(|p| PathElement::new([(p.0, p.1 - p.2), (p.0, p.1 + p.2)], c.stroke_width(2))),
            )
            .map_err(e)?;
        chart.draw_series(ada.iter().map(|p| Circle::new((p.0, p.1), 5, c.filled()))).map_err(e)?;
        chart
            .draw_series(LineSeries::new(ada.iter().map(|p| (p.0, p.1)), c.stroke_width(2)))
            .map_err(e)?
            .label("Ada-Pref")
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 22, y)], c.stroke_width(2)));
        if let Some((m, _, _)) = pref {
            let b = method_colour(Method::Pref.as_str());
            chart
                .draw_series(LineSeries::new([(x0, m), (x1, m)], b.stroke_width(2)))
                .map_err(e)?
                .label("Pref (no ρ0)")
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 22, y)], b.stroke_width(2)));
        }
        legend(&mut chart, SeriesLabelPosition::LowerRight)
    }
}
