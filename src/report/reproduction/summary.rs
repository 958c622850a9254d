//! The report's first screen: the summary of Tables 1–4 and the quadratic table, then every
//! other claim with its verdict.

use super::*;

/// One summary row per task of each paper table: return and accuracy, paper vs ours.
pub(super) fn summary_paper_tables(tables: &[Frame]) -> Table {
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
pub(super) fn claims_comparable_accuracy(spec: &crate::analysis::paper_tables::PaperTable) -> bool {
    !spec.set.ends_with("-acc")
}

/// The accuracy verdict of row `i`: for a directional claim the house rule; for "comparable",
/// `differs (higher|lower)` where the permutation test rejects and otherwise `inconclusive`
/// (no equivalence margin was fixed before the runs, so a non-significant difference is not
/// called agreement).
pub(super) fn accuracy_verdict(
    spec: &crate::analysis::paper_tables::PaperTable,
    f: &Frame,
    i: usize,
) -> &'static str {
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

/// The summary of every claim outside the four tables.
pub(super) fn summary_other(
    tau1: &Frame,
    tau2: &Frame,
    rho0: &[Rho0],
    lang: &Frame,
    beyond: &[Beyond],
) -> Table {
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
