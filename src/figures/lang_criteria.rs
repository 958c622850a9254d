//! Figure 3 of the language study: the two selection criteria
//! ([`crate::analysis::lang_criteria_frame`]).

use plotters::coord::Shift;
use plotters::prelude::*;
use polars::prelude::*;

use super::style::{FAMILY, Plot, e, legend, method_colour, method_label, range, with_footer};
use crate::dpo::DpoMethod;
use crate::store::{num_column, str_column};

/// Figure 3: win rate and held-out accuracy of DPO and Ada-DPO under the two selection criteria.
pub struct CriteriaPlot<'a> {
    /// A [`lang_criteria_frame`].
    pub criteria: &'a DataFrame,
    /// Title.
    pub title: &'a str,
}

impl Plot for CriteriaPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let f = self.criteria;
        let (m, c, r) = (
            str_column(f, "method").map_err(e)?,
            str_column(f, "criterion").map_err(e)?,
            str_column(f, "setting").map_err(e)?,
        );
        let (w, a) = (num_column(f, "test_win_rate").map_err(e)?, num_column(f, "test_accuracy").map_err(e)?);
        let chosen: Vec<String> =
            (0..f.height()).map(|i| format!("{} / {}: {}", method_label(&m[i]), c[i], r[i])).collect();
        let footer = format!(
            "Chosen on the validation prompts, reported on the test prompts (means over the sweep's seeds); DPO over β, \
             Ada-DPO over ρ0 (β = 0.1). Chosen: {}. Win rate counts ties as ½.",
            chosen.join("; ")
        );
        let body = with_footer(root, self.title, &footer)?;
        let panels = body.split_evenly((1, 2));
        for (p, criterion) in ["best win rate", "best accuracy"].iter().enumerate() {
            let (y0, y1) = range((0..f.height()).flat_map(|i| [w[i], a[i]]).chain([0.5]));
            // Headroom for the legend above the bars.
            let y1 = y1 + 0.25 * (y1 - y0.min(0.45));
            let mut chart = ChartBuilder::on(&panels[p])
                .caption(format!("criterion: {criterion}"), (FAMILY, 16))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(56)
                .build_cartesian_2d(0.0..2.0, y0.min(0.45)..y1)
                .map_err(e)?;
            chart
                .configure_mesh()
                .disable_x_mesh()
                .x_labels(5)
                .x_label_formatter(&|x: &f64| {
                    if (*x - 0.5).abs() < 0.01 {
                        "win rate".into()
                    } else if (*x - 1.5).abs() < 0.01 {
                        "accuracy".into()
                    } else {
                        String::new()
                    }
                })
                .y_desc("share")
                .label_style((FAMILY, 13))
                .axis_desc_style((FAMILY, 14))
                .draw()
                .map_err(e)?;
            for (k, method) in [DpoMethod::Dpo.as_str(), DpoMethod::AdaDpo.as_str()].iter().enumerate() {
                let Some(i) = (0..f.height()).find(|&i| m[i] == *method && c[i] == *criterion) else {
                    continue;
                };
                let col = method_colour(method);
                let x = 0.1 + 0.4 * k as f64;
                chart
                    .draw_series([(0.0, w[i]), (1.0, a[i])].map(|(g, v)| {
                        Rectangle::new([(g + x, y0.min(0.45)), (g + x + 0.38, v)], col.mix(0.8).filled())
                    }))
                    .map_err(e)?
                    .label(method_label(method))
                    .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], col.filled()));
            }
            legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        }
        Ok(())
    }
}
