//! The mixed-labeller figure: does τ see the annotator? Mean τ per annotator rationality and per
//! confidence level, beside τ* on DPO's margins ([`crate::analysis::tau_levels`]).

use plotters::coord::Shift;
use plotters::prelude::*;
use polars::prelude::*;

use super::style::{ADAPTIVE, BASELINE, FAMILY, Plot, e, legend, range, with_footer};
use crate::analysis::MIXED;
use crate::analysis::{TauLevel, tau_levels};
use crate::dpo::DpoMethod;
use crate::store::col::lang as L;

/// Draws mean ± s.e. per group for each `(label, colour, dashed, levels)` series on `area`,
/// groups at x = 1, 2, … in order of their keys, labelled by `label_of`.
pub(super) fn draw_levels<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    caption: &str,
    x_desc: &str,
    series: &[(&str, RGBColor, bool, &[TauLevel])],
    label_of: &dyn Fn(f64) -> String,
) -> Result<(), String> {
    let mut keys: Vec<f64> = series.iter().flat_map(|s| s.3.iter().map(|l| l.0)).collect();
    keys.sort_by(f64::total_cmp);
    keys.dedup();
    let x_of = |k: f64| keys.iter().position(|&x| x == k).map_or(0.0, |p| p as f64 + 1.0);
    let (y0, y1) = range(series.iter().flat_map(|s| s.3.iter().flat_map(|l| [l.1 - l.2, l.1 + l.2])));
    let y1 = y1 + 0.2 * (y1 - y0);
    let n = keys.len() as f64;
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FAMILY, 16))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(0.5..n + 0.5, y0..y1)
        .map_err(e)?;
    let labels: Vec<String> = keys.iter().map(|&k| label_of(k)).collect();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(keys.len() * 2 + 1)
        .x_label_formatter(&|x: &f64| {
            let p = x.round();
            if (x - p).abs() < 0.01 && p >= 1.0 && p <= n {
                labels[p as usize - 1].clone()
            } else {
                String::new()
            }
        })
        .x_desc(x_desc)
        .y_desc("mean τ (training pairs)")
        .label_style((FAMILY, 13))
        .axis_desc_style((FAMILY, 14))
        .draw()
        .map_err(e)?;
    for (s, (label, col, dashed, levels)) in series.iter().enumerate() {
        let off = (s as f64 - (series.len() as f64 - 1.0) / 2.0) * 0.08;
        let pts: Vec<(f64, f64)> = levels.iter().map(|l| (x_of(l.0) + off, l.1)).collect();
        chart
            .draw_series(levels.iter().map(|l| {
                PathElement::new(
                    [(x_of(l.0) + off, l.1 - l.2), (x_of(l.0) + off, l.1 + l.2)],
                    col.stroke_width(2),
                )
            }))
            .map_err(e)?;
        let col = *col;
        let line = if *dashed {
            chart.draw_series(DashedLineSeries::new(pts.clone(), 6, 4, col.stroke_width(2))).map_err(e)?
        } else {
            chart.draw_series(LineSeries::new(pts.clone(), col.stroke_width(2))).map_err(e)?
        };
        line.label(*label).legend(move |(x, y)| PathElement::new([(x, y), (x + 22, y)], col.stroke_width(2)));
        chart.draw_series(pts.into_iter().map(|p| Circle::new(p, 4, col.filled()))).map_err(e)?;
    }
    legend(&mut chart, SeriesLabelPosition::UpperLeft)
}

/// The mixed-labeller condition: mean τ of the training pairs per annotator rationality βᵢ,
/// Ada-DPO's recorded τ against the control (τ* on DPO's final margins), and the same by
/// confidence level for reference.
pub struct RationalityPlot<'a> {
    /// A [`lang_pairs_frame`](super::lang::lang_pairs_frame) with the mixed runs.
    pub pairs: &'a DataFrame,
    /// Title.
    pub title: &'a str,
}

impl RationalityPlot<'_> {
    /// Ada-DPO's and the control's levels by βᵢ, then by confidence.
    pub fn points(&self) -> PolarsResult<[Vec<TauLevel>; 4]> {
        let (ada, dpo) = (DpoMethod::AdaDpo.as_str(), DpoMethod::Dpo.as_str());
        Ok([
            tau_levels(self.pairs, MIXED, ada, L::BETA_TRUE, false)?,
            tau_levels(self.pairs, MIXED, dpo, L::BETA_TRUE, true)?,
            tau_levels(self.pairs, MIXED, ada, L::CONFIDENCE, false)?,
            tau_levels(self.pairs, MIXED, dpo, L::CONFIDENCE, true)?,
        ])
    }
}

impl Plot for RationalityPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let [a_beta, c_beta, a_conf, c_conf] = self.points().map_err(e)?;
        let n: usize = a_beta.iter().map(|l| l.3).sum();
        let footer = format!(
            "Mixed labellers: each pair labelled by a near-random (β = 0.1) or a near-deterministic (β = 10) annotator. \
             Solid: Ada-DPO's τ at each pair's last step ({n} training pairs pooled over seeds). Dashed: the control, \
             τ*(d) of eq. 6 applied to DPO's final margins. Mean ± 1 s.e."
        );
        let body = with_footer(root, self.title, &footer)?;
        let panels = body.split_evenly((1, 2));
        let series =
            |a: &'_ [TauLevel], c: &'_ [TauLevel]| -> Vec<(&'static str, RGBColor, bool, Vec<TauLevel>)> {
                vec![
                    ("Ada-DPO τ", ADAPTIVE, false, a.to_vec()),
                    ("τ* on DPO margins", BASELINE, true, c.to_vec()),
                ]
            };
        for (p, (caption, x_desc, a, c, fmt)) in [
            (
                "τ by annotator rationality",
                "annotator βᵢ",
                &a_beta,
                &c_beta,
                (|k: f64| format!("β = {k}")) as fn(f64) -> String,
            ),
            ("τ by confidence", "confidence (1 = near tie, 4 = clear)", &a_conf, &c_conf, |k: f64| {
                format!("{k}")
            }),
        ]
        .into_iter()
        .enumerate()
        {
            let s = series(a, c);
            let refs: Vec<(&str, RGBColor, bool, &[TauLevel])> =
                s.iter().map(|(l, c, d, v)| (*l, *c, *d, v.as_slice())).collect();
            draw_levels(&panels[p], caption, x_desc, &refs, &fmt)?;
        }
        Ok(())
    }
}
