//! The loop study's tables and its offset figure, from the runs under `<data>/loop/`
//! ([`crate::analysis::loop_study`]).

use super::cells::fixed;
use super::table::{Align, Block, Table, TableDoc};
use super::{FigureError, Outcome, Outputs, provenance, write_table};
use crate::analysis::loop_study::{
    Diagnostics, OffsetCurves, OffsetRow, diagnostics, diagnostics_frame, offset_curves, offset_frame,
    offset_rows, with_baseline,
};
use crate::analysis::{
    RunMeta, loop_label, rlhf_curves_frame, rlhf_runs, rlhf_stages_frame, runs_table_frame,
};
use crate::stats::FINAL_EVALS;
use crate::store::StoreError;

/// The [`diagnostics`] of the loop study's runs as a table: per run (task, loop, method,
/// seed), how its Hopper episodes end, its final return, the training episode length early and
/// late, and the r̂ fit early and late.
pub fn diagnostics_table(rows: &[Diagnostics]) -> Table {
    use Align::{Left as L, Right as R};
    let mut md = Table::new(&[
        ("task", L),
        ("loop", L),
        ("method", L),
        ("seed", R),
        ("ending", L),
        ("final return", R),
        ("train length: first 20k → last 20k", L),
        ("r̂ live: early → late", L),
        ("r̂ terminal: early → late", L),
        ("offset b/a: early → late", L),
    ]);
    for r in rows {
        let d = &r.diagnostics;
        let pair = |a: (f64, f64), k: usize| format!("{} → {}", fixed(a.0, k), fixed(a.1, k));
        md.row(vec![
            r.env.clone(),
            r.loop_name.clone(),
            super::style::method_label(&r.method).to_string(),
            r.seed.to_string(),
            r.ending.to_string(),
            format!("{:.0}", d.final_return),
            pair(d.train_length, 0),
            pair(d.rhat_live, 2),
            pair(d.rhat_terminal, 2),
            pair(d.rhat_offset, 2),
        ]);
    }
    md
}

/// The [`offset_rows`] as a table: per constant `c`, both kinds of return statistics against
/// `c = 0`, and how the episodes went.
pub fn offset_table(rows: &[OffsetRow]) -> Table {
    use Align::{Left as L, Right as R};
    let stats = crate::stats::summary_header("c = 0");
    let mut columns: Vec<(&str, Align)> = vec![("c", R), ("seeds", R)];
    columns.extend(stats.iter().map(|h| (h.as_str(), R)));
    columns.extend([("train length: first 20k → last 20k", L), ("final eval length", R)]);
    let mut md = Table::new(&columns);
    for r in rows {
        let mut row = vec![format!("{}", r.c), r.seeds.to_string()];
        row.extend(crate::stats::summary_cells(&r.summary));
        row.push(format!("{} → {}", fixed(r.train_length.0, 0), fixed(r.train_length.1, 0)));
        row.push(fixed(r.final_eval_length, 0));
        md.row(row);
    }
    md
}

/// The loop study's tables: `figures/table_loop_{order,remedy,offset}.md` and their frames
/// `data/table_loop_*.parquet` (with the episode and offset diagnostics of the RLHF sets).
pub fn loop_tables(out: &Outputs) -> Result<Vec<Outcome>, FigureError> {
    let root = out.data_dir.join("loop");
    let runs = rlhf_runs(&root)?;
    let mut v = vec![];
    if runs.is_empty() && !root.join("offset").is_dir() {
        return Ok(vec![Outcome::Missing {
            name: "Loop study tables",
            needs: "runs under data/loop/ (`bash benches/loop_study.sh`)".into(),
        }]);
    }
    let (curves, stages) = (rlhf_curves_frame(&runs)?, rlhf_stages_frame(&runs)?);
    let pol = |source| FigureError::from(StoreError::Polars { path: root.clone(), source });
    for (set, with, about) in [
        (
            "order",
            None,
            "The paper preset (Table 5), 1M timesteps, under the authors' loop and under this port's original one.",
        ),
        (
            "remedy",
            Some(("order", 500_000.0)),
            "Hopper, 500k timesteps, the authors' loop with a remedy beyond the paper; the `authors` rows are the \
             `order` runs cut at 500k.",
        ),
    ] {
        let c = with_baseline(&curves, set, with).map_err(pol)?;
        if c.height() == 0 {
            continue;
        }
        let s = with_baseline(&stages, set, with).map_err(pol)?;
        let mut frame = runs_table_frame(&c, &s, set).map_err(pol)?;
        let members: Vec<RunMeta> = runs
            .iter()
            .filter(|r| {
                r.set == set
                    || with.is_some_and(|(from, _)| {
                        r.set == from
                            && r.config.ppo.env == crate::envs::EnvName::Hopper
                            && loop_label(&r.config) == "authors"
                    })
            })
            .cloned()
            .collect();
        let diag_rows = diagnostics(&members)?;
        let (mut diag, diag_table) =
            (diagnostics_frame(&diag_rows).map_err(pol)?, diagnostics_table(&diag_rows));
        let doc = TableDoc(vec![
            Block::Text(format!(
                "Loop study, `data/loop/{set}/`. {about} Loop: `authors` = lagged relabelling, sampled action \
                 input, buffer labels (the paper's code); `port` = fresh, clipped, env (this port's original \
                 loop); `+…` = a remedy beyond the paper."
            )),
            Block::Text(crate::stats::CAPTION.to_string()),
            Block::Table(super::tables::runs::runs_table_table(&frame).map_err(pol)?),
            Block::Text(format!(
                "How each run went. Ending (Hopper), by the mean \
                 length of the last {FINAL_EVALS} evaluation episodes: collapsed < 20 steps, full = 1000, else short. \
                 r̂ fit `r̂ ≈ a·r + b` over live steps, on the rewards PPO learned from (before any transform): \
                 medians over the 11th–40th stage (early, ≈ 20k–82k steps) and the last 10 (late); the offset b/a is \
                 in true-reward units (Hopper's mean live true reward ≈ 1.7 under a random policy). \
                 The `authors` runs in `remedy` are listed over their full 1M."
            )),
            Block::Table(diag_table),
        ]);
        v.push(write_table(
            "Loop study table",
            out.figure_dir.join(format!("table_loop_{set}.md")),
            &doc,
            Some((
                &mut frame,
                out.data_dir.join(format!("table_loop_{set}.parquet")),
                provenance("loop table", &set),
            )),
        )?);
        if set == "order" {
            let curves = offset_curves(&members)?;
            if !curves.is_empty() {
                let files = super::render_png_svg(
                    &out.figure_dir.join("loop_offset_hopper"),
                    (1300, 520),
                    &OffsetPlot(&curves),
                )?;
                v.push(Outcome::Wrote(super::FigureReport {
                    name: "Loop study: the Hopper collapse",
                    files,
                }));
            }
        }
        crate::store::write_derived(
            &mut diag,
            &out.data_dir.join(format!("table_loop_{set}_diagnostics.parquet")),
            &provenance("loop diagnostics", &set),
        )?;
    }
    if root.join("offset").is_dir() {
        let rows = offset_rows(&root.join("offset"))?;
        let (mut frame, table) = (offset_frame(&rows).map_err(pol)?, offset_table(&rows));
        let doc = TableDoc(vec![
            Block::Text(
                "PPO (SB3 defaults) on Hopper's true reward minus a constant c per step, 300k timesteps, \
                 `data/loop/offset/`: how much of the learned reward's failure an offset alone explains. Hopper's \
                 live-step true reward is ≈ 1 (alive) + progress − costs, so c ≥ 1 makes living cost."
                    .to_string(),
            ),
            Block::Text(crate::stats::CAPTION.to_string()),
            Block::Table(table),
        ]);
        v.push(write_table(
            "Loop study: the offset alone",
            out.figure_dir.join("table_loop_offset.md"),
            &doc,
            Some((
                &mut frame,
                out.data_dir.join("table_loop_offset.parquet"),
                provenance("offset table", &"offset"),
            )),
        )?);
    }
    Ok(v)
}

/// The Hopper collapse, run by run: the learned reward's offset `b/a` (left, first 300k steps;
/// clipped to ±6) and the training episode length (right), red for runs whose final policy
/// collapsed, blue for the others; solid the authors' loop, dashed the port's.
pub struct OffsetPlot<'a>(pub &'a [OffsetCurves]);

impl super::Plot for OffsetPlot<'_> {
    fn draw<DB: plotters::prelude::DrawingBackend>(
        &self,
        root: &plotters::prelude::DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<(), String> {
        use plotters::prelude::*;
        let e = |x: &dyn std::fmt::Display| x.to_string();
        let footer = "Hopper, the paper preset, 1M steps. Left: offset b/a of the fit r̂ ≈ a·r + b over live steps, \
                      per stage (true-reward units); grey line at 0. Right: mean training episode length per \
                      rollout. Red: the final policy collapsed (< 20 steps); blue: it did not. Solid: authors' loop; \
                      dashed: port's.";
        let body = super::style::with_footer(root, "Why Hopper collapses under a learned reward", footer)?;
        let panels = body.split_evenly((1, 2));
        let style =
            |c: &OffsetCurves| if c.collapsed { RGBColor(214, 39, 40) } else { RGBColor(31, 119, 180) };
        let mut left = ChartBuilder::on(&panels[0])
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..300_000.0, -6.0..6.0)
            .map_err(|x| e(&x))?;
        super::style::mesh(&mut left, "timesteps", "offset b/a")?;
        let mut right = ChartBuilder::on(&panels[1])
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(0.0..1_000_000.0, 0.0..1000.0)
            .map_err(|x| e(&x))?;
        super::style::mesh(&mut right, "timesteps", "training episode length")?;
        for c in self.0 {
            let colour = style(c);
            let off: Vec<(f64, f64)> =
                c.offset.iter().filter(|p| p.0 <= 300_000.0).map(|&(t, o)| (t, o.clamp(-6.0, 6.0))).collect();
            let width = if c.authors { 2 } else { 1 };
            if c.authors {
                left.draw_series(LineSeries::new(off, colour.stroke_width(width))).map_err(|x| e(&x))?;
                right
                    .draw_series(LineSeries::new(c.length.clone(), colour.stroke_width(width)))
                    .map_err(|x| e(&x))?;
            } else {
                left.draw_series(DashedLineSeries::new(off, 5, 4, colour.stroke_width(width)))
                    .map_err(|x| e(&x))?;
                right
                    .draw_series(DashedLineSeries::new(c.length.clone(), 5, 4, colour.stroke_width(width)))
                    .map_err(|x| e(&x))?;
            }
        }
        left.draw_series(LineSeries::new([(0.0, 0.0), (300_000.0, 0.0)], BLACK.mix(0.4)))
            .map_err(|x| e(&x))?;
        Ok(())
    }
}
