//! `REPORT.md`: the reproduction report of the paper, generated from the committed frames.
//!
//! The main job (`cargo run --release`) writes it after the figures and tables it cites, from
//! the table frames they saved (`data/paper/table*_paper.parquet`, the τ claims, the signal
//! tables, the language paired table, the parity and peer tables) and, for Figure 8's ρ0
//! comparison, from the finished runs' evaluation frames. Nothing in it is typed by hand: the
//! prose around the numbers states what each number is, never what it is. A test regenerates
//! the report and compares it with the committed file (`tests/report_is_current.rs`).
//!
//! Every comparison carries the verdict of [`crate::stats::Verdict::of`] (the rule in
//! [`crate::stats::RULE`]): an exact permutation test over seeds, its inverted 95% interval and,
//! where a table forms a family, Holm's adjustment.

use std::path::{Path, PathBuf};

use polars::prelude::DataFrame;

use crate::analysis::paper_tables::PAPER_TABLES;
use crate::figures::table::{Align, Block, Table, TableDoc};
use crate::figures::{FigureError, Outcome};
use crate::stats::{Claim, Interval, Verdict, p_value};
use crate::store::{num_column, read_parquet, str_column, write_atomic};

/// The report's file name, at the root beside `data/` and `figures/`.
pub const REPORT_FILE: &str = "REPORT.md";

/// The command that runs (or resumes) the paper-scale robotic study.
const ROBOTIC_RUNS: &str =
    "adapref figures --rerun paper --rlhf-only --data-dir data/paper --figure-dir figures/paper";
/// The command that runs (or resumes) the language study.
const LANG_RUNS: &str = "adapref dpo-study --scale paper";
/// The command that redraws every figure and table and this report from the committed runs.
const REGENERATE: &str = "cargo run --release";

/// A frame read from disk, or none; cells read by column name, NaN or "" where a column or the
/// frame is missing.
struct Frame(Option<DataFrame>);

impl Frame {
    fn read(path: &Path) -> Result<Self, FigureError> {
        Ok(Frame(if path.exists() { Some(read_parquet(path)?.0) } else { None }))
    }

    fn len(&self) -> usize {
        self.0.as_ref().map_or(0, DataFrame::height)
    }

    fn num(&self, i: usize, c: &str) -> f64 {
        self.0
            .as_ref()
            .and_then(|d| num_column(d, c).ok())
            .and_then(|v| v.get(i).copied())
            .unwrap_or(f64::NAN)
    }

    fn text(&self, i: usize, c: &str) -> String {
        self.0
            .as_ref()
            .and_then(|d| str_column(d, c).ok())
            .and_then(|v| v.get(i).cloned())
            .unwrap_or_default()
    }

    /// The first row whose string columns hold these values.
    fn find(&self, keys: &[(&str, &str)]) -> Option<usize> {
        (0..self.len()).find(|&i| keys.iter().all(|(c, v)| self.text(i, c) == *v))
    }
}

/// A task's name as the paper writes it.
fn task(env: &str) -> &str {
    match env {
        "half-cheetah" => "HalfCheetah",
        "ant" => "Ant",
        "hopper" => "Hopper",
        other => other,
    }
}

/// A method's name as the paper writes it.
fn method(m: &str) -> &str {
    match m {
        "pref" => "Pref",
        "ada-pref" => "Ada-Pref",
        "ada-pref-quad" => "Ada-Pref-Quad",
        other => other,
    }
}

fn num(x: f64, d: usize) -> String {
    crate::figures::cells::fixed(x, d)
}

fn signed(x: f64, d: usize) -> String {
    if x.is_nan() { "–".into() } else { format!("{x:+.d$}") }
}

/// `x [lo, hi]`, signed.
fn ci(x: f64, lo: f64, hi: f64, d: usize) -> String {
    crate::figures::cells::signed_ci(x, lo, hi, d)
}

/// `p` and, when given, its Holm adjustment: `0.015 (Holm 0.118)`.
fn p_holm(p: f64, holm: f64) -> String {
    if holm.is_nan() { p_value(p) } else { format!("{} (Holm {})", p_value(p), p_value(holm)) }
}

/// A verdict in bold, as every table writes it.
fn bold(v: &str) -> String {
    if v.is_empty() { "–".into() } else { format!("**{v}**") }
}

/// `seeds × steps` of a set, e.g. `10 × 3M`.
fn runs_label(seeds: f64, budget: f64) -> String {
    if seeds.is_nan() {
        return "–".into();
    }
    let b = if budget.is_nan() {
        "?".to_string()
    } else if budget >= 1e6 && (budget / 1e6).fract() == 0.0 {
        format!("{}M", budget / 1e6)
    } else {
        format!("{}k", (budget / 1e3).round())
    };
    format!("{seeds:.0} seeds × {b}")
}

/// The verdict of a difference about a claim, by the house rule.
fn verdict(diff: f64, p: f64, lo: f64, hi: f64, claim: Claim) -> &'static str {
    if diff.is_nan() { "" } else { Verdict::of(diff, p, Interval { lo, hi }, claim).as_str() }
}

/// Builds the report. `data_dir` holds the frames (`data/`, with the paper-scale study in
/// `data/paper/`); `figures` is the figures folder as the report links it (`figures`).
///
/// # Errors
/// A frame that exists but cannot be read.
pub fn reproduction_report(data_dir: &Path, figures: &str) -> Result<TableDoc, FigureError> {
    let paper = data_dir.join(crate::figures::PAPER_STUDY);
    let tables: Vec<Frame> = PAPER_TABLES
        .iter()
        .map(|t| Frame::read(&paper.join(format!("{}.parquet", t.id))))
        .collect::<Result<_, _>>()?;
    let tau = |set: &str| Frame::read(&paper.join(format!("table_tau_claims_{set}.parquet")));
    let (tau1, tau2) = (tau("seg1")?, tau("seg1-acc")?);
    let lang = Frame::read(&data_dir.join("table_lang_paired.parquet"))?;
    let rho0 = rho0_comparisons(&paper)?;
    let beyond = beyond_rows(&paper)?;
    let peers = peer_frames(&paper)?;

    let mut b = vec![
        Block::Heading(1, "Reproduction report: Adaptive Preference Scaling for RLHF (Hong et al., 2024)".into()),
        Block::Text(format!(
            "Generated by `{REGENERATE}` from the frames committed under `data/` (adapref {}); never edited by \
             hand, and `tests/report_is_current.rs` fails when this file is stale. Each claim of the paper has \
             its number, ours, the interval and test that decide it, the verdict, the figure, the runs and \
             the command that regenerates it. The rule: {}.",
            env!("CARGO_PKG_VERSION"),
            crate::stats::RULE
        )),
        Block::Heading(2, "Summary".into()),
        Block::Text(
            "**Return and accuracy, Tables 1–4 and the quadratic table.** Ada-Pref (or Ada-Pref-Quad) minus Pref. \
             Return: ΔR̂, the difference of the paper's statistic (the highest seed-mean evaluation). Accuracy: the \
             reward models' test accuracy in points; the paper claims it comparable under criterion 1 (Tables 1, 3 \
             and the quadratic table) and better under criterion 2 (Tables 2 and 4: the claim is the published difference's sign), and a comparable claim is only \
             contradicted (`differs`) by a significant difference, never confirmed by a non-significant one. Each with its 95% interval (the inverted permutation test), \
             the permutation p, and Holm's adjustment over the table's 9 tests."
                .into(),
        ),
        Block::Table(summary_paper_tables(&tables)),
        Block::Text("**The other claims**, and the studies beyond the paper.".into()),
        Block::Table(summary_other(&tau1, &tau2, &rho0, &lang, &beyond)),
    ];
    b.extend(instrument(data_dir, &peers, figures)?);
    b.extend(limits(&tables));
    for (t, f) in PAPER_TABLES.iter().zip(&tables) {
        b.extend(paper_table_section(t, f, figures));
    }
    b.extend(tau_section(&tau1, &tau2, figures));
    b.extend(rho0_section(&rho0, figures));
    b.extend(language_section(&lang, figures));
    b.extend(beyond_section(&beyond, figures));
    b.extend(peer_section(&peers, figures));
    Ok(TableDoc(b))
}

/// The report's first part: its title, how it was made and the two summary tables (what a
/// notebook shows; the same blocks [`reproduction_report`] opens with).
///
/// # Errors
/// As [`reproduction_report`].
pub fn reproduction_summary(data_dir: &Path, figures: &str) -> Result<TableDoc, FigureError> {
    let mut doc = reproduction_report(data_dir, figures)?;
    let end =
        doc.0.iter().position(|b| matches!(b, Block::Heading(2, t) if t.starts_with("What the instrument")));
    doc.0.truncate(end.unwrap_or(doc.0.len()));
    Ok(doc)
}

/// One section of the report: the blocks from the level-2 heading that starts with `heading`
/// (e.g. `"Figure 8"`) to the next level-2 heading; empty when there is none.
///
/// # Errors
/// As [`reproduction_report`].
pub fn reproduction_section(data_dir: &Path, figures: &str, heading: &str) -> Result<TableDoc, FigureError> {
    let doc = reproduction_report(data_dir, figures)?;
    let start = doc.0.iter().position(|b| matches!(b, Block::Heading(2, t) if t.starts_with(heading)));
    let Some(start) = start else { return Ok(TableDoc::default()) };
    let len = doc.0[start + 1..]
        .iter()
        .position(|b| matches!(b, Block::Heading(2, _)))
        .map_or(doc.0.len() - start, |n| n + 1);
    Ok(TableDoc(doc.0[start..start + len].to_vec()))
}

/// Writes [`reproduction_report`] to `<root>/REPORT.md` (the figures under `<root>/figures`).
///
/// # Errors
/// A frame that cannot be read, or a failed write.
pub fn write_reproduction_report(data_dir: &Path, root: &Path) -> Result<Outcome, FigureError> {
    let doc = reproduction_report(data_dir, "figures")?;
    let path = root.join(REPORT_FILE);
    write_atomic(&path, doc.markdown().as_bytes())?;
    Ok(Outcome::Wrote(crate::figures::FigureReport { name: "The reproduction report", files: vec![path] }))
}

/// One summary row per task of each paper table: return and accuracy, paper vs ours.
fn summary_paper_tables(tables: &[Frame]) -> Table {
    let mut t = Table::new(&[
        ("claim", Align::Left),
        ("runs", Align::Left),
        ("ΔR̂ paper", Align::Right),
        ("ΔR̂ ours [95% CI]", Align::Right),
        ("p (Holm)", Align::Right),
        ("return verdict", Align::Left),
        ("Δ accuracy paper (claim)", Align::Right),
        ("Δ accuracy ours [95% CI]", Align::Right),
        ("p (Holm)", Align::Right),
        ("accuracy verdict", Align::Left),
    ]);
    for (spec, f) in PAPER_TABLES.iter().zip(tables) {
        let name = spec.title.split(" (").next().unwrap_or(spec.title);
        for i in (0..f.len()).filter(|&i| f.text(i, "method") == spec.adaptive) {
            let acc = accuracy_verdict(spec, f, i);
            t.row(vec![
                format!("{name} · {}", task(&f.text(i, "env"))),
                runs_label(f.num(i, "seeds"), f.num(i, "budget")),
                signed(f.num(i, "published_gain"), 0),
                ci(f.num(i, "paper_gain"), f.num(i, "paper_gain_lo"), f.num(i, "paper_gain_hi"), 0),
                p_holm(f.num(i, "paper_gain_p"), f.num(i, "paper_gain_holm")),
                bold(&f.text(i, "verdict")),
                format!(
                    "{} ({})",
                    signed(f.num(i, "published_accuracy_gain"), 2),
                    if claims_comparable_accuracy(spec) { "comparable" } else { "its sign" }
                ),
                ci(f.num(i, "accuracy_gain"), f.num(i, "accuracy_gain_lo"), f.num(i, "accuracy_gain_hi"), 2),
                p_holm(f.num(i, "accuracy_gain_p"), f.num(i, "accuracy_gain_holm")),
                bold(acc),
            ]);
        }
    }
    t
}

/// Whether a paper table claims the two losses' accuracies comparable (criterion 1: Tables 1
/// and 3 and the quadratic table, "achieves comparable preference accuracy") or Ada-Pref's
/// higher (criterion 2: Tables 2 and 4, "outperforms Pref in terms of both preference accuracy
/// and return", read as the published difference).
fn claims_comparable_accuracy(spec: &crate::analysis::paper_tables::PaperTable) -> bool {
    !spec.set.ends_with("-acc")
}

/// The accuracy verdict of row `i`: for a directional claim the house rule; for "comparable",
/// `differs (higher|lower)` where the permutation test rejects and otherwise `inconclusive`
/// (no equivalence margin was fixed before the runs, so a non-significant difference is not
/// called agreement).
fn accuracy_verdict(spec: &crate::analysis::paper_tables::PaperTable, f: &Frame, i: usize) -> &'static str {
    let (d, p, lo, hi) = (
        f.num(i, "accuracy_gain"),
        f.num(i, "accuracy_gain_p"),
        f.num(i, "accuracy_gain_lo"),
        f.num(i, "accuracy_gain_hi"),
    );
    if d.is_nan() {
        ""
    } else if !claims_comparable_accuracy(spec) {
        verdict(d, p, lo, hi, Claim::gain(f.num(i, "published_accuracy_gain")))
    } else if p < crate::stats::ALPHA {
        if d > 0.0 { "differs (higher)" } else { "differs (lower)" }
    } else {
        "inconclusive"
    }
}

/// Figure 8's comparison on Ant: Ada-Pref's final return at ρ0 = 0.1 (the `seg1` runs) against
/// ρ0 = 0.3 and 0.5 (the `rho0` runs), the paper finding smaller ρ0 better.
struct Rho0 {
    rho0: f64,
    seeds: usize,
    mean: f64,
    base_seeds: usize,
    base_mean: f64,
    c: crate::stats::Comparison,
}

fn rho0_comparisons(paper: &Path) -> Result<Vec<Rho0>, FigureError> {
    use crate::analysis::{RlhfFrames, select, summarise_curves};
    use polars::prelude::*;
    let curves = RlhfFrames::read_or_build(paper)?.curves;
    if curves.height() == 0 {
        return Ok(vec![]);
    }
    let ada = select(&curves, "", "ant", "ada-pref")?;
    // Each seed's final return, per ρ0 and set (a set's runs of one ρ0 summarised on their own:
    // `rho0` holds several ρ0 under the same seeds).
    let finals = |set: &str, rho: f64| -> Result<Vec<f64>, FigureError> {
        let group = ada.filter(&ada.column("rho0")?.f64()?.equal(rho))?;
        Ok(summarise_curves(&group, set, "ant", "ada-pref")?
            .map(|s| {
                s.curves.iter().map(|c| crate::stats::final_return(c, crate::stats::FINAL_EVALS)).collect()
            })
            .unwrap_or_default())
    };
    let mut rhos = crate::store::num_column(&select(&ada, "rho0", "", "")?, "rho0")?;
    rhos.sort_by(f64::total_cmp);
    rhos.dedup();
    let base = finals("seg1", 0.1)?;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let mut out = vec![];
    for rho in rhos.into_iter().filter(|_| !base.is_empty()) {
        let y = finals("rho0", rho)?;
        out.push(Rho0 {
            rho0: rho,
            seeds: y.len(),
            mean: mean(&y),
            base_seeds: base.len(),
            base_mean: mean(&base),
            c: crate::stats::compare_means(&base, &y, Claim::direction(true), false, 0),
        });
    }
    Ok(out)
}

/// A study beyond the paper: Ada-Pref − Pref final return from its signal table.
struct Beyond {
    set: &'static str,
    what: &'static str,
    frame: Frame,
    runs: Frame,
}

const BEYOND: [(&str, &str); 5] = [
    ("remedy", "Hopper with r̂ shifted so that live steps are non-negative (the loop study's remedy)"),
    ("noisy", "HalfCheetah with a noisy teacher (B-Pref: rationality β 1, mistake rate 0.1)"),
    ("noisy-rho0", "the noisy teacher with Ada-Pref at ρ0 0.1, where its τ can leave τ0"),
    ("standardize", "HalfCheetah with r̂ standardised per rollout, both losses (a diagnostic of Table 1)"),
    (
        "matched",
        "HalfCheetah, Ada-Pref with Pref's reward-model epochs and learning rate (a diagnostic of Table 1)",
    ),
];

fn beyond_rows(paper: &Path) -> Result<Vec<Beyond>, FigureError> {
    BEYOND
        .iter()
        .map(|(set, what)| {
            Ok(Beyond {
                set,
                what,
                frame: Frame::read(&paper.join(format!("table_signal_{set}.parquet")))?,
                runs: Frame::read(&paper.join(format!("table_runs_{set}.parquet")))?,
            })
        })
        .collect()
}

/// The peer tables `table_peer_authors_<budget>.parquet`, by budget.
fn peer_frames(paper: &Path) -> Result<Vec<(String, Frame)>, FigureError> {
    let mut v = vec![];
    if let Ok(dir) = std::fs::read_dir(paper) {
        let mut names: Vec<PathBuf> = dir
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension().is_some_and(|e| e == "parquet")
                    && p.file_stem().is_some_and(|s| s.to_string_lossy().starts_with("table_peer_authors_"))
            })
            .collect();
        names.sort();
        for p in names {
            let budget = p
                .file_stem()
                .map(|s| s.to_string_lossy().trim_start_matches("table_peer_authors_").to_string())
                .unwrap_or_default();
            v.push((budget, Frame::read(&p)?));
        }
    }
    Ok(v)
}

/// The summary of every claim outside the four tables.
fn summary_other(tau1: &Frame, tau2: &Frame, rho0: &[Rho0], lang: &Frame, beyond: &[Beyond]) -> Table {
    let mut t = Table::new(&[
        ("claim", Align::Left),
        ("runs", Align::Left),
        ("paper", Align::Left),
        ("ours [95% CI]", Align::Right),
        ("test, p (Holm)", Align::Right),
        ("verdict", Align::Left),
    ]);
    for (label, f) in [("Table 5 settings", tau1), ("Table 6 settings", tau2)] {
        for i in 0..f.len() {
            let who = format!("{} {}", task(&f.text(i, "env")), method(&f.text(i, "method")));
            let seeds = format!("{:.0} seeds", f.num(i, "seeds"));
            t.row(vec![
                format!("τ rises with preference strength · {who} · {label}"),
                seeds.clone(),
                "rises".into(),
                format!(
                    "Spearman {}",
                    ci(f.num(i, "spearman"), f.num(i, "spearman_lo"), f.num(i, "spearman_hi"), 2)
                ),
                format!("one-sample t, {}", p_holm(f.num(i, "spearman_p"), f.num(i, "spearman_holm"))),
                bold(&f.text(i, "tau_verdict")),
            ]);
            t.row(vec![
                format!("learned gap larger on the strongest pairs · {who} · {label}"),
                seeds,
                "larger".into(),
                ci(
                    f.num(i, "rel_gap_strong_diff"),
                    f.num(i, "rel_gap_strong_lo"),
                    f.num(i, "rel_gap_strong_hi"),
                    2,
                ),
                format!(
                    "permutation, {}",
                    p_holm(f.num(i, "rel_gap_strong_p"), f.num(i, "rel_gap_strong_holm"))
                ),
                bold(&f.text(i, "gap_verdict")),
            ]);
        }
    }
    if let Some(i) = tau1.find(&[("env", "ant"), ("method", "ada-pref")]) {
        let share = |c: &str, lo: &str, hi: &str, paper: &str| {
            let (x, l, h, p) = (tau1.num(i, c), tau1.num(i, lo), tau1.num(i, hi), tau1.num(i, paper));
            let v = if p.is_nan() || x.is_nan() {
                ""
            } else if l <= p && p <= h {
                "consistent"
            } else {
                "not reproduced"
            };
            (
                format!("~{:.0}%", 100.0 * p),
                format!("{:.0}% [{:.0}, {:.0}]", 100.0 * x, 100.0 * l, 100.0 * h),
                v,
            )
        };
        for (name, cols) in [
            (
                "share of τ at τmax, Ant (Figure 4)",
                ("at_tau_max", "at_tau_max_lo", "at_tau_max_hi", "paper_at_tau_max"),
            ),
            ("share of τ at τ0, Ant (Figure 4)", ("at_tau0", "at_tau0_lo", "at_tau0_hi", "paper_at_tau0")),
        ] {
            let (p, ours, v) = share(cols.0, cols.1, cols.2, cols.3);
            t.row(vec![
                name.into(),
                format!("{:.0} seeds", tau1.num(i, "seeds")),
                p,
                ours,
                "t interval holds the paper's share?".into(),
                bold(v),
            ]);
        }
    }
    for r in rho0 {
        t.row(vec![
            format!("smaller ρ0 is better · Ant · ρ0 0.1 − ρ0 {} (Figure 8)", r.rho0),
            format!("{} + {} seeds × 3M", r.base_seeds, r.seeds),
            "ρ0 0.1 above".into(),
            ci(r.c.diff, r.c.ci.lo, r.c.ci.hi, 0),
            format!("permutation, {}", p_value(r.c.p)),
            bold(r.c.verdict.as_str()),
        ]);
    }
    for (condition, metric, label) in [
        ("one-beta", "win rate vs SFT", "Ada-DPO wins more often than DPO · one rationality"),
        ("mixed", "win rate vs SFT", "Ada-DPO wins more often than DPO · mixed labellers"),
        ("mixed", "accuracy (gold)", "Ada-DPO orders pairs better than DPO · mixed labellers"),
    ] {
        if let Some(i) = lang.find(&[("condition", condition), ("selection", "defaults"), ("metric", metric)])
        {
            t.row(vec![
                label.into(),
                format!("{:.0} seeds", lang.num(i, "seeds")),
                "higher".into(),
                format!(
                    "{} points",
                    ci(
                        100.0 * lang.num(i, "diff"),
                        100.0 * lang.num(i, "ci_lo"),
                        100.0 * lang.num(i, "ci_hi"),
                        1
                    )
                ),
                format!("sign flip, {}", p_holm(lang.num(i, "perm_p"), lang.num(i, "holm_p"))),
                bold(&lang.text(i, "verdict")),
            ]);
        }
    }
    for r in beyond {
        let Some(i) = r.frame.find(&[("method", "ada-pref")]) else { continue };
        let f = &r.frame;
        let (d, lo, hi, p) =
            (f.num(i, "final_diff"), f.num(i, "final_lo"), f.num(i, "final_hi"), f.num(i, "final_p"));
        t.row(vec![
            format!("beyond the paper · `{}`: Ada-Pref − Pref final return", r.set),
            runs_label(f.num(i, "seeds"), 3e6),
            "(no claim; the paper's direction)".into(),
            ci(d, lo, hi, 0),
            format!("permutation, {}", p_value(p)),
            bold(verdict(d, p, lo, hi, Claim::direction(true))),
        ]);
    }
    t
}

/// What the instrument was checked against: PyBullet, Stable-Baselines3 and the authors' code.
fn instrument(data_dir: &Path, peers: &[(String, Frame)], figures: &str) -> Result<Vec<Block>, FigureError> {
    let mut b = vec![Block::Heading(2, "What the instrument was checked against".into())];
    let mut items = vec![
        "**The loss and τ.** Golden values against the closed forms and a finite-difference check of every \
         gradient (`tests/golden_values.rs`, `tests/loss_properties.rs`); the runs' τ lie within the distances \
         to the exact τ* given in the τ table below."
            .to_string(),
        "**PPO's update is Stable-Baselines3's.** With SB3 2.3.2 replaying our minibatch orders, ten epochs of \
         minibatch 64 (320 Adam steps) on Hopper's first rollout, and a HalfCheetah rollout with two time-limit \
         truncations, land within 1e-4 of the step of SB3's parameters (`tests/ppo_matches_sb3.rs`, fixtures \
         made by `benches/sb3/ppo_update_check.py`)."
            .to_string(),
        "**The authors' loop.** Each rollout's rewards come from the reward model as it stood before the \
         rollout, from the sampled action, with buffer labels (their `OnPolicyAlgorithm.py`); this port's \
         original loop differs and is studied in the loop study (`figures/table_loop_*.md`)."
            .to_string(),
    ];
    let parity = Frame::read(&data_dir.join("parity_pybullet.parquet"))?;
    if parity.len() > 0 {
        items.insert(
            1,
            format!(
                "**The robots are PyBullet's.** HalfCheetah, Ant and Hopper on rapier3d replay PyBullet 3.2.7's \
                 recorded runs (`tests/pybullet_parity.rs`); random-action statistics side by side below \
                 (`adapref parity`, [the table]({figures}/table_parity_pybullet.md))."
            ),
        );
    }
    let learning = Frame::read(&data_dir.join("parity_learning.parquet"))?;
    let mut rows = vec![];
    if let Some(df) = learning.0.as_ref() {
        use std::collections::BTreeMap;
        let (stack, env, seed, t, r) = (
            str_column(df, "stack")?,
            str_column(df, "env")?,
            num_column(df, "seed")?,
            num_column(df, "timesteps")?,
            num_column(df, "mean_return")?,
        );
        // Each (stack, env, seed)'s last evaluation.
        let mut last: BTreeMap<(String, String, u64), (f64, f64)> = BTreeMap::new();
        for i in 0..df.height() {
            let e = last.entry((stack[i].clone(), env[i].clone(), seed[i] as u64)).or_insert((t[i], r[i]));
            if t[i] >= e.0 {
                *e = (t[i], r[i]);
            }
        }
        let mut groups: BTreeMap<(String, String), Vec<(f64, f64)>> = BTreeMap::new();
        for ((s, e, _), v) in last {
            groups.entry((e, s)).or_default().push(v);
        }
        for ((e, s), v) in groups {
            let mean = v.iter().map(|x| x.1).sum::<f64>() / v.len() as f64;
            let steps = v.iter().map(|x| x.0).fold(f64::NAN, f64::max);
            rows.push(vec![task(&e).to_string(), s, format!("{}", v.len()), num(steps, 0), num(mean, 0)]);
        }
    }
    if !rows.is_empty() {
        items.push(format!(
            "**PPO learns as SB3 does, on the true reward.** The last evaluation's return per stack below (SB3 on \
             PyBullet, SB3 on our envs, adapref; [the figure]({figures}/parity_learning.png)). Few seeds: a check \
             of level, not a test."
        ));
    }
    if !peers.is_empty() {
        items.push(
            "**The authors' own code** (`IlgeeHong/Adaptive-Preference-Scaling`, `robotic_control/`, unchanged) \
             runs beside ours under one protocol: the last section."
                .into(),
        );
    }
    b.push(Block::Bullets(items));
    if parity.len() > 0 {
        let mut t = Table::new(&[
            ("task", Align::Left),
            ("quantity (random actions)", Align::Left),
            ("PyBullet 3.2.7", Align::Right),
            ("adapref", Align::Right),
            ("ratio", Align::Right),
        ]);
        // The headline quantities; `figures/table_parity_pybullet.md` has every reward term.
        const SHOWN: [&str; 4] =
            ["zero torque: mean length", "random: mean length", "random: mean return", "replay: mean return"];
        for i in (0..parity.len()).filter(|&i| SHOWN.contains(&parity.text(i, "quantity").as_str())) {
            t.row(vec![
                task(&parity.text(i, "env")).into(),
                parity.text(i, "quantity"),
                num(parity.num(i, "pybullet"), 2),
                num(parity.num(i, "adapref"), 2),
                num(parity.num(i, "ratio"), 3),
            ]);
        }
        b.push(Block::Table(t));
    }
    if !rows.is_empty() {
        let mut t = Table::new(&[
            ("task", Align::Left),
            ("stack", Align::Left),
            ("seeds", Align::Right),
            ("timesteps", Align::Right),
            ("last evaluation, mean over seeds", Align::Right),
        ]);
        for r in rows {
            t.row(r);
        }
        b.push(Block::Table(t));
    }
    Ok(b)
}

/// What differs from the paper, said plainly.
fn limits(tables: &[Frame]) -> Vec<Block> {
    let label = |k: usize| {
        let f = &tables[k];
        if f.len() == 0 { "–".to_string() } else { runs_label(f.num(0, "seeds"), f.num(0, "budget")) }
    };
    vec![
        Block::Heading(2, "Limits".into()),
        Block::Bullets(vec![
            format!(
                "**Scale.** Tables 1–2 and the quadratic table: {} per method, the paper's protocol. Tables 3–4: {} \
                 per method, a third of the paper's budget and half its seeds.",
                label(0),
                label(2)
            ),
            "**Power.** At these seed counts most intervals are wider than the published gains: a verdict of \
             \"inconclusive\" means the runs cannot tell, not that the methods are equal."
                .into(),
            "**Simulator.** The robots are PyBullet's envs rebuilt on rapier3d and checked against PyBullet's \
             recorded runs, not PyBullet itself; the authors' code on PyBullet is the peer that separates the two."
                .into(),
            "**Segments of 25 steps** (Tables 3–4) are cut across episode boundaries; the paper does not say how \
             (Appendix D), and the authors' code has one-step segments only."
                .into(),
            "**Language.** A small transformer (burn) on a synthetic summarisation task whose gold reward and \
             preference probability are known, judged by that gold reward, in place of Llama-2 7B on HH-RLHF and \
             TL;DR judged by Claude 2."
                .into(),
            "**The paper's statistic** is a maximum over about 300 noisy seed means, so it is optimistic; the \
             tables give its held-out-time estimate beside it."
                .into(),
        ]),
    ]
}

/// One section per paper table: its rows beside the published ones, the figure and the command.
fn paper_table_section(
    spec: &crate::analysis::paper_tables::PaperTable,
    f: &Frame,
    figures: &str,
) -> Vec<Block> {
    let mut b = vec![Block::Heading(2, spec.title.to_string())];
    if f.len() == 0 {
        b.push(Block::Text(format!(
            "Not run yet: needs the `{}` runs under `data/paper/rlhf/{}/` (`{ROBOTIC_RUNS}`).",
            spec.set, spec.set
        )));
        return b;
    }
    b.push(Block::Text(format!(
        "{}; the `{}` set, {}. Paper R̂: the published number. Ours: the same statistic (± std over seeds), its \
         held-out-time estimate, and each seed's final return (mean of its last 5 evaluations) with a 95% t \
         interval. Accuracy: the reward model's test accuracy over the first 1M steps.",
        spec.settings,
        spec.set,
        runs_label(f.num(0, "seeds"), f.num(0, "budget"))
    )));
    let mut t = Table::new(&[
        ("task", Align::Left),
        ("method", Align::Left),
        ("paper R̂", Align::Right),
        ("ours R̂ ± std", Align::Right),
        ("held out", Align::Right),
        ("final [95% CI]", Align::Right),
        ("seeds that learn", Align::Right),
        ("paper accuracy", Align::Right),
        ("ours accuracy", Align::Right),
    ]);
    for i in 0..f.len() {
        let learn = f.num(i, "success_k");
        t.row(vec![
            task(&f.text(i, "env")).into(),
            method(&f.text(i, "method")).into(),
            num(f.num(i, "published_return"), 0),
            format!("{} ± {}", num(f.num(i, "paper_return"), 0), num(f.num(i, "paper_return_std"), 0)),
            num(f.num(i, "held_out_return"), 0),
            format!(
                "{} [{}, {}]",
                num(f.num(i, "final_return"), 0),
                num(f.num(i, "final_ci_lo"), 0),
                num(f.num(i, "final_ci_hi"), 0)
            ),
            if learn.is_nan() { "–".into() } else { format!("{learn:.0} of {:.0}", f.num(i, "seeds")) },
            num(f.num(i, "published_accuracy"), 2),
            num(f.num(i, "accuracy_1m"), 2),
        ]);
    }
    b.push(Block::Table(t));
    let mut d = Table::new(&[
        ("task", Align::Left),
        ("ΔR̂ paper", Align::Right),
        ("ΔR̂ ours [95% CI], p (Holm)", Align::Right),
        ("Δ final [95% CI], p", Align::Right),
        ("verdict", Align::Left),
        ("Hopper: Fisher p (seeds that learn)", Align::Right),
    ]);
    for i in (0..f.len()).filter(|&i| f.text(i, "method") == spec.adaptive) {
        d.row(vec![
            task(&f.text(i, "env")).into(),
            signed(f.num(i, "published_gain"), 0),
            format!(
                "{}, {}",
                ci(f.num(i, "paper_gain"), f.num(i, "paper_gain_lo"), f.num(i, "paper_gain_hi"), 0),
                p_holm(f.num(i, "paper_gain_p"), f.num(i, "paper_gain_holm"))
            ),
            format!(
                "{}, {}",
                ci(f.num(i, "final_gain"), f.num(i, "final_gain_lo"), f.num(i, "final_gain_hi"), 0),
                p_value(f.num(i, "final_gain_p"))
            ),
            bold(&f.text(i, "verdict")),
            p_value(f.num(i, "success_p")),
        ]);
    }
    b.push(Block::Table(d));
    let figure = match (spec.set, spec.adaptive) {
        (_, "ada-pref-quad") => {
            Some(("Figure 7: the quadratic regulariser on Ant", "fig7_quadratic_curves_ant.png"))
        }
        ("seg1", _) => {
            Some(("Figure 2 (top): learning curves and percentile plots", "fig2_learning_curves_seg1.png"))
        }
        ("seg25", _) => Some(("Figure 2 (bottom): segments of 25 steps", "fig2_learning_curves_seg25.png")),
        _ => None,
    };
    if let Some((alt, file)) = figure {
        b.push(Block::Image(alt.into(), format!("{figures}/paper/{file}")));
    }
    b.push(Block::Text(format!(
        "Runs: `data/paper/rlhf/{}/` ({}). Made by `{ROBOTIC_RUNS}`; redrawn by `{REGENERATE}`. The full table, \
         with the paired p, the probability of improvement and the grid-selection null: \
         [`{figures}/paper/{}.md`]({figures}/paper/{}.md).",
        spec.set,
        runs_label(f.num(0, "seeds"), f.num(0, "budget")),
        spec.id,
        spec.id
    )));
    b
}

/// Figure 4 and the τ claims: τ's shape on Ant, τ against preference strength, the learned gaps.
fn tau_section(tau1: &Frame, tau2: &Frame, figures: &str) -> Vec<Block> {
    let mut b = vec![
        Block::Heading(2, "Figure 4 and the τ claims: τ rises with preference strength".into()),
        Block::Text(
            "Per task, from the last stage's test pairs of every seed: the shares of τ at τ0 and at τmax (t \
             intervals), the Spearman correlation of the mean τ per strength bin with the bin (one-sample t-test \
             over seeds), the relative learned gap of Ada-Pref against Pref on the weakest and strongest pairs \
             (permutation test), and the mean distance of the runs' τ from the exact minimiser τ* of eq. 4."
                .into(),
        ),
    ];
    for (label, set, f) in [("Table 5 settings", "seg1", tau1), ("Table 6 settings", "seg1-acc", tau2)] {
        if f.len() == 0 {
            continue;
        }
        let mut t = Table::new(&[
            ("task", Align::Left),
            ("method", Align::Left),
            ("at τ0 [95% CI]", Align::Right),
            ("at τmax [95% CI]", Align::Right),
            ("Spearman [95% CI], p", Align::Right),
            ("τ verdict", Align::Left),
            ("weak-pair gap [95% CI], p", Align::Right),
            ("strong-pair gap [95% CI], p", Align::Right),
            ("gap verdict", Align::Left),
            ("|τ − τ*|", Align::Right),
        ]);
        let pct = |i: usize, c: &str| {
            let (x, l, h) = (f.num(i, c), f.num(i, &format!("{c}_lo")), f.num(i, &format!("{c}_hi")));
            if x.is_nan() {
                "–".into()
            } else {
                format!("{:.0}% [{:.0}, {:.0}]", 100.0 * x, 100.0 * l, 100.0 * h)
            }
        };
        for i in 0..f.len() {
            t.row(vec![
                task(&f.text(i, "env")).into(),
                method(&f.text(i, "method")).into(),
                pct(i, "at_tau0"),
                pct(i, "at_tau_max"),
                format!(
                    "{}, {}",
                    ci(f.num(i, "spearman"), f.num(i, "spearman_lo"), f.num(i, "spearman_hi"), 2),
                    p_value(f.num(i, "spearman_p"))
                ),
                bold(&f.text(i, "tau_verdict")),
                format!(
                    "{}, {}",
                    ci(
                        f.num(i, "rel_gap_weak_diff"),
                        f.num(i, "rel_gap_weak_lo"),
                        f.num(i, "rel_gap_weak_hi"),
                        2
                    ),
                    p_value(f.num(i, "rel_gap_weak_p"))
                ),
                format!(
                    "{}, {}",
                    ci(
                        f.num(i, "rel_gap_strong_diff"),
                        f.num(i, "rel_gap_strong_lo"),
                        f.num(i, "rel_gap_strong_hi"),
                        2
                    ),
                    p_value(f.num(i, "rel_gap_strong_p"))
                ),
                bold(&f.text(i, "gap_verdict")),
                num(f.num(i, "solver_gap"), 3),
            ]);
        }
        b.push(Block::Text(format!("**{label}** (`{set}`, {:.0} seeds):", f.num(0, "seeds"))));
        b.push(Block::Table(t));
    }
    b.push(Block::Image(
        "Figure 4: Ant, learned τ".into(),
        format!("{figures}/paper/fig4_tau_analysis_ant.png"),
    ));
    b.push(Block::Image(
        "Figure 7 (right): τ under the quadratic regulariser".into(),
        format!("{figures}/paper/fig7_quadratic_tau_ant.png"),
    ));
    b.push(Block::Text(format!(
        "Runs: `data/paper/rlhf/seg1/` and `seg1-acc/`. Made by `{ROBOTIC_RUNS}`; redrawn by `{REGENERATE}`; per set: \
         [`{figures}/paper/table_tau_claims_seg1.md`]({figures}/paper/table_tau_claims_seg1.md)."
    )));
    b
}

/// Figure 8 on Ant: Ada-Pref's final return against ρ0.
fn rho0_section(rho0: &[Rho0], figures: &str) -> Vec<Block> {
    let mut b = vec![Block::Heading(2, "Figure 8: Ada-Pref on Ant against ρ0".into())];
    if rho0.is_empty() {
        b.push(Block::Text(format!("Not run yet: needs the `rho0` runs (`{ROBOTIC_RUNS}`).")));
        return b;
    }
    b.push(Block::Text(
        "The paper finds smaller ρ0 better. Each seed's final return (mean of its last 5 evaluations) at ρ0 0.1 \
         (the `seg1` runs) against each other ρ0 (the `rho0` runs), Table 5's other settings; the difference of \
         means with its exact permutation test and inverted 95% interval."
            .into(),
    ));
    let mut t = Table::new(&[
        ("ρ0", Align::Right),
        ("seeds", Align::Right),
        ("mean final", Align::Right),
        ("ρ0 0.1: seeds", Align::Right),
        ("ρ0 0.1: mean final", Align::Right),
        ("0.1 − ρ0 [95% CI]", Align::Right),
        ("p", Align::Right),
        ("verdict", Align::Left),
    ]);
    for r in rho0 {
        t.row(vec![
            format!("{}", r.rho0),
            r.seeds.to_string(),
            num(r.mean, 0),
            r.base_seeds.to_string(),
            num(r.base_mean, 0),
            ci(r.c.diff, r.c.ci.lo, r.c.ci.hi, 0),
            p_value(r.c.p),
            bold(r.c.verdict.as_str()),
        ]);
    }
    b.push(Block::Table(t));
    b.push(Block::Image(
        "Figure 8: Ada-Pref on Ant against ρ0".into(),
        format!("{figures}/paper/fig8_rho0_sensitivity_ant.png"),
    ));
    b.push(Block::Text(format!(
        "Runs: `data/paper/rlhf/seg1/` and `rho0/`. Made by `{ROBOTIC_RUNS}`; redrawn by `{REGENERATE}`."
    )));
    b
}

/// The language claims: Ada-DPO against DPO, paired by seed.
fn language_section(lang: &Frame, figures: &str) -> Vec<Block> {
    let mut b = vec![Block::Heading(2, "Language: Ada-DPO against DPO (Figures 3, 5, 6, 8 right)".into())];
    if lang.len() == 0 {
        b.push(Block::Text(format!("Not run yet: needs the language runs (`{LANG_RUNS}`).")));
        return b;
    }
    b.push(Block::Text(
        "The paper's second study at a scale a CPU runs: a small causal transformer, a synthetic summarisation \
         task whose gold reward is known, judged by that gold reward. Each seed shares its data, split and SFT \
         reference between the two losses, so the differences are paired: the exact sign-flip p, Holm over the \
         table's 20 rows, and a paired-t 95% interval. Accuracies and win rates in points; the gold-reward difference and KL (nats) as they are."
            .into(),
    ));
    let mut t = Table::new(&[
        ("condition", Align::Left),
        ("selection", Align::Left),
        ("metric", Align::Left),
        ("seeds", Align::Right),
        ("DPO", Align::Right),
        ("Ada-DPO", Align::Right),
        ("Ada-DPO − DPO [95% CI]", Align::Right),
        ("p (Holm)", Align::Right),
        ("verdict", Align::Left),
    ]);
    for i in 0..lang.len() {
        let metric = lang.text(i, "metric");
        let share = metric.starts_with("accuracy") || metric.starts_with("win rate");
        let (s, d) = if share { (100.0, 1) } else { (1.0, 2) };
        t.row(vec![
            lang.text(i, "condition"),
            lang.text(i, "selection"),
            lang.text(i, "metric"),
            format!("{:.0}", lang.num(i, "seeds")),
            num(s * lang.num(i, "dpo"), d),
            num(s * lang.num(i, "ada"), d),
            ci(s * lang.num(i, "diff"), s * lang.num(i, "ci_lo"), s * lang.num(i, "ci_hi"), d),
            p_holm(lang.num(i, "perm_p"), lang.num(i, "holm_p")),
            bold(&lang.text(i, "verdict")),
        ]);
    }
    b.push(Block::Table(t));
    for (alt, file) in [
        ("Figure 3: DPO vs Ada-DPO under the two selection criteria", "fig3_criteria_language.png"),
        (
            "Figure 5: Ada-DPO's τ per confidence level, with the control (τ* of eq. 6 on DPO's margins)",
            "fig5_tau_confidence_language.png",
        ),
        ("Figure 8 (right): Ada-DPO against ρ0", "fig8_rho0_sensitivity_language.png"),
    ] {
        b.push(Block::Image(alt.into(), format!("{figures}/{file}")));
    }
    b.push(Block::Text(format!(
        "Runs: `data/lang/runs/` (10 seeds per loss, 5-seed sweeps). Made by `{LANG_RUNS}`; redrawn by \
         `{REGENERATE}`. Figure 6 (the case study): [`{figures}/fig6_case_study_language.md`]({figures}/fig6_case_study_language.md)."
    )));
    b
}

/// The studies beyond the paper.
fn beyond_section(beyond: &[Beyond], figures: &str) -> Vec<Block> {
    let mut b = vec![
        Block::Heading(2, "Beyond the paper".into()),
        Block::Text(
            "Sets the paper does not have, each with Table 5's settings and 3M steps unless it says otherwise: \
             Ada-Pref − Pref in final return (each seed's mean of its last 5 evaluations), the exact permutation \
             test and its inverted 95% interval, verdict against the paper's general direction (Ada-Pref above \
             Pref)."
                .into(),
        ),
    ];
    let mut t = Table::new(&[
        ("set", Align::Left),
        ("what", Align::Left),
        ("seeds", Align::Right),
        ("Pref final [95% CI]", Align::Right),
        ("Ada-Pref final [95% CI]", Align::Right),
        ("Δ final [95% CI], p", Align::Right),
        ("verdict", Align::Left),
        ("r̂ scale, Ada / Pref", Align::Right),
    ]);
    for r in beyond {
        let Some(i) = r.frame.find(&[("method", "ada-pref")]) else { continue };
        let f = &r.frame;
        let final_of = |m: &str| {
            r.runs.find(&[("method", m)]).map_or("–".to_string(), |j| {
                format!(
                    "{} [{}, {}]",
                    num(r.runs.num(j, "final_return"), 0),
                    num(r.runs.num(j, "final_ci_lo"), 0),
                    num(r.runs.num(j, "final_ci_hi"), 0)
                )
            })
        };
        let (d, lo, hi, p) =
            (f.num(i, "final_diff"), f.num(i, "final_lo"), f.num(i, "final_hi"), f.num(i, "final_p"));
        t.row(vec![
            format!("`{}`", r.set),
            r.what.into(),
            format!("{:.0}", f.num(i, "seeds")),
            final_of("pref"),
            final_of("ada-pref"),
            format!("{}, {}", ci(d, lo, hi, 0), p_value(p)),
            bold(verdict(d, p, lo, hi, Claim::direction(true))),
            format!("{}×", num(f.num(i, "slope_ratio"), 2)),
        ]);
    }
    b.push(Block::Table(t));
    b.push(Block::Text(format!(
        "Runs: `data/paper/rlhf/<set>/`. Made by `{ROBOTIC_RUNS}`; redrawn by `{REGENERATE}`. Per set: \
         `{figures}/paper/table_runs_<set>.md`, `table_signal_<set>.md` (what PPO receives from each reward \
         model), `table_tau_claims_<set>.md`; across sets: \
         [`{figures}/paper/table_signal_across_sets_half-cheetah.md`]({figures}/paper/table_signal_across_sets_half-cheetah.md). \
         The loop study (the authors' loop against this port's original one, and the Hopper collapse): \
         [`{figures}/table_loop_order.md`]({figures}/table_loop_order.md), \
         [`{figures}/table_loop_remedy.md`]({figures}/table_loop_remedy.md)."
    )));
    b
}

/// The authors' code beside ours.
fn peer_section(peers: &[(String, Frame)], figures: &str) -> Vec<Block> {
    let mut b = vec![Block::Heading(2, "The authors' code beside ours".into())];
    if peers.is_empty() {
        b.push(Block::Text(
            "No peer run is committed yet (`benches/authors/run_authors.py`, into `data/authors/`).".into(),
        ));
        return b;
    }
    b.push(Block::Text(
        "The authors' unchanged robotic-control code on PyBullet 3.2.7 (`benches/authors/run_authors.py`, frames \
         under `data/authors/`), beside our `seg1` runs cut at the same budget, Table 5's settings and the same \
         evaluation schedule. Verdict: \"differs\" where the permutation test rejects, \"equivalent within ±m\" \
         only by two one-sided tests with a margin fixed before the runs (10% of the authors' Pref mean), \
         otherwise \"undecided at this n\" with the largest difference the interval does not rule out."
            .into(),
    ));
    for (budget, f) in peers {
        let mut t = Table::new(&[
            ("task", Align::Left),
            ("method", Align::Left),
            ("seeds, authors + ours", Align::Right),
            ("authors' final [95% CI]", Align::Right),
            ("ours [95% CI]", Align::Right),
            ("seeds that learn, authors / ours", Align::Right),
            ("ours − authors [95% CI], p", Align::Right),
            ("verdict", Align::Left),
            ("Ada − Pref gap: authors / ours", Align::Right),
        ]);
        for i in 0..f.len() {
            let gap = |who: &str| signed(f.num(i, &format!("{who}_gap")), 0);
            t.row(vec![
                task(&f.text(i, "env")).into(),
                method(&f.text(i, "method")).into(),
                format!("{:.0} + {:.0}", f.num(i, "authors_seeds"), f.num(i, "ours_seeds")),
                format!(
                    "{} [{}, {}]",
                    num(f.num(i, "authors_final"), 0),
                    num(f.num(i, "authors_lo"), 0),
                    num(f.num(i, "authors_hi"), 0)
                ),
                format!(
                    "{} [{}, {}]",
                    num(f.num(i, "ours_final"), 0),
                    num(f.num(i, "ours_lo"), 0),
                    num(f.num(i, "ours_hi"), 0)
                ),
                format!("{} / {}", num(f.num(i, "authors_learn"), 0), num(f.num(i, "ours_learn"), 0)),
                format!(
                    "{}, {}",
                    ci(f.num(i, "diff"), f.num(i, "diff_lo"), f.num(i, "diff_hi"), 0),
                    p_value(f.num(i, "diff_p"))
                ),
                bold(&f.text(i, "verdict")),
                format!("{} / {}", gap("authors"), gap("ours")),
            ]);
        }
        b.push(Block::Text(format!("**Budget {budget}:**")));
        b.push(Block::Table(t));
        b.push(Block::Text(format!(
            "The full table: [`{figures}/paper/table_peer_authors_{budget}.md`]({figures}/paper/table_peer_authors_{budget}.md). \
             Made by `bash benches/authors/study.sh CODE_DIR HH:MM` (optional Python; the recipe is in the script)."
        )));
    }
    b
}
