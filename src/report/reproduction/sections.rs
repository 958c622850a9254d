//! One section per claim family: each paper table, the τ claims, ρ0, the language study and the
//! beyond-paper sets, each with its figure, runs and command (the authors' code beside ours is in
//! `peers.rs`).

use super::*;

/// One section per paper table: its rows beside the published ones, the figure and the command.
pub(super) fn paper_table_section(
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
pub(super) fn tau_section(tau1: &Frame, tau2: &Frame, figures: &str) -> Vec<Block> {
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
pub(super) fn rho0_section(rho0: &[Rho0], figures: &str) -> Vec<Block> {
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
pub(super) fn language_section(lang: &Frame, figures: &str) -> Vec<Block> {
    let mut b = vec![Block::Heading(2, "Language: Ada-DPO against DPO (Figures 3, 5, 6, 8 right)".into())];
    if lang.len() == 0 {
        b.push(Block::Text(format!("Not run yet: needs the language runs (`{LANG_RUNS}`).")));
        return b;
    }
    b.push(Block::Text(
        "The paper's second study at a scale a CPU runs: a small causal transformer, a synthetic summarisation \
         task whose gold reward is known, judged by that gold reward (which charges every repeated word and \
         counts length on distinct words, so padding cannot raise a score; the win rate is over 4 samples of \
         each of 200 held-out prompts). Each seed shares its data, split and SFT \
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
        "Runs: `data/lang/runs/` (10 seeds per loss, 5-seed sweeps and arms). Made by `{LANG_RUNS}`; redrawn by \
         `{REGENERATE}`. Figure 6 (the case study): [`{figures}/fig6_case_study_language.md`]({figures}/fig6_case_study_language.md)."
    )));
    b
}

/// The arms of the language study: tuned baselines, learning rates, the noisy-label
/// losses, and β = 1 where τ reaches τmax.
pub(super) fn language_arms_section(arms: &Frame, tau: &Frame, figures: &str) -> Vec<Block> {
    let mut b = vec![Block::Heading(
        3,
        "Fair baselines, learning rates, noisy-label losses and the τmax regime".into(),
    )];
    if arms.len() == 0 && tau.len() == 0 {
        b.push(Block::Text(format!("Not run yet: needs the runs of the study's arms (`{LANG_RUNS}`).")));
        return b;
    }
    if arms.len() > 0 {
        b.push(Block::Text(format!(
            "Ada-DPO against each baseline tuned on validation over the paper's grid, across learning rates, against \
             cDPO and robust DPO on the mixed labellers, and at β = 1; paired by seed over the sweep's 5 seeds, so \
             no row can be decided (the smallest sign-flip p is 0.0625) and each is read by its interval. Settings \
             and grids: [the table]({figures}/table_lang_arms.md)."
        )));
        let mut t = Table::new(&[
            ("arm", Align::Left),
            ("condition", Align::Left),
            ("metric", Align::Left),
            ("baseline (setting)", Align::Left),
            ("Ada-DPO (setting)", Align::Left),
            ("Ada-DPO − baseline [95% CI]", Align::Right),
            ("p (Holm)", Align::Right),
            ("verdict", Align::Left),
        ]);
        for i in 0..arms.len() {
            t.row(vec![
                arms.text(i, "family"),
                arms.text(i, "condition"),
                arms.text(i, "metric"),
                format!(
                    "{} {:.1} ({})",
                    arms.text(i, "baseline"),
                    100.0 * arms.num(i, "baseline_mean"),
                    arms.text(i, "baseline_setting")
                ),
                format!("{:.1} ({})", 100.0 * arms.num(i, "ada"), arms.text(i, "ada_setting")),
                ci(
                    100.0 * arms.num(i, "diff"),
                    100.0 * arms.num(i, "ci_lo"),
                    100.0 * arms.num(i, "ci_hi"),
                    1,
                ),
                p_holm(arms.num(i, "perm_p"), arms.num(i, "holm_p")),
                bold(&arms.text(i, "verdict")),
            ]);
        }
        b.push(Block::Table(t));
    }
    if tau.len() > 0 {
        b.push(Block::Text(format!(
            "Where Ada-DPO's τ sits on its training pairs (the paper's summarisation runs: about 40% at τmax); \
             [the table]({figures}/table_lang_tau_max.md)."
        )));
        let mut t = Table::new(&[
            ("condition", Align::Left),
            ("β", Align::Right),
            ("runs", Align::Right),
            ("at τ0", Align::Right),
            ("at τmax", Align::Right),
            ("median τ", Align::Right),
            ("largest τ", Align::Right),
        ]);
        for i in 0..tau.len() {
            t.row(vec![
                tau.text(i, "condition"),
                num(tau.num(i, "beta"), 1),
                num(tau.num(i, "runs"), 0),
                format!("{:.1}%", 100.0 * tau.num(i, "at_tau0")),
                format!("{:.1}%", 100.0 * tau.num(i, "at_tau_max")),
                num(tau.num(i, "median"), 3),
                num(tau.num(i, "max"), 3),
            ]);
        }
        b.push(Block::Table(t));
    }
    b
}

/// The studies beyond the paper.
pub(super) fn beyond_section(beyond: &[Beyond], figures: &str) -> Vec<Block> {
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
