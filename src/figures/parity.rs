//! PyBullet parity (issue 12, not a paper figure): for each task, PyBullet 3.2.7 beside adapref
//! under uniform random actions — the sorted episode lengths, the sorted episode returns, and
//! the mean reward terms per step — and the table of every comparison.

use plotters::coord::Shift;
use plotters::prelude::*;
use polars::prelude::*;

use super::style::{ADAPTIVE, BASELINE, FAMILY, Plot, QUADRATIC, render_png_svg, return_curves_chart};
use super::table::{Align, Table, TableDoc, write_doc};
use crate::analysis::parity::{learning_frame, learning_runs, parity_frame, seed_mean};
use crate::envs::parity::Parity;
use crate::store::{StoreError, write_derived};

/// Colour of PyBullet (the reference) in the parity figure.
const PYBULLET: RGBColor = BASELINE;

/// Colour of adapref in the parity figure.
const OURS: RGBColor = ADAPTIVE;

/// The parity table as markdown.
pub fn parity_table(parity: &[Parity]) -> String {
    parity_rows(parity).markdown() + "\n"
}

/// The parity table: per task and quantity, PyBullet's value, ours and their ratio.
pub fn parity_rows(parity: &[Parity]) -> Table {
    let mut t = Table::new(&[
        ("env", Align::Left),
        ("quantity", Align::Left),
        ("PyBullet 3.2.7", Align::Left),
        ("adapref", Align::Left),
        ("adapref / PyBullet", Align::Left),
    ]);
    for r in parity.iter().flat_map(|p| p.rows()) {
        t.row(vec![
            r.env.as_str().to_string(),
            r.quantity.to_string(),
            format!("{:.3}", r.pybullet),
            format!("{:.3}", r.adapref),
            format!("{:.2}", r.adapref / r.pybullet),
        ]);
    }
    t
}

/// The parity figure: one row per task.
pub struct ParityPlot<'a>(pub &'a [Parity]);

fn sorted(v: impl Iterator<Item = f64>) -> Vec<(f64, f64)> {
    let mut v: Vec<f64> = v.collect();
    v.sort_by(f64::total_cmp);
    let n = v.len().max(1) as f64;
    v.into_iter().enumerate().map(|(i, x)| ((i as f64 + 0.5) / n, x)).collect()
}

fn quantile_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    theirs: Vec<(f64, f64)>,
    ours: Vec<(f64, f64)>,
) -> Result<(), String> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let (lo, hi) =
        theirs.iter().chain(&ours).fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
    // A constant series (the cheetah's lengths are all 1000) still gets a readable axis.
    let pad = (0.05 * (hi - lo)).max(0.05 * hi.abs()).max(1.0);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FAMILY, 16))
        .margin(10)
        .x_label_area_size(34)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..1.0, (lo - pad)..(hi + pad))
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc("episode quantile")
        .x_labels(5)
        .y_label_formatter(&|y| format!("{y:.0}"))
        .light_line_style(WHITE.mix(0.0))
        .label_style((FAMILY, 12))
        .axis_desc_style((FAMILY, 13))
        .draw()
        .map_err(|x| e(&x))?;
    let n = (theirs.len(), ours.len());
    chart
        .draw_series(LineSeries::new(theirs, PYBULLET.stroke_width(2)))
        .map_err(|x| e(&x))?
        .label(format!("PyBullet ({} ep.)", n.0))
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], PYBULLET.stroke_width(2)));
    chart
        .draw_series(LineSeries::new(ours, OURS.stroke_width(2)))
        .map_err(|x| e(&x))?
        .label(format!("adapref ({} ep.)", n.1))
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], OURS.stroke_width(2)));
    chart
        .configure_series_labels()
        .label_font((FAMILY, 12))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.3))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|x| e(&x))
}

fn terms_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Parity) -> Result<(), String> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let t = |m: crate::envs::parity::MeanTerms| [m.alive, m.progress, m.electricity, m.joints_at_limit];
    let (a, b) = (t(p.pybullet.random.mean_terms), t(p.adapref.random.mean_terms));
    let (lo, hi) = a.iter().chain(&b).fold((0.0f64, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
    let pad = 0.1 * (hi - lo).max(0.1);
    let names = ["alive", "progress", "electricity", "joints@limit"];
    let mut chart = ChartBuilder::on(area)
        .caption(format!("{}: reward terms per step (random)", p.env.as_str()), (FAMILY, 16))
        .margin(10)
        .x_label_area_size(34)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..4.0, (lo - pad)..(hi + pad))
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(5)
        .x_label_formatter(&|x: &f64| {
            names.get(x.floor() as usize).map(|s| s.to_string()).unwrap_or_default()
        })
        .y_label_formatter(&|y| format!("{y:.2}"))
        .light_line_style(WHITE.mix(0.0))
        .label_style((FAMILY, 12))
        .draw()
        .map_err(|x| e(&x))?;
    for (k, (vals, colour)) in [(a, PYBULLET), (b, OURS)].into_iter().enumerate() {
        chart
            .draw_series(vals.iter().enumerate().map(|(i, &v)| {
                let x0 = i as f64 + 0.15 + 0.35 * k as f64;
                Rectangle::new([(x0, 0.0), (x0 + 0.33, v)], colour.filled())
            }))
            .map_err(|x| e(&x))?;
    }
    Ok(())
}

impl Plot for ParityPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let rows = root.split_evenly((self.0.len().max(1), 3));
        for (p, cells) in self.0.iter().zip(rows.chunks(3)) {
            let len = |r: &crate::envs::parity::Reference| {
                sorted(r.random.episode_lengths.iter().map(|&l| l as f64))
            };
            let ret = |r: &crate::envs::parity::Reference| sorted(r.random.episode_returns.iter().copied());
            let env = p.env.as_str();
            quantile_panel(
                &cells[0],
                &format!("{env}: episode length (random)"),
                len(&p.pybullet),
                len(&p.adapref),
            )?;
            quantile_panel(
                &cells[1],
                &format!("{env}: episode return (random)"),
                ret(&p.pybullet),
                ret(&p.adapref),
            )?;
            terms_panel(&cells[2], p)?;
        }
        Ok(())
    }
}

/// Writes `data/parity_pybullet.parquet`, `figures/parity_pybullet.{png,svg}` and
/// `figures/table_parity_pybullet.md`.
///
/// # Errors
/// [`StoreError`] when a file cannot be written.
pub fn write_parity(out: &super::Outputs, parity: &[Parity]) -> Result<super::FigureReport, StoreError> {
    let mut df = parity_frame(parity);
    let envs: Vec<&str> = parity.iter().map(|p| p.env.as_str()).collect();
    let sims: Vec<&str> = parity.iter().map(|p| p.sim.as_str()).collect();
    let prov = crate::figures::provenance(
        "parity_pybullet",
        &serde_json::json!({ "envs": envs, "sims": sims, "pybullet": "3.2.7" }),
    );
    let frame = out.data_dir.join("parity_pybullet.parquet");
    write_derived(&mut df, &frame, &prov)?;
    let mut files = vec![frame];
    let height = 300 * parity.len().max(1) as u32;
    files.extend(render_png_svg(
        &out.figure_dir.join("parity_pybullet"),
        (1500, height),
        &ParityPlot(parity),
    )?);
    let mut sims = sims;
    sims.dedup();
    let caption = format!(
        "PyBullet 3.2.7 beside adapref (rapier model `{}`): zero torque (seeds 0-9, one episode each), uniform \
         random actions (as many steps as PyBullet's >= 200 episodes), and the committed action file replayed \
         from PyBullet's own reset angles. Regenerate with `adapref parity` (`--sim` for another model).",
        sims.join("`, `")
    );
    let doc = TableDoc::captioned(caption, parity_rows(parity));
    files.extend(write_doc(&doc, &out.figure_dir.join("table_parity_pybullet.md"))?);
    Ok(super::FigureReport { name: "PyBullet parity", files })
}

/// Per stack and task: seeds, the paper's statistic (maximum over evaluation times of the
/// seed-mean curve) and the final return (mean of each seed's last 5 evaluations, mean over
/// seeds), as a table.
pub fn learning_table(df: &DataFrame) -> Table {
    use Align::{Left as L, Right as R};
    let stats = crate::stats::summary_header("SB3 on PyBullet");
    let mut columns: Vec<(&str, Align)> = vec![("env", L), ("stack", L), ("seeds", R), ("timesteps", R)];
    columns.extend(stats.iter().map(|h| (h.as_str(), R)));
    columns.push(("final return per seed", L));
    let mut t = Table::new(&columns);
    let runs = learning_runs(df).unwrap_or_default();
    for ((e, st), seeds) in &runs {
        let curves: Vec<&[(f64, f64)]> = seeds.values().map(Vec::as_slice).collect();
        let base: Option<Vec<&[(f64, f64)]>> = runs
            .get(&(e.clone(), "SB3 on PyBullet".to_string()))
            .filter(|_| st != "SB3 on PyBullet")
            .map(|b| b.values().map(Vec::as_slice).collect());
        let sum = crate::stats::summarise(&curves, base.as_deref());
        let last_t = seeds.values().flatten().fold(0.0f64, |m, p| m.max(p.0));
        let per: Vec<String> = crate::stats::finals(&curves).iter().map(|f| format!("{f:.0}")).collect();
        let mut row = vec![e.clone(), st.clone(), seeds.len().to_string(), format!("{:.0}k", last_t / 1e3)];
        row.extend(crate::stats::summary_cells(&sum));
        row.push(per.join(" / "));
        t.row(row);
    }
    t
}

/// The learning figure: one panel per task, mean evaluation return against timesteps for each
/// stack (thin lines: seeds).
pub struct LearningPlot<'a>(pub &'a DataFrame);

impl Plot for LearningPlot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |x: &dyn std::fmt::Display| x.to_string();
        root.fill(&WHITE).map_err(|x| e(&x))?;
        let runs = learning_runs(self.0).map_err(|x| e(&x))?;
        let mut envs: Vec<&String> = runs.keys().map(|(env, _)| env).collect();
        envs.dedup();
        let areas = root.split_evenly((1, envs.len().max(1)));
        for (area, name) in areas.iter().zip(envs) {
            let pts = runs.iter().filter(|((env, _), _)| env == name).flat_map(|(_, s)| s.values().flatten());
            let (x1, y0, y1) =
                pts.fold((1.0f64, f64::MAX, f64::MIN), |(a, b, c), &(t, r)| (a.max(t), b.min(r), c.max(r)));
            let caption = format!("{name}: PPO on the true reward");
            let mut chart =
                return_curves_chart(area, &caption, x1, (y0, y1), &|x| format!("{:.0}k", x / 1e3))?;
            for (st, colour) in
                [("SB3 on PyBullet", PYBULLET), ("adapref", OURS), ("SB3 on adapref", QUADRATIC)]
            {
                let Some(seeds) = runs.get(&(name.clone(), st.to_string())) else { continue };
                for pts in seeds.values() {
                    chart
                        .draw_series(LineSeries::new(pts.clone(), colour.mix(0.3).stroke_width(1)))
                        .map_err(|x| e(&x))?;
                }
                let mean = seed_mean(seeds).into_iter().map(|(t, r, _)| (t, r));
                chart
                    .draw_series(LineSeries::new(mean, colour.stroke_width(3)))
                    .map_err(|x| e(&x))?
                    .label(format!("{st} ({} seeds)", seeds.len()))
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 22, y)], colour.stroke_width(3)));
            }
            chart
                .configure_series_labels()
                .label_font((FAMILY, 13))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.3))
                .position(SeriesLabelPosition::LowerRight)
                .draw()
                .map_err(|x| e(&x))?;
        }
        Ok(())
    }
}

/// Writes `data/parity_learning.parquet`, `figures/parity_learning.{png,svg}` and
/// `figures/table_parity_learning.md` from the runs under `dir`.
///
/// # Errors
/// [`StoreError`] when a run cannot be read or a file cannot be written.
pub fn write_learning(
    out: &super::Outputs,
    dir: &std::path::Path,
) -> Result<super::FigureReport, StoreError> {
    let mut df = learning_frame(dir)?;
    let prov = crate::figures::provenance("parity_learning", &serde_json::json!({ "runs": dir }));
    let frame = out.data_dir.join("parity_learning.parquet");
    write_derived(&mut df, &frame, &prov)?;
    let mut files = vec![frame];
    files.extend(render_png_svg(&out.figure_dir.join("parity_learning"), (1300, 420), &LearningPlot(&df))?);
    let caption = format!(
        "PPO with SB3 defaults on the true reward: adapref on its rapier env vs Stable-Baselines3 2.3.2 on \
         PyBullet 3.2.7 (the same protocol: 20 deterministic evaluation episodes every 10k timesteps). \
         Runs in `{}`; regenerate with `adapref parity`. {}",
        dir.display(),
        crate::stats::CAPTION,
    );
    let doc = TableDoc::captioned(caption, learning_table(&df));
    files.extend(write_doc(&doc, &out.figure_dir.join("table_parity_learning.md"))?);
    Ok(super::FigureReport { name: "PyBullet parity: learning", files })
}
