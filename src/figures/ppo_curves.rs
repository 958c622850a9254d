//! PPO learning curves on the true reward (issue 4's validation, not a paper figure): mean
//! deterministic evaluation return against timesteps, one panel per task, one thin line per
//! seed and their mean in bold.

use plotters::coord::Shift;
use plotters::prelude::*;
use polars::prelude::*;

use super::style::{BASELINE, FAMILY, Plot, return_curves_chart};
use crate::store::f64_column;

/// The plot of a [`ppo_curves_frame`].
pub struct PpoCurvesPlot<'a>(pub &'a DataFrame);

impl PpoCurvesPlot<'_> {
    fn envs(&self) -> Vec<String> {
        let mut v: Vec<String> = self
            .0
            .column("env")
            .ok()
            .and_then(|c| c.str().ok().map(|s| s.iter().flatten().map(str::to_string).collect()))
            .unwrap_or_default();
        let rank =
            |e: &String| ["half-cheetah", "ant", "hopper"].iter().position(|n| n == e).unwrap_or(usize::MAX);
        v.sort_by_key(|e| (rank(e), e.clone()));
        v.dedup();
        v
    }

    fn panel<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, env: &str) -> Result<(), String> {
        let e = |x: &dyn std::fmt::Display| x.to_string();
        let df = self
            .0
            .filter(&self.0.column("env").map_err(|x| e(&x))?.str().map_err(|x| e(&x))?.equal(env))
            .map_err(|x| e(&x))?;
        let seeds: Vec<u64> =
            df.column("seed").map_err(|x| e(&x))?.u64().map_err(|x| e(&x))?.into_no_null_iter().collect();
        let ts = f64_column(&df, "timesteps").map_err(|x| e(&x))?;
        let rs = f64_column(&df, "mean_return").map_err(|x| e(&x))?;
        let mut uniq = seeds.clone();
        uniq.sort();
        uniq.dedup();
        let (x1, y0, y1) = ts
            .iter()
            .zip(&rs)
            .fold((1.0f64, f64::MAX, f64::MIN), |(a, b, c), (&t, &r)| (a.max(t), b.min(r), c.max(r)));
        let caption = format!("{env}: PPO on the true reward");
        let mut chart = return_curves_chart(area, &caption, x1, (y0, y1), &|x| format!("{:.1}M", x / 1e6))?;
        let mut by_t: std::collections::BTreeMap<u64, Vec<f64>> = Default::default();
        for &s in &uniq {
            let pts: Vec<(f64, f64)> = ts
                .iter()
                .zip(&rs)
                .zip(&seeds)
                .filter(|(_, q)| **q == s)
                .map(|((&t, &r), _)| (t, r))
                .collect();
            for &(t, r) in &pts {
                by_t.entry(t as u64).or_default().push(r);
            }
            chart.draw_series(LineSeries::new(pts, BASELINE.mix(0.3).stroke_width(1))).map_err(|x| e(&x))?;
        }
        let mean: Vec<(f64, f64)> =
            by_t.into_iter().map(|(t, v)| (t as f64, v.iter().sum::<f64>() / v.len() as f64)).collect();
        chart
            .draw_series(LineSeries::new(mean, BASELINE.stroke_width(3)))
            .map_err(|x| e(&x))?
            .label(format!("mean of {} seeds", uniq.len()))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 24, y)], BASELINE.stroke_width(3)));
        chart
            .configure_series_labels()
            .label_font((FAMILY, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(|x| e(&x))
    }
}

impl Plot for PpoCurvesPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let envs = self.envs();
        let areas = root.split_evenly((1, envs.len().max(1)));
        for (area, env) in areas.iter().zip(&envs) {
            self.panel(area, env)?;
        }
        Ok(())
    }
}
