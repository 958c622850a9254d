//! Figure 1: the loss (left) and its gradient in d (right) against the reward difference, for
//! cross-entropy and the adaptive loss (Section 3.3).

use plotters::coord::Shift;
use plotters::prelude::*;
use polars::prelude::*;
use serde::{Deserialize, Serialize};

use super::style::{ADAPTIVE, BASELINE, FAMILY, Plot};
use crate::loss::{AdaptiveConfig, ConfigError, PreferenceLoss, TauSolver};
use crate::store::f64_column;

/// What Figure 1 shows.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LossShapeConfig {
    /// The adaptive loss drawn. Default τ0 = 0.1, τmax = 5.0 (the paper's), ρ0 = 0.1, exact τ
    /// (the figure shows `ℓ(d, τ*(d))`).
    pub adaptive: AdaptiveConfig,
    /// Smallest reward difference on the x axis. Default -5.
    pub d_min: f64,
    /// Largest reward difference on the x axis. Default 15.
    pub d_max: f64,
    /// Number of grid points. Default 801.
    pub points: usize,
}

impl Default for LossShapeConfig {
    fn default() -> Self {
        LossShapeConfig {
            adaptive: AdaptiveConfig::default().with_solver(TauSolver::Exact),
            d_min: -5.0,
            d_max: 15.0,
            points: 801,
        }
    }
}

/// Long frame `method, reward_diff, tau, loss, grad`: one row per method and grid point.
pub fn loss_shape_frame(config: &LossShapeConfig) -> Result<DataFrame, ConfigError> {
    let ada = PreferenceLoss::Ada(config.adaptive.build()?);
    let n = config.points.max(2);
    let grid: Vec<f64> =
        (0..n).map(|i| config.d_min + (config.d_max - config.d_min) * i as f64 / (n - 1) as f64).collect();
    let (mut method, mut d, mut tau, mut loss, mut grad) = (vec![], vec![], vec![], vec![], vec![]);
    for (name, l) in [("cross-entropy", PreferenceLoss::Pref), ("adaptive", ada)] {
        for &x in &grid {
            let e = l.eval(x);
            method.push(name);
            d.push(x);
            tau.push(e.tau);
            loss.push(e.loss);
            grad.push(e.grad);
        }
    }
    Ok(df!("method" => method, "reward_diff" => d, "tau" => tau, "loss" => loss, "grad" => grad)
        .expect("columns of equal length"))
}

/// The τ explorer as a frame (what `adapref tau` prints): per reward difference `d`, the
/// solved τ, the solver's iterations and stop reason, the adaptive loss and its gradient in
/// `d`, and Bradley–Terry's `log(1 + e^{-d})` and `-σ(-d)` beside them.
pub fn tau_frame(config: &AdaptiveConfig, ds: &[f64]) -> Result<DataFrame, ConfigError> {
    let loss = config.build()?;
    let sol: Vec<_> = ds.iter().map(|&d| loss.solve(d)).collect();
    Ok(df!(
        "reward_diff" => ds,
        "tau" => sol.iter().map(|s| s.tau).collect::<Vec<_>>(),
        "iterations" => sol.iter().map(|s| s.iterations).collect::<Vec<_>>(),
        "termination" => sol.iter().map(|s| format!("{:?}", s.termination)).collect::<Vec<_>>(),
        "loss" => ds.iter().zip(&sol).map(|(&d, s)| loss.value(d, s.tau)).collect::<Vec<_>>(),
        "grad" => ds.iter().zip(&sol).map(|(&d, s)| loss.grad_d(d, s.tau)).collect::<Vec<_>>(),
        "bt_loss" => ds.iter().map(|&d| crate::loss::bradley_terry(d)).collect::<Vec<_>>(),
        "bt_grad" => ds.iter().map(|&d| crate::loss::bradley_terry_grad(d)).collect::<Vec<_>>(),
    )
    .expect("columns of equal length"))
}

/// The plot of a [`loss_shape_frame`].
pub struct LossShapePlot<'a>(pub &'a DataFrame);

impl LossShapePlot<'_> {
    fn series(&self, method: &str, y: &str) -> Result<Vec<(f64, f64)>, String> {
        let rows = rows_of(self.0, method).map_err(|e| e.to_string())?;
        let xs = f64_column(&rows, "reward_diff").map_err(|e| e.to_string())?;
        let ys = f64_column(&rows, y).map_err(|e| e.to_string())?;
        Ok(xs.into_iter().zip(ys).collect())
    }

    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        y: &str,
        title: &str,
        legend_at: SeriesLabelPosition,
    ) -> Result<(), String> {
        let e = |e: &dyn std::fmt::Display| e.to_string();
        let ce = self.series("cross-entropy", y)?;
        let ada = self.series("adaptive", y)?;
        let all = ce.iter().chain(&ada);
        let (x0, x1) = all.clone().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
        let (y0, y1) = all.fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
        let pad = 0.05 * (y1 - y0).max(1e-9);
        let mut chart = ChartBuilder::on(area)
            .caption(title, (FAMILY, 22))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
            .map_err(|x| e(&x))?;
        chart
            .configure_mesh()
            .x_desc("reward difference d")
            .y_desc(y)
            .label_style((FAMILY, 15))
            .axis_desc_style((FAMILY, 16))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(|x| e(&x))?;
        for (label, pts, colour) in
            [("cross-entropy", ce, BASELINE), ("adaptive (τ0 0.1, τmax 5)", ada, ADAPTIVE)]
        {
            chart
                .draw_series(LineSeries::new(pts, colour.stroke_width(3)))
                .map_err(|x| e(&x))?
                .label(label)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 24, y)], colour.stroke_width(3)));
        }
        chart
            .configure_series_labels()
            .label_font((FAMILY, 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .position(legend_at)
            .draw()
            .map_err(|x| e(&x))
    }
}

/// The rows of one method.
fn rows_of(df: &DataFrame, method: &str) -> PolarsResult<DataFrame> {
    df.filter(&df.column("method")?.str()?.equal(method))
}

impl Plot for LossShapePlot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let (left, right) = root.split_horizontally(root.dim_in_pixel().0 / 2);
        self.panel(&left, "loss", "Loss", SeriesLabelPosition::UpperRight)?;
        self.panel(&right, "grad", "Gradient ∂ℓ/∂d", SeriesLabelPosition::LowerRight)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tau_frame_matches_the_solver_and_bradley_terry() {
        let config = AdaptiveConfig::default();
        let df = tau_frame(&config, &[0.0, 2.0]).unwrap();
        let loss = config.build().unwrap();
        let tau = f64_column(&df, "tau").unwrap();
        assert_eq!(tau, vec![loss.solve(0.0).tau, loss.solve(2.0).tau]);
        let bt = f64_column(&df, "bt_loss").unwrap();
        assert!((bt[0] - std::f64::consts::LN_2).abs() < 1e-15);
    }
}
