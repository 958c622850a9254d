//! The PPO learning-parity studies of issue 31 (`benches/learning_parity.sh`), each under a
//! protocol fixed before its runs: how often PPO learns to hop on Hopper against SB3 on the same
//! env ([`crate::analysis::hop_rate`]), PPO's level on HalfCheetah against SB3's
//! ([`crate::analysis::cheetah_learning`]), and where Ant's plateau comes from
//! ([`crate::analysis::ant_placement`]), with the trained policies moved between the two
//! simulators ([`crate::analysis::policy_transfer`]). Each study folder under the learning folder
//! (`hop_rate/`, `cheetah/`, `ant_placement/`, `transfer/`) gives `data/parity_<study>.parquet`
//! (one row per run), `data/table_parity_<study>.parquet` (its comparison) and
//! `figures/table_parity_<study>.md`.

use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::table::{Align, Block, Table, TableDoc, write_doc};
use crate::store::{StoreError, write_derived};

/// Computes one study from the runs in its folder.
type StudyFn = fn(&Path) -> Result<Study, StoreError>;

/// The studies: folder and file stem, the heading the notebook shows, and how each is computed.
const STUDIES: [(&str, &str, StudyFn); 4] = [
    ("hop_rate", "How often PPO learns to hop (Hopper, 300k)", hop_rate),
    ("cheetah", "PPO's level on HalfCheetah (300k)", cheetah),
    ("ant_placement", "Where Ant's plateau comes from (1M)", ant_placement),
    ("transfer", "Trained policies on the other simulator", transfer),
];

/// One study computed from its runs: the per-run frame, the comparison frame, and its document.
struct Study {
    runs: DataFrame,
    table: DataFrame,
    doc: TableDoc,
}

/// Writes every study whose folder exists under `learning` (see the module doc); returns the
/// files written.
///
/// # Errors
/// [`StoreError`] when a run cannot be read or a file cannot be written.
pub fn write_learning_parity(out: &super::Outputs, learning: &Path) -> Result<Vec<PathBuf>, StoreError> {
    let mut files = vec![];
    for (stem, _, study) in STUDIES {
        let dir = learning.join(stem);
        if !dir.is_dir() {
            continue;
        }
        let mut s = study(&dir)?;
        let prov = crate::figures::provenance(&format!("parity_{stem}"), &serde_json::json!({ "runs": dir }));
        let (frame, tframe) = (
            out.data_dir.join(format!("parity_{stem}.parquet")),
            out.data_dir.join(format!("table_parity_{stem}.parquet")),
        );
        write_derived(&mut s.runs, &frame, &prov)?;
        write_derived(&mut s.table, &tframe, &prov)?;
        files.extend([frame, tframe]);
        files.extend(write_doc(&s.doc, &out.figure_dir.join(format!("table_parity_{stem}.md")))?);
    }
    Ok(files)
}

/// Every study whose folder exists under `learning`, each under its heading, computed from the
/// runs as `adapref parity` computes it (for the notebook).
///
/// # Errors
/// [`StoreError`] when a run cannot be read.
pub fn learning_parity_doc(learning: &Path) -> Result<TableDoc, StoreError> {
    let mut blocks = vec![];
    for (stem, heading, study) in STUDIES {
        let dir = learning.join(stem);
        if dir.is_dir() {
            blocks.push(Block::Heading(3, heading.into()));
            blocks.extend(study(&dir)?.doc.0);
        }
    }
    if blocks.is_empty() {
        blocks.push(Block::Text(format!(
            "No learning-parity study under {} yet: `benches/learning_parity.sh` runs them.",
            learning.display()
        )));
    }
    Ok(TableDoc(blocks))
}

fn polars_error(dir: &Path) -> impl Fn(PolarsError) -> StoreError + '_ {
    move |source| StoreError::Polars { path: dir.to_path_buf(), source }
}

fn hop_rate(dir: &Path) -> Result<Study, StoreError> {
    use crate::analysis::hop_rate::{hop_rate_frame, hop_rate_table_frame};
    let pol = polars_error(dir);
    let runs = hop_rate_frame(dir)?;
    let table = hop_rate_table_frame(&runs).map_err(&pol)?;
    let caption = format!(
        "Does adapref's PPO learn to hop as often as Stable-Baselines3's on the same env? Hopper, true reward, \
         300k timesteps, SB3's defaults; 10 deterministic evaluation episodes every 50k and 20 of the final \
         policy at the end; a seed hops when those 20 episodes' mean return is above 1500 (fixed before the \
         runs). SB3 runs on adapref's env through `adapref env-server`. {} Runs in `{}`; made by \
         `benches/learning_parity.sh hop-rate`, redrawn by `adapref parity`.",
        hop_rate_verdict(&table).map_err(&pol)?,
        dir.display()
    );
    let doc = TableDoc::captioned(caption, hop_rate_table(&table).map_err(&pol)?);
    Ok(Study { runs, table, doc })
}

fn cheetah(dir: &Path) -> Result<Study, StoreError> {
    use crate::analysis::cheetah_learning::{
        MARGIN, cheetah_comparison_frame, cheetah_learning_frame, cheetah_stacks_frame,
    };
    let pol = polars_error(dir);
    let runs = cheetah_learning_frame(dir)?;
    let stacks = cheetah_stacks_frame(&runs).map_err(&pol)?;
    let table = cheetah_comparison_frame(&runs).map_err(&pol)?;
    let caption = format!(
        "Does adapref's PPO reach SB3's level on HalfCheetah? PPO on the true reward, 300k timesteps, SB3's \
         defaults, both on adapref's env (SB3 through `adapref env-server`); 10 deterministic evaluation episodes \
         every 50k and 20 of the final policy at the end (fixed before the runs). Final: each seed's mean over \
         those 20 episodes. {} (the exact label-permutation test with its inverted 95% interval; `equivalent \
         within ±m` only by two one-sided tests, m = {:.0}% of SB3's mean). Runs in `{}`; made by \
         `benches/learning_parity.sh cheetah`, redrawn by `adapref parity`.",
        finals_comparisons_said(&table, &["SB3 − adapref PPO"]).map_err(&pol)?,
        100.0 * MARGIN,
        dir.display()
    );
    let doc = TableDoc::captioned(
        caption,
        finals_stacks_table(&stacks, &["adapref PPO", "SB3 2.3.2"]).map_err(&pol)?,
    );
    Ok(Study { runs, table, doc })
}

fn ant_placement(dir: &Path) -> Result<Study, StoreError> {
    use crate::analysis::ant_placement::{
        MARGIN, ant_comparisons_frame, ant_placement_frame, ant_stacks_frame, placement,
    };
    let pol = polars_error(dir);
    let runs = ant_placement_frame(dir)?;
    let stacks = ant_stacks_frame(&runs).map_err(&pol)?;
    let table = ant_comparisons_frame(&runs).map_err(&pol)?;
    let labels =
        ["adapref PPO on adapref's Ant", "SB3 2.3.2 on adapref's Ant", "SB3 2.3.2 on PyBullet's Ant"];
    let said = finals_comparisons_said(
        &table,
        &[
            "simulator (SB3 on PyBullet − SB3 on adapref's env)",
            "learner (SB3 − adapref PPO, both on adapref's env)",
        ],
    )
    .map_err(&pol)?;
    let caption = format!(
        "Where does Ant's plateau come from? PPO on Ant's true reward, 1M timesteps, SB3's defaults; 10 \
         deterministic evaluation episodes every 50k and 20 of the final policy at the end (fixed before the \
         runs). Final: each seed's mean over those 20 episodes. Comparisons by the exact label-permutation test \
         with its inverted 95% interval: {said}. `equivalent within ±m` only by two one-sided tests, m = {:.0}% of \
         SB3-on-PyBullet's mean. Placed in: **{}**. Runs in `{}`; made by `benches/learning_parity.sh \
         ant-placement`, redrawn by `adapref parity`.",
        100.0 * MARGIN,
        placement(&table).map_err(&pol)?,
        dir.display()
    );
    let doc = TableDoc::captioned(caption, finals_stacks_table(&stacks, &labels).map_err(&pol)?);
    Ok(Study { runs, table, doc })
}

fn transfer(dir: &Path) -> Result<Study, StoreError> {
    use crate::analysis::policy_transfer::{ENGINES, transfer_frame, transfer_table_frame};
    use Align::{Left as L, Right as R};
    let pol = polars_error(dir);
    let runs = transfer_frame(dir)?;
    let table = transfer_table_frame(&runs).map_err(&pol)?;
    let num = |k: &str| crate::store::num_column(&table, k).map_err(&pol);
    let strs = |k: &str| crate::store::str_column(&table, k).map_err(&pol);
    let (task, stack, on) = (strs("task")?, strs("stack")?, strs("trained_on")?);
    let (seed, retained) = (num("seed")?, num("retained")?);
    let returns: Vec<Vec<f64>> =
        ENGINES.iter().map(|e| num(&format!("return_{e}"))).collect::<Result<_, _>>()?;
    // Only the simulators some policy was run on get a column.
    let shown: Vec<usize> = (0..ENGINES.len()).filter(|&k| returns[k].iter().any(|r| !r.is_nan())).collect();
    let heads = ["on adapref's env", "on PyBullet's", "on PyBullet's, 16 substeps a step"];
    let mut columns = vec![("task", L), ("policy", L), ("trained on", L)];
    columns.extend(shown.iter().map(|&k| (heads[k], R)));
    columns.push(("retained on the other", R));
    let mut t = Table::new(&columns);
    let label = |s: &str| if s == "adapref" { "adapref PPO".to_string() } else { "SB3 2.3.2".to_string() };
    let cell = |x: f64| if x.is_nan() { "–".to_string() } else { format!("{x:.0}") };
    for i in 0..table.height() {
        let mut row = vec![
            task[i].clone(),
            format!("{}, seed {:.0}", label(&stack[i]), seed[i]),
            if on[i] == "pybullet" { "PyBullet's".into() } else { "adapref's env".into() },
        ];
        row.extend(shown.iter().map(|&k| cell(returns[k][i])));
        row.push(if retained[i].is_nan() { "–".into() } else { format!("{:.0}%", 100.0 * retained[i]) });
        t.row(row);
    }
    let caption = format!(
        "Trained PPO policies (the learning-parity runs' final policies) run deterministically on both \
         simulators, each from the same reset seeds on a given simulator: retained is the return on the other \
         simulator over the return on the one it was trained on. A gait that keeps its return is simulated \
         alike by both; one that loses it rests on where they differ, which the parity suite's recorded runs \
         (zero, random and replayed actions) do not visit. PyBullet at 16 substeps a step (the same 0.0165 s) \
         is the control for how much a return rests on the integration itself. Files in `{}`; made by \
         `benches/pybullet/cross_eval.py`, redrawn by `adapref parity`.",
        dir.display()
    );
    let doc = TableDoc::captioned(caption, t);
    Ok(Study { runs, table, doc })
}

/// [`hop_rate_table_frame`] as a table: per stack its seeds, hopping seeds with the rate and its
/// Clopper–Pearson 95% interval, and the median final return.
fn hop_rate_table(t: &DataFrame) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let mut table = Table::new(&[
        ("stack", L),
        ("seeds", R),
        ("hop (final 20-episode mean > 1500)", R),
        ("rate [95% CI]", R),
        ("median final return", R),
    ]);
    let stack = crate::store::str_column(t, "stack")?;
    let n = |k: &str| crate::store::num_column(t, k);
    let (seeds, hops, rate, lo, hi, med) =
        (n("seeds")?, n("hops")?, n("rate")?, n("ci_lo")?, n("ci_hi")?, n("median_return")?);
    for i in 0..t.height() {
        let label = if stack[i] == "adapref" { "adapref PPO" } else { "SB3 2.3.2 PPO on adapref's env" };
        table.row(vec![
            label.into(),
            format!("{:.0}", seeds[i]),
            format!("{:.0}", hops[i]),
            if rate[i].is_nan() {
                "–".into()
            } else {
                format!("{:.0}% [{:.0}%, {:.0}%]", 100.0 * rate[i], 100.0 * lo[i], 100.0 * hi[i])
            },
            if med[i].is_nan() { "–".into() } else { format!("{:.0}", med[i]) },
        ]);
    }
    Ok(table)
}

/// What the hop-rate comparison says, for a caption or the report: the Fisher p and the verdict
/// ("differs" at p < 0.05, else "undecided at this n": a non-significant difference is not
/// agreement), and the design's power at 50% against 85%.
pub fn hop_rate_verdict(t: &DataFrame) -> PolarsResult<String> {
    let p = crate::store::num_column(t, "fisher_p")?;
    let power = crate::store::num_column(t, "power")?;
    let (p, power) = (p.first().copied().unwrap_or(f64::NAN), power.first().copied().unwrap_or(f64::NAN));
    if p.is_nan() {
        return Ok("Not compared yet: both stacks need runs.".into());
    }
    let verdict = if p < crate::stats::ALPHA { "the rates **differ**" } else { "**undecided at this n**" };
    Ok(format!(
        "Fisher's exact p = {p:.3}: {verdict}. At these seed counts the test tells a 50% rate from 85% with \
         probability {:.0}% (its power at level {}).",
        100.0 * power,
        crate::stats::ALPHA
    ))
}

/// A learning-parity study's stacks as a table: per stack (labelled by `labels`) its seeds and
/// mean final return with the Student-t 95% interval ([`crate::analysis::finals_comparison::stacks_frame`]).
fn finals_stacks_table(stacks: &DataFrame, labels: &[&str]) -> PolarsResult<Table> {
    use Align::{Left as L, Right as R};
    let num = |k: &str| crate::store::num_column(stacks, k);
    let mut table = Table::new(&[("stack", L), ("seeds", R), ("final return [95% t CI]", R)]);
    let (seeds, m, lo, hi) = (num("seeds")?, num("mean")?, num("ci_lo")?, num("ci_hi")?);
    for i in 0..stacks.height() {
        let cell = if m[i].is_nan() {
            "–".into()
        } else if lo[i].is_nan() {
            format!("{:.0}", m[i])
        } else {
            format!("{:.0} [{:.0}, {:.0}]", m[i], lo[i], hi[i])
        };
        table.row(vec![labels[i].into(), format!("{:.0}", seeds[i]), cell]);
    }
    Ok(table)
}

/// A comparisons frame ([`crate::analysis::finals_comparison::comparisons_frame`]) in words, one
/// clause per row named by `names`: `name: diff [lo, hi], p, verdict`.
fn finals_comparisons_said(comparisons: &DataFrame, names: &[&str]) -> PolarsResult<String> {
    let num = |k: &str| crate::store::num_column(comparisons, k);
    let verdicts = crate::store::str_column(comparisons, "verdict")?;
    let (d, lo, hi, p) = (num("diff")?, num("ci_lo")?, num("ci_hi")?, num("p")?);
    let said: Vec<String> = names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            if d[i].is_nan() {
                format!("{name}: {}", verdicts[i])
            } else {
                let diff = crate::figures::cells::signed_ci(d[i], lo[i], hi[i], 0);
                format!("{name}: {diff}, p {:.3}, {}", p[i], verdicts[i])
            }
        })
        .collect();
    Ok(said.join("; "))
}
