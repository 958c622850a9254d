//! The study's tables, written beside the figures as markdown and HTML with their frames: the
//! runs table of every set, the paper's Tables 1–4 and quadratic table, the τ claims, the reward
//! signal, the authors' code beside ours, Tables 1–2 of every sweep, the language tables. Each
//! frame is computed in [`crate::analysis`]; one file here per table family turns it into a
//! [`TableDoc`] (the table and its caption).

pub mod lang;
pub mod model_probe;
pub mod paper;
pub mod peer_accuracy;
pub mod peer_authors;
pub mod peer_swap;
pub mod reward_signal;
pub mod runs;
pub mod same_policy;
pub mod signal_across_sets;
pub mod sweep;
pub mod tau_claims;

use std::path::Path;

use polars::prelude::PolarsResult;

use super::*;
use crate::analysis::{distinct, env_order, lang_methods_table_frame, lang_paired_frame, runs_table_frame};
use paper::paper_table_doc;
use peer_authors::peer_doc;
use reward_signal::reward_signal_doc;
use runs::runs_table_table;
use signal_across_sets::signal_across_sets_doc;
use tau_claims::tau_claims_doc;

/// The documents of saved table frames, one after another: for each `(stem, key)`,
/// `<data_dir>/<stem>.parquet` as the main job wrote it, drawn by `doc(key, frame)`; a frame
/// never saved becomes a line naming the file and the command that writes it. Nothing is
/// computed or written (for a notebook cell: the tables as the report shows them, at once).
///
/// # Errors
/// A saved frame that cannot be read.
pub fn saved_docs(
    data_dir: &Path,
    stems: impl IntoIterator<Item = (String, String)>,
    mut doc: impl FnMut(&str, &DataFrame) -> PolarsResult<TableDoc>,
) -> Result<TableDoc, FigureError> {
    let mut blocks = vec![];
    for (stem, key) in stems {
        let frame = crate::analysis::read_frame(data_dir, &stem)?;
        if frame.height() == 0 {
            blocks.push(table::Block::Text(format!(
                "{stem}.parquet is not under {} yet: `cargo run --release` writes it from the runs under {}/rlhf/.",
                data_dir.display(),
                data_dir.display()
            )));
        } else {
            blocks.extend(doc(&key, &frame)?.0);
        }
    }
    Ok(TableDoc(blocks))
}

/// One table per set named in `sets_of`'s `set` column (none when it is empty): `build` makes a
/// set's frame and document (an empty frame skips the set), written as
/// `figures/<stem>_<set>.md` (and HTML) with the frame in `data/<stem>_<set>.parquet`.
fn per_set_tables(
    out: &Outputs,
    sets_of: &DataFrame,
    name: &'static str,
    stem: &str,
    mut build: impl FnMut(&str) -> Result<(DataFrame, TableDoc), FigureError>,
) -> Result<Vec<Outcome>, FigureError> {
    let mut sets = if sets_of.height() > 0 { crate::store::str_column(sets_of, "set")? } else { vec![] };
    sets.sort();
    sets.dedup();
    let mut v = vec![];
    for set in sets {
        let (mut frame, doc) = build(&set)?;
        if frame.height() == 0 {
            continue;
        }
        v.push(write_table(
            name,
            out.figure_dir.join(format!("{stem}_{set}.md")),
            &doc,
            Some((&mut frame, out.data_dir.join(format!("{stem}_{set}.parquet")), provenance(name, &set))),
        )?);
    }
    Ok(v)
}

/// Per-set runs tables (final return, accuracy, τ per task and method): markdown in
/// `figures/table_runs_<set>.md`, the frame in `data/table_runs_<set>.parquet`.
pub fn runs_tables(out: &Outputs, f: &RlhfFrames) -> Result<Vec<Outcome>, FigureError> {
    per_set_tables(
        out,
        &f.curves,
        "Runs table: return, accuracy and τ per task and method",
        "table_runs",
        |set| {
            let frame = runs_table_frame(&f.curves, &f.stages, set)?;
            let caption = format!(
                "Online RLHF runs in `{}/rlhf/{set}/` ({}). {} Loop: `authors` \
             (lagged relabelling, sampled action input, buffer labels: the paper's), `port` (fresh, clipped, env: \
             this port's original loop). Test accuracy: mean over all stages.",
                out.data_dir.display(),
                set_settings(set),
                crate::stats::CAPTION,
            );
            let doc = TableDoc::captioned(caption, runs_table_table(&frame)?);
            Ok((frame, doc))
        },
    )
}

/// The hyperparameters behind a set, for captions.
fn set_settings(set: &str) -> &'static str {
    match crate::ident::parse::<ExperimentSet>(set) {
        Ok(ExperimentSet::Seg1 | ExperimentSet::Rho0) => "the paper's Table 5 hyperparameters",
        Ok(ExperimentSet::Seg1Accuracy) => "the paper's Table 6 hyperparameters",
        Ok(ExperimentSet::Seg25) => {
            "the paper's Table 5 hyperparameters, chosen for segment length 1, with segments of 25 steps cut across \
             episode boundaries"
        }
        Ok(ExperimentSet::Seg25Accuracy) => {
            "the paper's Table 6 hyperparameters, with segments of 25 steps cut across episode boundaries"
        }
        Ok(ExperimentSet::Seg25Episode) => {
            "the paper's Table 5 hyperparameters, with segments of 25 steps cut inside episodes (beyond the paper: \
             the other reading of Appendix D; short Hopper episodes then give almost no segment)"
        }
        Ok(ExperimentSet::Remedy) => {
            "the paper's Table 5 hyperparameters, with the loop study's remedy beyond the paper: predicted rewards \
             shifted so that live steps are non-negative"
        }
        Ok(ExperimentSet::Noisy) => {
            "the paper's Table 5 hyperparameters, with a noisy B-Pref teacher beyond the paper: rationality β = 1, \
             mistake rate 0.1"
        }
        Ok(ExperimentSet::NoisyRho0) => {
            "the paper's Table 5 hyperparameters, with a noisy B-Pref teacher beyond the paper (rationality β = 1, \
             mistake rate 0.1) and Ada-Pref at ρ0 = 0.1 instead of 0.5, so that its τ can leave τ0"
        }
        Ok(ExperimentSet::Matched) => {
            "a diagnostic beyond the paper: Table 5 hyperparameters, except that Ada-Pref's reward model uses Pref's \
             epochs and learning rate"
        }
        Ok(ExperimentSet::Standardize) => {
            "a diagnostic beyond the paper: Table 5 hyperparameters, with r̂ standardised over each rollout before PPO"
        }
        Err(_) => "a set outside the figure plan; each run's config.toml holds its settings",
    }
}

/// Tables 1–4 and the quadratic table ([`crate::analysis::paper_tables::PAPER_TABLES`]) from the runs,
/// next to the paper's numbers: markdown and HTML in `figures/<id>.md`, the frame in
/// `data/<id>.parquet`; a table whose set has no runs is missing.
pub fn paper_tables(out: &Outputs, f: &RlhfFrames) -> Result<Vec<Outcome>, FigureError> {
    use crate::analysis::paper_tables::{PAPER_TABLES, paper_table_frame};
    let mut v = vec![];
    for t in &PAPER_TABLES {
        let mut frame = if f.curves.height() > 0 {
            paper_table_frame(&f.curves, &f.stages, t)?
        } else {
            DataFrame::empty()
        };
        if frame.height() == 0 {
            v.push(Outcome::Missing {
                name: t.title,
                needs: missing_runs(out, t.set, &format!("pref and {}", t.adaptive)),
            });
            continue;
        }
        let doc = paper_table_doc(t, &frame, &out.data_dir)?;
        v.push(write_table(
            t.title,
            out.figure_dir.join(format!("{}.md", t.id)),
            &doc,
            Some((
                &mut frame,
                out.data_dir.join(format!("{}.parquet", t.id)),
                provenance("paper table", &t.id),
            )),
        )?);
    }
    Ok(v)
}

/// The τ claims ([`crate::analysis::tau_claims`]) of every set with Pref and an adaptive method's test
/// pairs: `figures/table_tau_claims_<set>.md`, the frame in `data/table_tau_claims_<set>.parquet`.
pub fn tau_claims_tables(out: &Outputs, f: &RlhfFrames) -> Result<Vec<Outcome>, FigureError> {
    use crate::analysis::tau_claims::tau_claims_frame;
    let name = "The τ claims: shares at the bounds, τ vs strength, gaps vs strength";
    per_set_tables(out, &f.pairs, name, "table_tau_claims", |set| {
        let frame = tau_claims_frame(&f.pairs, set)?;
        let doc = tau_claims_doc(&frame, set, &out.data_dir)?;
        Ok((frame, doc))
    })
}

/// Per set, what PPO receives from each reward model late in a run
/// ([`crate::analysis::reward_signal`]): `figures/table_signal_<set>.md`, the frame in
/// `data/table_signal_<set>.parquet`.
pub fn reward_signal_tables(out: &Outputs, f: &RlhfFrames) -> Result<Vec<Outcome>, FigureError> {
    use crate::analysis::reward_signal::reward_signal_frame;
    let name = "What PPO receives from each reward model: r̂ scale, accuracy, the critic's fit";
    per_set_tables(out, &f.updates, name, "table_signal", |set| {
        let frame = reward_signal_frame(&f.curves, &f.stages, &f.updates, set)?;
        let doc = reward_signal_doc(&frame, set, &out.data_dir)?;
        Ok((frame, doc))
    })
}

/// Per task with Pref and an adaptive method in two or more sets, the comparison across sets
/// ([`crate::analysis::signal_across_sets`]): `figures/table_signal_across_sets_<task>.md`, the frame in
/// `data/table_signal_across_sets_<task>.parquet`.
pub fn signal_across_sets_tables(out: &Outputs, f: &RlhfFrames) -> Result<Vec<Outcome>, FigureError> {
    use crate::analysis::signal_across_sets::signal_across_sets_frame;
    let name = "One task's adaptive-vs-Pref comparison across the study's sets";
    let mut v = vec![];
    for env in env_order(distinct(&f.updates, "env")) {
        let mut frame = signal_across_sets_frame(&f.curves, &f.stages, &f.updates, &env)?;
        if distinct(&frame, "set").len() < 2 {
            continue;
        }
        let doc = signal_across_sets_doc(&frame, &env, &out.data_dir)?;
        v.push(write_table(
            name,
            out.figure_dir.join(format!("table_signal_across_sets_{env}.md")),
            &doc,
            Some((
                &mut frame,
                out.data_dir.join(format!("table_signal_across_sets_{env}.parquet")),
                provenance(name, &env),
            )),
        )?);
    }
    Ok(v)
}

/// The two tuning criteria of every sweep under `<data>/sweeps/` (a user's own sweeps,
/// `adapref sweep --env … --out data/sweeps/NAME`; none is committed: the paper's two criteria
/// are Tables 1 and 2 of the paper-scale study). Nothing when there is no sweep.
pub fn sweep_tables(out: &Outputs) -> Result<Vec<Outcome>, FigureError> {
    let root = out.data_dir.join("sweeps");
    let dirs = if root.is_dir() { crate::store::run_dirs(&root, file::GRID)? } else { vec![] };
    let mut v = vec![];
    for dir in dirs {
        let doc = sweep::write_sweep_table(&dir, 1.0 / 3.0)?;
        let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        // Its frame is the sweep's own `table.parquet`, written by `write_sweep_table` above.
        let path = out.figure_dir.join(format!("table1_2_{name}.md"));
        v.push(write_table("Tables 1–2: the two tuning criteria (sweep)", path, &doc, None)?);
    }
    Ok(v)
}

/// The language methods table: every loss at the defaults over seeds, one-β condition.
pub fn lang_methods_table(out: &Outputs, l: &LangFrames) -> Result<Outcome, FigureError> {
    lang_condition_table(out, l, crate::analysis::ONE_BETA)
}

/// The mis-specified condition's table: DPO and Ada-DPO over seeds on mixed labellers.
pub fn lang_mixed_table(out: &Outputs, l: &LangFrames) -> Result<Outcome, FigureError> {
    lang_condition_table(out, l, crate::analysis::MIXED)
}

fn lang_condition_table(out: &Outputs, l: &LangFrames, condition: &str) -> Result<Outcome, FigureError> {
    let (name, file, data) = if condition == crate::analysis::ONE_BETA {
        (
            "Language table: the DPO family (one rationality)",
            "table_lang_methods",
            "every pair labelled with β = 1",
        )
    } else {
        (
            "Language table: DPO vs Ada-DPO on mixed labellers",
            "table_lang_mixed",
            "each pair labelled by a near-deterministic (β = 10) or a near-random (β = 0.1) annotator, half each",
        )
    };
    let mut frame =
        if l.runs.height() == 0 { DataFrame::empty() } else { lang_methods_table_frame(&l.runs, condition)? };
    if frame.height() == 0 {
        return Ok(lang_missing(name, &format!("{condition} runs of the DPO family")));
    }
    let caption = format!(
        "The DPO family on the synthetic summarisation task ({data}; `data/lang/runs/`, default config: β = 0.1, \
         τ0 = 0.1, ρ0 = 0.1, 5 Newton steps), on the 400 **test** pairs. Accuracy (labels): share of \
         pairs with implicit reward margin > 0; accuracy (gold): share whose margin agrees with the gold \
         ordering; Bayes ceiling: the gold reward's own label accuracy. On 4 sampled responses for each of 200 test \
         prompts, each against the SFT model's sample of the prompt, judged by the gold reward (repeated words, \
         non-words and a missing EOS charged, so padding cannot raise a score): the win rate (ties ½), the mean \
         paired gold-reward difference, the sequence KL(π‖πref) estimated on the samples, the valid-word share \
         (SFT's beside it), the EOS rate and the share of samples that repeat a word (SFT's beside it). Mean ± \
         s.e. over seeds."
    );
    let doc = TableDoc::captioned(&caption, lang::lang_methods_table(&frame)?);
    write_table(
        name,
        out.figure_dir.join(format!("{file}.md")),
        &doc,
        Some((
            &mut frame,
            out.data_dir.join(format!("{file}.parquet")),
            provenance("language table", &condition),
        )),
    )
}

/// The language verdicts: Ada-DPO − DPO paired by seed, with intervals, in both conditions.
pub fn lang_paired_table(out: &Outputs, l: &LangFrames) -> Result<Outcome, FigureError> {
    let name = "Language table: Ada-DPO against DPO, paired by seed";
    let mut frame = if l.runs.height() > 0 { lang_paired_frame(&l.runs)? } else { DataFrame::empty() };
    if frame.height() == 0 {
        return Ok(lang_missing(name, "DPO and Ada-DPO runs on two or more common seeds"));
    }
    let caption = "Ada-DPO against DPO on the test split, paired by seed (the same data, split and SFT reference), in \
         each data condition: at the default settings (β = 0.1, ρ0 = 0.1), and with each loss's setting chosen by \
         its mean validation win rate over its sweep (DPO over β, Ada-DPO over ρ0; the chosen setting is named). \
         The difference is Ada-DPO − DPO (percentage points for shares) ± its standard error over seeds and its 95% \
         paired Student-t interval; sign-flip p: the two-sided p of the exact paired sign-flip test over seeds (all \
         2^n swaps of the two methods within a seed), Holm-adjusted over the table's family (every row) in \
         brackets; the paired t-test's p beside it. Verdict (the paper claims Ada-DPO does better; KL has no \
         claimed direction): reproduced / reversed where the sign-flip p < 0.05 with the difference above / \
         below 0, else inconclusive. With 5 seeds the smallest possible sign-flip p is 2/32 = 0.0625, so the \
         comparisons chosen on validation cannot reach a verdict.";
    let doc = TableDoc::captioned(caption, lang::lang_paired_table(&frame)?);
    write_table(
        name,
        out.figure_dir.join("table_lang_paired.md"),
        &doc,
        Some((
            &mut frame,
            out.data_dir.join("table_lang_paired.parquet"),
            provenance("language verdicts", &"paired"),
        )),
    )
}

/// The language study's arms: Ada-DPO against baselines tuned over the paper's grids, across learning
/// rates, against the losses made for noisy labels, and at β = 1; and where τ sits at β = 0.1
/// and β = 1.
pub fn lang_arms_tables(out: &Outputs, l: &LangFrames) -> Result<Vec<Outcome>, FigureError> {
    use crate::analysis::lang_arms::{lang_arms_frame, lang_tau_max_frame};
    let name = "Language table: Ada-DPO against tuned baselines, learning rates, noisy-label losses, β = 1";
    let mut frame = if l.runs.height() > 0 { lang_arms_frame(&l.runs)? } else { DataFrame::empty() };
    let arms = if frame.height() == 0 {
        lang_missing(name, "the runs of the language study's arms (`adapref dpo-study --scale paper`)")
    } else {
        let caption = "Ada-DPO against each baseline on the test split, paired by seed (the sweep's 5 seeds), each side at \
             its setting chosen by its mean validation win rate over its grid (named). Arms: **baselines** \
             (one rationality): DPO over β ∈ {0.01, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5}, IPO and SLiC-HF over the paper's \
             {0.01, 0.1, 0.3, 0.5} (Appendix C.2), Ada-DPO over ρ0 ∈ {0.05, 0.1, 0.2, 0.4}; **lr**: DPO and Ada-DPO \
             each over the learning rates {1e-4, 3e-4, 1e-3}; **noise** (mixed labellers, the condition cDPO and \
             robust DPO are made for): DPO at the defaults, cDPO and robust DPO over ε ∈ {0.1, 0.2, 0.3}; \
             **taumax**: DPO and Ada-DPO at β = 1, where the loss acts on the margin h itself rather than on 0.1 h (the τ table says where Ada-DPO's τ sits). The difference is \
             Ada-DPO − baseline in percentage points with its 95% paired-t interval; sign-flip p: the exact paired \
             test over seeds, Holm over the arm's rows in brackets. Verdict by the house rule (reproduced /              reversed at p < 0.05 in / against the paper's direction, Ada-DPO better); with 5 seeds the smallest \
             sign-flip p is 0.0625, so a row can bound the difference by its interval but not decide.";
        let doc = TableDoc::captioned(caption, lang::lang_arms_table(&frame)?);
        write_table(
            name,
            out.figure_dir.join("table_lang_arms.md"),
            &doc,
            Some((
                &mut frame,
                out.data_dir.join("table_lang_arms.parquet"),
                provenance("language arms", &"arms"),
            )),
        )?
    };
    let name = "Language table: where Ada-DPO's τ sits, at β = 0.1 and β = 1";
    let mut tau = if l.pairs.height() > 0 { lang_tau_max_frame(&l.pairs)? } else { DataFrame::empty() };
    let tau_doc = if tau.height() == 0 {
        lang_missing(name, "Ada-DPO runs")
    } else {
        let caption = "Ada-DPO's final τ on its training pairs at the default settings (β = 0.1) and in the taumax arm \
             (β = 1, the sweep's seeds), per data condition: the shares at the lower bound τ0 = 0.1 and at the upper \
             bound τmax = 5 (within 1e-6 relative), the median and the largest. The paper's summarisation runs have \
             about 40% of τ at τmax (Figure 5).";
        let doc = TableDoc::captioned(caption, lang::lang_tau_max_table(&tau)?);
        write_table(
            name,
            out.figure_dir.join("table_lang_tau_max.md"),
            &doc,
            Some((
                &mut tau,
                out.data_dir.join("table_lang_tau_max.parquet"),
                provenance("language τ bounds", &"tau"),
            )),
        )?
    };
    Ok(vec![arms, tau_doc])
}

/// The authors' unchanged code beside ours ([`crate::analysis::peer_authors`]): one table per budget of the
/// authors' runs under `<authors_dir>/rlhf/`, against the runs under `<out.data_dir>/rlhf/`
/// (`figures/paper/table_peer_authors_<budget>.md`, the frame beside the paper tables'). Nothing
/// when there are no authors' runs.
///
/// # Errors
/// A run that cannot be read, or a failed write.
///
/// Then, where the authors' code was also run on our robot (`<authors_dir>/rlhf-on-adapref/`),
/// the swap ([`crate::analysis::peer_swap`]): `figures/paper/table_peer_swap_<budget>.md`, and the
/// three stacks' reward-model accuracy ([`crate::analysis::peer_accuracy`]):
/// `figures/paper/table_peer_accuracy_<budget>.md`. Last, where one policy's data was recorded on
/// both robots (`<authors_dir>/same-policy/`), the reward model trained on each
/// ([`same_policy_table`]): `figures/paper/table_same_policy.md`.
pub fn peer_tables(out: &Outputs, f: &RlhfFrames, authors_dir: &Path) -> Result<Vec<Outcome>, FigureError> {
    use crate::analysis::peer_accuracy::accuracy_frame;
    use crate::analysis::peer_authors::{ON_PYBULLET, frames_under, peer_frame};
    use crate::analysis::peer_swap::{ON_ADAPREF, Stack, ours, swap_frame};
    let (authors, authors_stages) = frames_under(authors_dir, ON_PYBULLET)?;
    if authors.height() == 0 {
        return Ok(vec![]);
    }
    let name = "The authors' code beside ours, under one protocol";
    let mut v = per_set_tables(out, &authors, name, "table_peer_authors", |set| {
        let frame = peer_frame(&authors, &f.curves, set)?;
        let doc = peer_doc(&frame, set, authors_dir, &out.data_dir)?;
        Ok((frame, doc))
    })?;
    let (swap, swap_stages) = frames_under(authors_dir, ON_ADAPREF)?;
    if swap.height() > 0 {
        let name = "The authors' code on our robot: simulator or learner";
        v.extend(per_set_tables(out, &swap, name, "table_peer_swap", |set| {
            let on = |curves, stages| Stack { curves, stages, set };
            let frame = swap_frame(
                on(&swap, &swap_stages),
                on(&authors, &authors_stages),
                ours(&f.curves, &f.stages),
            )?;
            let doc = peer_swap::swap_doc(&frame, set, authors_dir, &out.data_dir)?;
            Ok((frame, doc))
        })?);
        let name = "The reward model's accuracy in the three stacks";
        v.extend(per_set_tables(out, &swap, name, "table_peer_accuracy", |set| {
            let on = |curves, stages| Stack { curves, stages, set };
            let frame = accuracy_frame(
                on(&swap, &swap_stages),
                on(&authors, &authors_stages),
                ours(&f.curves, &f.stages),
            )?;
            let doc = peer_accuracy::accuracy_doc(&frame, set, authors_dir, &out.data_dir)?;
            Ok((frame, doc))
        })?);
    }
    v.extend(model_probe_tables(out, f, (&authors, &authors_stages), authors_dir)?);
    if let Some((mut frame, doc)) = same_policy_table(authors_dir)? {
        v.push(write_table(
            "The reward model on one policy's data from both robots",
            out.figure_dir.join("table_same_policy.md"),
            &doc,
            Some((
                &mut frame,
                out.data_dir.join("table_same_policy.parquet"),
                provenance("same-policy probes", &crate::analysis::same_policy::DIR),
            )),
        )?);
    }
    Ok(v)
}

/// Each candidate robot model's runs under `<data>/model_probe/<sim>/<budget>/`
/// ([`crate::analysis::model_probe`]) beside the authors' runs on PyBullet (`authors`: their
/// curves and stages) and ours (`f`): `figures/paper/table_model_probe_<sim>_<budget>.md`.
///
/// # Errors
/// A run that cannot be read, or a failed write.
fn model_probe_tables(
    out: &Outputs,
    f: &RlhfFrames,
    (authors, authors_stages): (&DataFrame, &DataFrame),
    authors_dir: &Path,
) -> Result<Vec<Outcome>, FigureError> {
    use crate::analysis::model_probe::model_probe_frame;
    use crate::analysis::peer_swap::{Stack, ours};
    use crate::analysis::{rlhf_curves_frame, rlhf_runs, rlhf_stages_frame};
    let mut v = vec![];
    for (sim, dir) in model_probe::probe_sims(authors_dir) {
        let runs = rlhf_runs(&dir)?;
        let (curves, stages) = (rlhf_curves_frame(&runs)?, rlhf_stages_frame(&runs)?);
        let name = "A candidate robot model, tried with our loop";
        v.extend(per_set_tables(out, &curves, name, &format!("table_model_probe_{sim}"), |set| {
            let on = |curves, stages| Stack { curves, stages, set };
            let frame = model_probe_frame(
                on(authors, authors_stages),
                ours(&f.curves, &f.stages),
                on(&curves, &stages),
            )?;
            let doc = model_probe::model_probe_doc(&frame, &sim, set, &dir, authors_dir, &out.data_dir)?;
            Ok((frame, doc))
        })?);
    }
    Ok(v)
}

/// The same-policy probes under `<authors_dir>/same-policy/` ([`crate::analysis::same_policy`]):
/// the comparison frame and its document, or `None` when there are none.
///
/// # Errors
/// A probe that cannot be read.
pub fn same_policy_table(authors_dir: &Path) -> Result<Option<(DataFrame, TableDoc)>, FigureError> {
    use crate::analysis::same_policy::{DIR, per_policy_frame, read_probes, same_policy_frame};
    let dir = authors_dir.join(DIR);
    let probes = read_probes(&dir)?;
    let frame = same_policy_frame(&probes)?;
    if frame.height() == 0 {
        return Ok(None);
    }
    let doc = same_policy::same_policy_doc(&frame, &per_policy_frame(&probes)?, &dir)?;
    Ok(Some((frame, doc)))
}
