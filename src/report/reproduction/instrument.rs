//! What the instrument was checked against, and the limits said plainly.

use super::*;

/// What the instrument was checked against: PyBullet, Stable-Baselines3 and the authors' code.
pub(super) fn instrument(
    data_dir: &Path,
    peers: &[(String, Frame)],
    figures: &str,
) -> Result<Vec<Block>, FigureError> {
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
    let hop = Frame::read(&data_dir.join("table_parity_hop_rate.parquet"))?;
    if let Some(df) = hop.0.as_ref() {
        let count = |i: usize| format!("{:.0} of {:.0}", hop.num(i, "hops"), hop.num(i, "seeds"));
        items.push(format!(
            "**How often PPO learns to hop, against SB3 on the same env** (Hopper, true reward, 300k, a protocol \
             fixed before the runs): adapref hops in {} seeds, SB3 2.3.2 in {}. {} ([the table]({figures}/\
             table_parity_hop_rate.md))",
            count(0),
            count(1),
            crate::figures::learning_parity::hop_rate_verdict(df)?
        ));
    }
    let cheetah = Frame::read(&data_dir.join("table_parity_cheetah.parquet"))?;
    if cheetah.len() > 0 && cheetah.num(0, "diff").is_finite() {
        items.push(format!(
            "**PPO's level on HalfCheetah, against SB3 on the same env** (true reward, 300k, a protocol fixed \
             before the runs): SB3 − adapref {}, p {}: {} ([the table]({figures}/table_parity_cheetah.md)).",
            ci(cheetah.num(0, "diff"), cheetah.num(0, "ci_lo"), cheetah.num(0, "ci_hi"), 0),
            p_value(cheetah.num(0, "p")),
            cheetah.text(0, "verdict")
        ));
    }
    let ant = Frame::read(&data_dir.join("table_parity_ant_placement.parquet"))?;
    if let Some(df) = ant.0.as_ref().filter(|_| (0..ant.len()).all(|i| ant.num(i, "diff").is_finite())) {
        let said = |i: usize| {
            format!(
                "{}, p {}, {}",
                ci(ant.num(i, "diff"), ant.num(i, "ci_lo"), ant.num(i, "ci_hi"), 0),
                p_value(ant.num(i, "p")),
                ant.text(i, "verdict")
            )
        };
        items.push(format!(
            "**Where Ant's plateau comes from** (true reward, 1M, a protocol fixed before the runs): SB3 on \
             PyBullet − SB3 on our Ant {}; SB3 − adapref PPO on our Ant {}. Placed in: {} ([the table]({figures}/\
             table_parity_ant_placement.md)).",
            said(0),
            said(1),
            crate::analysis::ant_placement::placement(df)?
        ));
    }
    if let Some(said) = transfer_said(&Frame::read(&data_dir.join("table_parity_transfer.parquet"))?) {
        items.push(format!(
            "**Trained policies on the other simulator** (each run deterministically on both; the share of its \
             return a policy keeps on the one it was not trained on): {said}. A gait that keeps its return is \
             simulated alike; the parity suite's recorded runs do not visit learned gaits ([the table]({figures}/\
             table_parity_transfer.md))."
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

/// What reads a set of the paper-scale study, in a few words.
fn set_readers(set: &str) -> &'static str {
    use crate::experiments::ExperimentSet as S;
    match crate::ident::parse::<S>(set) {
        Ok(S::Seg1) => "Table 1, the quadratic table, Figures 2 (top), 4, 7 and 8",
        Ok(S::Seg1Accuracy) => "Table 2",
        Ok(S::Rho0) => "Figure 8",
        Ok(S::Seg25) => "Table 3, Figure 2 (bottom)",
        Ok(S::Seg25Accuracy) => "Table 4",
        _ => "beyond the paper",
    }
}

/// Which simulator model each set's Ant runs were made on ([`crate::analysis::models_by_set`]), as
/// a sentence: one model named, or each model's sets (current model first) with their runs and
/// what reads them.
fn ant_model_census(models: &[(String, crate::envs::Sim, usize)]) -> String {
    let current = crate::envs::Sim::default();
    let mut sims: Vec<crate::envs::Sim> = vec![];
    for (_, sim, _) in models {
        if !sims.contains(sim) {
            sims.push(*sim);
        }
    }
    sims.sort_by_key(|s| *s != current);
    let groups: Vec<String> = sims
        .iter()
        .map(|sim| {
            let sets: Vec<String> = models
                .iter()
                .filter(|(_, s, _)| s == sim)
                .map(|(set, _, n)| format!("{set} ({n} runs: {})", set_readers(set)))
                .collect();
            let which = if *sim == current { "the current model" } else { "an earlier model" };
            format!("on `{}`, {which}: {}", sim.as_str(), sets.join(", "))
        })
        .collect();
    match sims.as_slice() {
        [] => String::new(),
        [only] => format!(
            "Every Ant run is on `{}`{}.",
            only.as_str(),
            if *only == current { ", the current model" } else { "" }
        ),
        _ => format!(
            "The Ant runs are being rerun on the current model a set at a time, each set moved in whole, so \
             a table of one set reads one model; by model (each run's `ppo.sim`): {}.",
            groups.join("; ")
        ),
    }
}

/// What differs from the paper, said plainly. `ant_models`: the census of
/// [`crate::analysis::models_by_set`] for Ant.
pub(super) fn limits(tables: &[Frame], ant_models: &[(String, crate::envs::Sim, usize)]) -> Vec<Block> {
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
            format!(
                "**Simulator.** The robots are PyBullet's envs rebuilt on rapier3d and checked against PyBullet's \
             recorded runs (zero, random and replayed actions), not PyBullet itself. Learned gaits are not in \
             those runs, and trained policies do not all keep their return on the other simulator (above). The \
             Ant's ankles were found to lag in Bullet (its unnormalised axes) and now do here too (model \
             `bullet-ankles`), but PyBullet's own Ant gait does not keep all its return on ours (BENCHMARKS.md, \
             \"Placing Ant's plateau\"). {} The authors' code on PyBullet is the peer that separates simulator \
             from method.",
            ant_model_census(ant_models)
        ),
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

/// The transfer table in words: per task and training simulator, how many policies and the range
/// of the share of their return kept on the other simulator; `None` without the table.
fn transfer_said(t: &Frame) -> Option<String> {
    use std::collections::BTreeMap;
    let mut groups: BTreeMap<(String, String), Vec<f64>> = BTreeMap::new();
    for i in (0..t.len()).filter(|&i| t.num(i, "retained").is_finite()) {
        groups.entry((t.text(i, "task"), t.text(i, "trained_on"))).or_default().push(t.num(i, "retained"));
    }
    let parts: Vec<String> = groups
        .into_iter()
        .map(|((task_name, on), v)| {
            let (lo, hi) =
                v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| (l.min(x), h.max(x)));
            let from = if on == "pybullet" { "PyBullet's" } else { "ours" };
            let kept = if v.len() == 1 {
                format!("{:.0}%", 100.0 * lo)
            } else {
                format!("{:.0}–{:.0}%", 100.0 * lo, 100.0 * hi)
            };
            let policies = if v.len() == 1 { "policy" } else { "policies" };
            format!("{}, {} {policies} trained on {from}: {kept}", task(&task_name), v.len())
        })
        .collect();
    (!parts.is_empty()).then(|| parts.join("; "))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::Sim;

    #[test]
    fn the_ant_model_census_names_every_sets_model_current_first() {
        let mixed = [
            ("seg1-acc".to_string(), Sim::MotorOnlyAnkles, 20),
            ("seg1".to_string(), Sim::BulletAnkles, 30),
            ("rho0".to_string(), Sim::BulletAnkles, 10),
        ];
        let text = ant_model_census(&mixed);
        let current =
            text.find("on `bullet-ankles`, the current model: seg1 (30 runs: Table 1").expect(&text);
        let earlier =
            text.find("on `motor-only-ankles`, an earlier model: seg1-acc (20 runs: Table 2)").expect(&text);
        assert!(current < earlier, "{text}");
        assert!(text.contains("rho0 (10 runs: Figure 8)"), "{text}");
        let one = ant_model_census(&mixed[1..]);
        assert_eq!(one, "Every Ant run is on `bullet-ankles`, the current model.");
    }
}
