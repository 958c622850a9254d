//! The language study's frontier: gold reward against KL(π‖πref)
//! ([`crate::analysis::lang_frontier_frame`]).

use plotters::coord::Shift;
use plotters::prelude::*;
use polars::prelude::*;

use super::style::{FAMILY, Plot, e, legend, mesh, method_colour, method_label, range, with_footer};
use crate::analysis::{MIXED, ONE_BETA};
use crate::dpo::DpoMethod;
use crate::store::{num_columns, str_column};

/// The frontier, one panel per data condition.
pub struct FrontierPlot<'a> {
    /// A [`lang_frontier_frame`].
    pub frontier: &'a DataFrame,
    /// Title.
    pub title: &'a str,
}

impl Plot for FrontierPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let f = self.frontier;
        let (c, m, s) = (
            str_column(f, "condition").map_err(e)?,
            str_column(f, "method").map_err(e)?,
            str_column(f, "setting").map_err(e)?,
        );
        let v = num_columns(f, &["kl", "kl_se", "gold_diff", "gold_diff_se"]).map_err(e)?;
        let body = with_footer(
            root,
            self.title,
            "Each point: one setting of the sweep (DPO over β, Ada-DPO over ρ0 at β = 0.1), the mean over its seeds of \
             the final test evaluation, ± 1 s.e. KL(π‖πref) is estimated on the policy's own samples (one per test \
             prompt, temperature 1); the gold-reward difference is paired against the SFT model's sample.",
        )?;
        let panels = body.split_evenly((1, 2));
        for (p, (condition, caption)) in
            [(ONE_BETA, "one rationality (β = 1)"), (MIXED, "mixed labellers (β = 10 / 0.1)")]
                .into_iter()
                .enumerate()
        {
            let rows: Vec<usize> = (0..f.height()).filter(|&i| c[i] == condition).collect();
            if rows.is_empty() {
                continue;
            }
            let (x0, x1) = range(rows.iter().flat_map(|&i| [v[0][i] - v[1][i], v[0][i] + v[1][i]]));
            let (y0, y1) = range(rows.iter().flat_map(|&i| [v[2][i] - v[3][i], v[2][i] + v[3][i]]));
            let mut chart = ChartBuilder::on(&panels[p])
                .caption(caption, (FAMILY, 16))
                .margin(12)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(x0..x1 + 0.15 * (x1 - x0), y0..y1 + 0.15 * (y1 - y0))
                .map_err(e)?;
            mesh(&mut chart, "KL(π‖πref), nats", "gold reward − SFT's")?;
            for method in [DpoMethod::Dpo.as_str(), DpoMethod::AdaDpo.as_str()] {
                let col = method_colour(method);
                let mut r: Vec<usize> = rows.iter().copied().filter(|&i| m[i] == method).collect();
                r.sort_by(|&a, &b| v[0][a].total_cmp(&v[0][b]));
                chart
                    .draw_series(r.iter().flat_map(|&i| {
                        let (x, y) = (v[0][i], v[2][i]);
                        [
                            PathElement::new([(x - v[1][i], y), (x + v[1][i], y)], col.stroke_width(1)),
                            PathElement::new([(x, y - v[3][i]), (x, y + v[3][i])], col.stroke_width(1)),
                        ]
                    }))
                    .map_err(e)?;
                chart
                    .draw_series(LineSeries::new(r.iter().map(|&i| (v[0][i], v[2][i])), col.stroke_width(2)))
                    .map_err(e)?
                    .label(method_label(method))
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 22, y)], col.stroke_width(2)));
                chart
                    .draw_series(r.iter().map(|&i| {
                        EmptyElement::at((v[0][i], v[2][i]))
                            + Circle::new((0, 0), 4, col.filled())
                            + Text::new(s[i].clone(), (6, -14), (FAMILY, 11))
                    }))
                    .map_err(e)?;
            }
            legend(&mut chart, SeriesLabelPosition::LowerRight)?;
        }
        Ok(())
    }
}
