//! The loop study's tables and its offset figure, from the runs under `<data>/loop/`
//! ([`crate::analysis::loop_study`]).

use std::collections::BTreeMap;
use std::path::Path;

use polars::prelude::*;

use super::cells::fixed;
use super::table::{Align, Block, Table, TableDoc};
use super::{FigureError, Outcome, Outputs, provenance, write_table};
use crate::analysis::loop_study::offset_curves;
use crate::analysis::loop_study::{
    OffsetCurves, RunDiagnostics, ending, mean, method_name, read_cols, run_diagnostics, with_baseline,
};
use crate::analysis::{
    RunMeta, loop_label, rlhf_curves_frame, rlhf_runs, rlhf_stages_frame, runs_table_frame,
};
use crate::stats::{Curve, FINAL_EVALS, summarise};
use crate::store::{StoreError, finished_runs};
use crate::store::{col, file};

/// One row per RLHF run (task, loop, method, seed): how its Hopper episodes end, its final
/// return, the training episode length early and late, and the r̂ fit early and late, as a
/// frame and a table. Per run, not per group: seeds of one group can go opposite ways.
pub fn diagnostics_table(runs: &[RunMeta]) -> Result<(DataFrame, Table), StoreError> {
    let method = method_name;
    let mut rows: Vec<((String, String, String, u64), RunDiagnostics)> = vec![];
    for r in runs {
        let key =
            (r.config.ppo.env.as_str().to_string(), loop_label(&r.config), method(r), r.config.ppo.seed);
        rows.push((key, run_diagnostics(&r.dir)?));
    }
    rows.sort_by(|a, b| a.0.cmp(&b.0));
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
    let mut cols: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
    let (mut env_c, mut loop_c, mut method_c, mut seed_c, mut end_c) =
        (vec![], vec![], vec![], vec![], vec![]);
    for ((env, lp, m, seed), d) in &rows {
        let end = if env == "hopper" { ending(d.final_eval_length) } else { "–" };
        let pair = |a: (f64, f64), k: usize| format!("{} → {}", fixed(a.0, k), fixed(a.1, k));
        md.row(vec![
            env.clone(),
            lp.clone(),
            super::style::method_label(m).to_string(),
            seed.to_string(),
            end.to_string(),
            format!("{:.0}", d.final_return),
            pair(d.train_length, 0),
            pair(d.rhat_live, 2),
            pair(d.rhat_terminal, 2),
            pair(d.rhat_offset, 2),
        ]);
        for (name, x) in [
            ("final_return", d.final_return),
            ("final_eval_length", d.final_eval_length),
            ("train_length_early", d.train_length.0),
            ("train_length_late", d.train_length.1),
            ("rhat_live_early", d.rhat_live.0),
            ("rhat_live_late", d.rhat_live.1),
            ("rhat_terminal_early", d.rhat_terminal.0),
            ("rhat_terminal_late", d.rhat_terminal.1),
            ("rhat_offset_early", d.rhat_offset.0),
            ("rhat_offset_late", d.rhat_offset.1),
        ] {
            cols.entry(name).or_default().push(x);
        }
        env_c.push(env.clone());
        loop_c.push(lp.clone());
        method_c.push(m.clone());
        seed_c.push(*seed);
        end_c.push(end.to_string());
    }
    let mut columns = vec![
        Column::new("env".into(), env_c),
        Column::new("loop".into(), loop_c),
        Column::new("method".into(), method_c),
        Column::new("seed".into(), seed_c),
        Column::new("ending".into(), end_c),
    ];
    columns.extend(cols.into_iter().map(|(n, v)| Column::new(n.into(), v)));
    let df = DataFrame::new_infer_height(columns)
        .map_err(|source| StoreError::Polars { path: "diagnostics".into(), source })?;
    Ok((df, md))
}

/// The PPO runs of `offset/`: per constant `c`, both kinds of return statistics against
/// `c = 0`, and how the episodes went.
pub fn offset_table(root: &Path) -> Result<(DataFrame, Table), StoreError> {
    // Per offset: each run's evaluation curve (timesteps, return) and its diagnostics.
    type Runs = Vec<(Vec<(f64, f64)>, RunDiagnostics)>;
    let mut by_c: BTreeMap<u64, Runs> = BTreeMap::new();
    for dir in finished_runs(root)? {
        let path = dir.join(file::CONFIG);
        let text =
            std::fs::read_to_string(&path).map_err(|source| StoreError::Io { path: path.clone(), source })?;
        let config: crate::ppo::PpoConfig = toml::from_str(&text)
            .map_err(|e| StoreError::Invalid { path: path.clone(), message: e.to_string() })?;
        let c = read_cols(&dir, file::EVALS, &[col::TIMESTEPS, col::eval::MEAN_RETURN])?;
        let curve: Vec<(f64, f64)> = c[0].iter().copied().zip(c[1].iter().copied()).collect();
        by_c.entry(config.reward_offset.to_bits()).or_default().push((curve, run_diagnostics(&dir)?));
    }
    let mut keys: Vec<u64> = by_c.keys().copied().collect();
    keys.sort_by(|a, b| f64::from_bits(*a).total_cmp(&f64::from_bits(*b)));
    let zero: Option<Vec<Vec<(f64, f64)>>> =
        by_c.get(&0f64.to_bits()).map(|v| v.iter().map(|(c, _)| c.clone()).collect());
    use Align::{Left as L, Right as R};
    let stats = crate::stats::summary_header("c = 0");
    let mut columns: Vec<(&str, Align)> = vec![("c", R), ("seeds", R)];
    columns.extend(stats.iter().map(|h| (h.as_str(), R)));
    columns.extend([("train length: first 20k → last 20k", L), ("final eval length", R)]);
    let mut md = Table::new(&columns);
    let (mut c_col, mut seeds, mut paper, mut fin, mut lo, mut hi, mut len0, mut len1, mut evl) =
        (vec![], vec![], vec![], vec![], vec![], vec![], vec![], vec![], vec![]);
    for k in keys {
        let runs = &by_c[&k];
        let c = f64::from_bits(k);
        let curves: Vec<&Curve> = runs.iter().map(|(c, _)| c.as_slice()).collect();
        let base: Option<Vec<&Curve>> =
            zero.as_ref().filter(|_| c != 0.0).map(|z| z.iter().map(Vec::as_slice).collect());
        let s = summarise(&curves, base.as_deref());
        let d = |f: fn(&RunDiagnostics) -> f64| mean(runs.iter().map(|(_, d)| f(d)));
        let mut row = vec![format!("{c}"), runs.len().to_string()];
        row.extend(crate::stats::summary_cells(&s));
        row.push(format!("{} → {}", fixed(d(|d| d.train_length.0), 0), fixed(d(|d| d.train_length.1), 0)));
        row.push(fixed(d(|d| d.final_eval_length), 0));
        md.row(row);
        c_col.push(c);
        seeds.push(runs.len() as u32);
        paper.push(s.paper.map_or(f64::NAN, |p| p.best));
        fin.push(s.final_mean);
        lo.push(s.final_ci.lo);
        hi.push(s.final_ci.hi);
        len0.push(d(|d| d.train_length.0));
        len1.push(d(|d| d.train_length.1));
        evl.push(d(|d| d.final_eval_length));
    }
    let df = df!(
        "c" => c_col, "seeds" => seeds, "paper_return" => paper, "final_return" => fin, "final_ci_lo" => lo,
        "final_ci_hi" => hi, "train_length_early" => len0, "train_length_late" => len1, "final_eval_length" => evl,
    )
    .map_err(|source| StoreError::Polars { path: root.into(), source })?;
    Ok((df, md))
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
        let (mut diag, diag_table) = diagnostics_table(&members)?;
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
        let (mut frame, table) = offset_table(&root.join("offset"))?;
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
