//! The report's last sections: the authors' code beside ours, their code on our robot, the three
//! stacks' reward-model accuracy, the reward model on one policy's data from both robots, and
//! candidate robot models tried with our loop.

use super::*;
use crate::analysis::model_probe::{DIGITS, QUANTITIES};

/// The authors' code beside ours.
pub(super) fn peer_section(peers: &[(String, Frame)], figures: &str) -> Vec<Block> {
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

/// The authors' code on our robot: the swap that tells the simulator from the learner and loop.
pub(super) fn swap_section(swaps: &[(String, Frame)], figures: &str) -> Vec<Block> {
    if swaps.is_empty() {
        return vec![];
    }
    let mut b = vec![
        Block::Heading(3, "The authors' code on our robot".into()),
        Block::Text(
            "The same unchanged code trained on our robot (`benches/authors/run_authors.py --env adapref`: their \
             Bullet env id bound to `adapref env-server`, frames under `data/authors/rlhf-on-adapref/`). Against \
             their PyBullet runs only the simulator differs; against ours only the learner and loop. Each \
             difference with its permutation interval and p; \"differs\" where p < 0.05, else \"undecided at this \
             n\". Pairs at τ0: the share of the reward model's training pairs whose τ sits at τ0 over the last \
             quarter of the budget (mean over seeds). τ leaves τ0: the mean step of the first reward-model stage \
             whose pairs' mean τ exceeds τ's starting value 1 (the budget for a seed that never gets there), with \
             the simulator's and the learner and loop's permutation p; chosen after the swap's first seed. Last, \
             the swap's own Ada-Pref − Pref: where their code reverses on our robot but not on PyBullet, HalfCheetah's \
             reversal is the simulator's."
                .into(),
        ),
    ];
    for (budget, f) in swaps {
        let mut t = Table::new(&[
            ("task", Align::Left),
            ("method", Align::Left),
            ("seeds: PyBullet, on ours; ours", Align::Right),
            ("authors' final: PyBullet / our robot", Align::Right),
            ("ours", Align::Right),
            ("simulator [95% CI], p", Align::Right),
            ("learner and loop [95% CI], p", Align::Right),
            ("pairs at τ0: PyBullet / on ours / ours", Align::Right),
            ("τ leaves τ0: PyBullet / on ours / ours; simulator p, loop p", Align::Right),
            ("authors' code on our robot: Ada-Pref − Pref [95% CI], p", Align::Right),
        ]);
        for i in 0..f.len() {
            let d = |m: &str| {
                let x = f.num(i, &format!("{m}_diff"));
                if x.is_nan() {
                    "–".to_string()
                } else {
                    format!(
                        "{}, {} ({})",
                        ci(x, f.num(i, &format!("{m}_lo")), f.num(i, &format!("{m}_hi")), 0),
                        p_value(f.num(i, &format!("{m}_p"))),
                        f.text(i, &format!("{m}_verdict"))
                    )
                }
            };
            let share = |c: &str| {
                let x = f.num(i, c);
                if x.is_nan() { "–".to_string() } else { format!("{:.0}%", 100.0 * x) }
            };
            let escape = || {
                let at = |m: &str| {
                    let x = f.num(i, &format!("{m}_escape"));
                    if x.is_nan() { "–".to_string() } else { format!("{:.0}k", x / 1e3) }
                };
                let p = |m: &str| p_value(f.num(i, &format!("{m}_escape_p")));
                if f.num(i, "swap_escape").is_nan() {
                    "–".to_string()
                } else {
                    format!(
                        "{} / {} / {}; p {}, {}",
                        at("pybullet"),
                        at("swap"),
                        at("ours"),
                        p("sim"),
                        p("loop")
                    )
                }
            };
            t.row(vec![
                task(&f.text(i, "env")).into(),
                method(&f.text(i, "method")).into(),
                format!(
                    "{:.0}, {:.0}; {:.0}",
                    f.num(i, "pybullet_seeds"),
                    f.num(i, "swap_seeds"),
                    f.num(i, "ours_seeds")
                ),
                format!("{} / {}", num(f.num(i, "pybullet_final"), 0), num(f.num(i, "swap_final"), 0)),
                num(f.num(i, "ours_final"), 0),
                d("sim"),
                d("loop"),
                format!("{} / {} / {}", share("pybullet_tau0"), share("swap_tau0"), share("ours_tau0")),
                escape(),
                d("swap_gap"),
            ]);
        }
        b.push(Block::Text(format!("**Budget {budget}:**")));
        b.push(Block::Table(t));
        b.push(Block::Text(format!(
            "The full table: [`{figures}/paper/table_peer_swap_{budget}.md`]({figures}/paper/table_peer_swap_{budget}.md)."
        )));
    }
    b
}

/// The reward model's accuracy in the swap's three stacks: whether Ada-Pref's lead follows the
/// simulator.
pub(super) fn accuracy_section(accuracy: &[(String, Frame)], figures: &str) -> Vec<Block> {
    if accuracy.is_empty() {
        return vec![];
    }
    let mut b = vec![
        Block::Heading(3, "The reward model's accuracy in the three stacks".into()),
        Block::Text(
            "Per seed the reward model's test accuracy averaged over its stages in a window of timesteps fixed \
             in code after a look at the first seeds (early: 100k–200k; late: the budget's last half), then the \
             mean over seeds, for the authors' code on PyBullet, the same code on our robot and ours. Ada-Pref − \
             Pref within each stack, with its permutation p and verdict; then how the simulator and the learner \
             and loop move that gap (differences in differences with their 95% t intervals)."
                .into(),
        ),
    ];
    for (budget, f) in accuracy {
        let mut t = Table::new(&[
            ("task", Align::Left),
            ("timesteps", Align::Left),
            ("accuracy, Pref / Ada-Pref: PyBullet; on ours; ours", Align::Right),
            ("Ada-Pref − Pref, p: PyBullet; on ours; ours", Align::Right),
            ("the gap's change: simulator [95% CI]", Align::Right),
            ("learner and loop [95% CI]", Align::Right),
        ]);
        for i in 0..f.len() {
            let acc = |s: &str| {
                format!(
                    "{} / {}",
                    num(f.num(i, &format!("{s}_pref")), 3),
                    num(f.num(i, &format!("{s}_ada")), 3)
                )
            };
            let gap = |s: &str| {
                let x = f.num(i, &format!("{s}_gap"));
                if x.is_nan() {
                    "–".to_string()
                } else {
                    format!(
                        "{x:+.3}, p {}, {}",
                        p_value(f.num(i, &format!("{s}_gap_p"))),
                        f.text(i, &format!("{s}_gap_verdict"))
                    )
                }
            };
            let did = |s: &str| {
                let x = f.num(i, &format!("{s}_did"));
                format!(
                    "{}, {}",
                    ci(x, f.num(i, &format!("{s}_did_lo")), f.num(i, &format!("{s}_did_hi")), 3),
                    f.text(i, &format!("{s}_did_verdict"))
                )
            };
            t.row(vec![
                task(&f.text(i, "env")).into(),
                format!(
                    "{} ({:.0}k–{:.0}k]",
                    f.text(i, "window"),
                    f.num(i, "from") / 1e3,
                    f.num(i, "to") / 1e3
                ),
                format!("{}; {}; {}", acc("pybullet"), acc("swap"), acc("ours")),
                format!("{}; {}; {}", gap("pybullet"), gap("swap"), gap("ours")),
                did("sim"),
                did("loop"),
            ]);
        }
        b.push(Block::Text(format!("**Budget {budget}:**")));
        b.push(Block::Table(t));
        b.push(Block::Text(format!(
            "The full table: [`{figures}/paper/table_peer_accuracy_{budget}.md`]({figures}/paper/table_peer_accuracy_{budget}.md)."
        )));
    }
    b
}

/// The reward model on one saved policy's data from both robots
/// ([`crate::analysis::same_policy`]), when its probes are committed.
pub(super) fn same_policy_section(f: &Frame, figures: &str) -> Vec<Block> {
    if f.len() == 0 {
        return vec![];
    }
    let mut t = Table::new(&[
        ("task", Align::Left),
        ("gait", Align::Left),
        ("quantity", Align::Left),
        ("policies", Align::Right),
        ("on PyBullet", Align::Right),
        ("on ours", Align::Right),
        ("ours − PyBullet [95% CI], p", Align::Right),
        ("verdict", Align::Left),
    ]);
    for i in 0..f.len() {
        let d = f.num(i, "diff");
        t.row(vec![
            task(&f.text(i, "task")).into(),
            f.text(i, "gait"),
            f.text(i, "quantity"),
            format!("{}", f.num(i, "policies")),
            num(f.num(i, "pybullet"), 3),
            num(f.num(i, "adapref"), 3),
            format!("{}, p {}", ci(d, f.num(i, "diff_lo"), f.num(i, "diff_hi"), 3), p_value(f.num(i, "p"))),
            f.text(i, "verdict"),
        ]);
    }
    vec![
        Block::Heading(3, "The reward model on one policy's data from both robots".into()),
        Block::Text(
            "Saved policies of the authors' code (trained on PyBullet or on our robot) act on both robots, and \
             Pref's and Ada-Pref's reward models (Table 5) train from scratch on each recording, a stage per \
             rollout: with the gait held fixed, a difference is the simulator's data alone. Each gait compared on \
             its own: the best model of a 1M-step run, of a 150k-step run, and SB3's untrained policy. Levels over \
             the last half of the stages; ours − PyBullet paired by policy, exact sign-flip p."
                .into(),
        ),
        Block::Table(t),
        Block::Text(format!(
            "The full table, with every recording's levels: [`{figures}/paper/table_same_policy.md`]({figures}/paper/table_same_policy.md)."
        )),
    ]
}

/// Each candidate robot model tried with our loop ([`crate::analysis::model_probe`]); `probes`
/// are keyed `<sim>_<budget>`.
pub(super) fn model_probe_section(probes: &[(String, Frame)], figures: &str) -> Vec<Block> {
    let mut b = vec![];
    for (key, f) in probes {
        let (sim, budget) = key.rsplit_once('_').unwrap_or((key.as_str(), ""));
        let mut t = Table::new(&[
            ("task", Align::Left),
            ("quantity", Align::Left),
            ("seeds", Align::Right),
            ("authors on PyBullet", Align::Right),
            ("ours, `bullet-ankles`", Align::Right),
            ("ours, candidate", Align::Right),
            ("candidate − authors", Align::Right),
            ("verdict", Align::Left),
            ("candidate − old model", Align::Right),
            ("verdict", Align::Left),
        ]);
        for i in 0..f.len() {
            let quantity = f.text(i, "quantity");
            let gap = quantity.contains('−');
            let d = QUANTITIES.iter().position(|q| *q == quantity).map_or(0, |k| DIGITS[k]);
            let level = |m: &str| {
                let x = f.num(i, m);
                if gap {
                    ci(x, f.num(i, &format!("{m}_lo")), f.num(i, &format!("{m}_hi")), d)
                } else {
                    num(x, d)
                }
            };
            let diff = |m: &str| {
                let c = ci(f.num(i, m), f.num(i, &format!("{m}_lo")), f.num(i, &format!("{m}_hi")), d);
                let p = f.num(i, &format!("{m}_p"));
                if p.is_nan() { c } else { format!("{c}, p {}", p_value(p)) }
            };
            t.row(vec![
                task(&f.text(i, "env")).into(),
                f.text(i, "quantity"),
                format!("{}; {}; {}", f.num(i, "authors_n"), f.num(i, "old_n"), f.num(i, "new_n")),
                level("authors"),
                level("old"),
                level("new"),
                diff("vs_authors"),
                f.text(i, "vs_authors_verdict"),
                diff("vs_old"),
                f.text(i, "vs_old_verdict"),
            ]);
        }
        b.push(Block::Heading(3, format!("A candidate robot model, `{sim}`, with our loop at {budget}")));
        b.push(Block::Text(
            "Our loop (Table 5's settings) on a candidate model of the robot, beside the authors' code on PyBullet \
             and our paper-scale runs on the model they were made on, read up to the same budget: each method's \
             final return, then Ada-Pref − Pref within each stack and its change (a difference in differences, \
             Welch t interval). Fixed before the candidate's runs were read: the budget, the seeds and the \
             question, whether the candidate's gap differs from the old model's. The last two rows were added \
             after the finals were read (exploratory): when Ada-Pref's reward model leaves τ0, and the early \
             accuracy gap."
                .into(),
        ));
        b.push(Block::Table(t));
        b.push(Block::Text(format!(
            "The full table: [`{figures}/paper/table_model_probe_{key}.md`]({figures}/paper/table_model_probe_{key}.md)."
        )));
    }
    b
}
