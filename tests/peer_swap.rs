//! The swap (the authors' code on our robot) splits a difference between the stacks into the
//! simulator's part and the learner and loop's part: each is tested on its own pair of stacks
//! cut at the same budget, and a part the seeds cannot decide is `undecided`, never agreement.

use adapref::analysis::peer_authors::{ON_PYBULLET, frames_under};
use adapref::analysis::peer_swap::{ON_ADAPREF, Stack, ours, swap_frame};
use adapref::figures::tables::peer_swap::swap_doc;
use adapref::store::str_column;
use polars::prelude::*;

mod common;
use common::{authors_run, stack};

/// Our runs of `method` on HalfCheetah, seed `s` at `base + 10 s` every 10,240 steps up to
/// 200k (1e4 past the authors' 100k budget, which must not count), with `tau_at_min` pairs at
/// τ0 at every stage and a mean τ of 0.2 until the stage `leaves[s]` (1-based; 0 for never), 2.0
/// from there: the curves and the stages frame.
fn ours_run(method: &str, base: f64, tau_at_min: f64, leaves: [usize; 5]) -> (DataFrame, DataFrame) {
    let (mut curves, mut stages) = (vec![], vec![]);
    for seed in 0..5u64 {
        let t: Vec<f64> = (1..=20).map(|k| 10_240.0 * k as f64).collect();
        let r: Vec<f64> =
            t.iter().map(|&t| if t <= 102_400.0 { base + 10.0 * seed as f64 } else { 1e4 }).collect();
        let n = t.len();
        let tags = |df: Vec<Column>| {
            let mut c = vec![
                Column::new("set".into(), vec!["seg1"; n]),
                Column::new("env".into(), vec!["half-cheetah"; n]),
                Column::new("method".into(), vec![method; n]),
                Column::new("seed".into(), vec![seed; n]),
                Column::new("timesteps".into(), t.clone()),
            ];
            c.extend(df);
            DataFrame::new_infer_height(c).unwrap()
        };
        curves.push(tags(vec![
            Column::new("mean_return".into(), r),
            Column::new("mean_length".into(), vec![1000.0; n]),
        ]));
        let k = leaves[seed as usize];
        let tau_mean: Vec<f64> = (1..=n).map(|i| if k > 0 && i >= k { 2.0 } else { 0.2 }).collect();
        stages.push(tags(vec![
            Column::new("tau_mean".into(), tau_mean),
            Column::new("tau_at_min".into(), vec![tau_at_min; n]),
        ]));
    }
    (stack(curves), stack(stages))
}

#[test]
fn the_swap_puts_a_difference_in_the_simulator_when_the_authors_code_on_our_robot_matches_ours() {
    let root = tempfile::tempdir().unwrap();
    for seed in 0..5u64 {
        let s = 10.0 * seed as f64;
        // The authors on PyBullet: Ada-Pref 2500 + 10 s, 10% of pairs at τ0.
        authors_run(
            root.path(),
            "rlhf",
            "100k",
            ("half-cheetah", "ada-pref", seed),
            &[2500.0 + s; 10],
            0.1,
            &[],
        );
        // Their code on our robot: 2000 + 10 s, 60% at τ0, as ours.
        authors_run(
            root.path(),
            "rlhf-on-adapref",
            "100k",
            ("half-cheetah", "ada-pref", seed),
            &[2000.0 + s; 10],
            0.6,
            &[],
        );
    }
    // One Pref seed on our robot only: a row, but nothing can be decided from one seed.
    authors_run(
        root.path(),
        "rlhf-on-adapref",
        "100k",
        ("half-cheetah", "pref", 0),
        &[2000.0; 10],
        f64::NAN,
        &[],
    );
    let (pc, ps) = frames_under(root.path(), ON_PYBULLET).unwrap();
    let (wc, ws) = frames_under(root.path(), ON_ADAPREF).unwrap();
    let (oc, os) = ours_run("ada-pref", 2000.0, 0.6, [0; 5]);
    let on = |curves, stages| Stack { curves, stages, set: "100k" };
    let f = swap_frame(on(&wc, &ws), on(&pc, &ps), ours(&oc, &os)).unwrap();
    assert_eq!(str_column(&f, "method").unwrap(), ["pref", "ada-pref"], "{f}");
    let col = |c: &str| -> Vec<f64> { f.column(c).unwrap().f64().unwrap().into_no_null_iter().collect() };
    // Our evaluations past the budget (1e4) do not count: our final is 2020, as theirs on our robot.
    assert_eq!(col("ours_final")[1], 2020.0);
    assert_eq!((col("pybullet_final")[1], col("swap_final")[1]), (2520.0, 2020.0));
    // The simulator: −500 with 5 + 5 seeds, p = 2/252; the learner and loop: 0, not decided.
    assert_eq!(col("sim_diff")[1], -500.0);
    assert!((col("sim_p")[1] - 2.0 / 252.0).abs() < 1e-12);
    assert_eq!(col("loop_diff")[1], 0.0);
    let (sim, lp) = (str_column(&f, "sim_verdict").unwrap(), str_column(&f, "loop_verdict").unwrap());
    assert_eq!((sim[1].as_str(), lp[1].as_str()), ("differs (lower)", "undecided at this n"));
    // The τ0 shares over the last quarter, per stack.
    for (c, want) in [("pybullet_tau0", 0.1), ("swap_tau0", 0.6), ("ours_tau0", 0.6)] {
        assert!((col(c)[1] - want).abs() < 1e-12, "{c}: {} against {want}", col(c)[1]);
    }
    // The swap's own gain: its Ada-Pref seeds (2020 on average) against its lone Pref seed (2000).
    // Of the six ways to pick the Pref seed, three (either 2000, or 2040) give a gap of 20 or more
    // either way: p = 3/6.
    assert_eq!(col("swap_gap_diff")[1], 20.0);
    assert!((col("swap_gap_p")[1] - 0.5).abs() < 1e-12, "{}", col("swap_gap_p")[1]);
    assert_eq!(str_column(&f, "swap_gap_verdict").unwrap()[1], "undecided at this n");
    assert!(col("swap_gap_diff")[0].is_nan());
    // The lone Pref seed: no PyBullet or our Pref runs to compare with, so no verdict.
    assert_eq!((col("swap_seeds")[0], col("pybullet_seeds")[0]), (1.0, 0.0));
    assert_eq!((sim[0].as_str(), lp[0].as_str()), ("–", "–"));
    let md = swap_doc(&f, "100k", root.path(), std::path::Path::new("data/paper")).unwrap().markdown();
    assert!(md.contains("| half-cheetah | Ada-Pref | 5, 5; 5 |") && md.contains("differs (lower)"), "{md}");
    assert!(md.contains("10% / 60% / 60%"), "{md}");
}

#[test]
fn tau_leaving_tau0_later_on_our_robot_is_put_in_the_simulator_and_a_seed_that_never_leaves_counts_as_the_budget()
 {
    let root = tempfile::tempdir().unwrap();
    // Mean τ 0.2 (every pair at τ0) until stage k of 10 (k·10k steps), 2.0 from there.
    let leaving = |k: usize| -> Vec<f64> { (1..=10).map(|i| if i >= k { 2.0 } else { 0.2 }).collect() };
    for seed in 0..5u64 {
        let run = ("half-cheetah", "ada-pref", seed);
        // The same code leaves τ0 at 20k on PyBullet and at 60k on our robot.
        authors_run(root.path(), "rlhf", "100k", run, &[2500.0; 10], 0.1, &leaving(2));
        authors_run(root.path(), "rlhf-on-adapref", "100k", run, &[2000.0; 10], 0.6, &leaving(6));
    }
    let (pc, ps) = frames_under(root.path(), ON_PYBULLET).unwrap();
    let (wc, ws) = frames_under(root.path(), ON_ADAPREF).unwrap();
    // Ours: seeds 0–3 leave at stage 8 (81,920 steps); seed 4 at stage 12 (122,880), past our
    // budget of 100,352 steps (the rollout boundary after 100k), so it counts as never.
    let (oc, os) = ours_run("ada-pref", 2000.0, 0.6, [8, 8, 8, 8, 12]);
    let on = |curves, stages| Stack { curves, stages, set: "100k" };
    let f = swap_frame(on(&wc, &ws), on(&pc, &ps), ours(&oc, &os)).unwrap();
    let col = |c: &str| -> f64 { f.column(c).unwrap().f64().unwrap().get(0).unwrap() };
    assert_eq!((col("pybullet_escape"), col("swap_escape")), (20_000.0, 60_000.0), "{f}");
    assert!((col("ours_escape") - (4.0 * 81_920.0 + 100_352.0) / 5.0).abs() < 1e-9, "{}", col("ours_escape"));
    assert_eq!((col("pybullet_escaped"), col("swap_escaped"), col("ours_escaped")), (5.0, 5.0, 4.0));
    // Both parts separate their 5 + 5 seeds completely: p = 2/252 each.
    assert_eq!(col("sim_escape_diff"), 40_000.0);
    assert!(
        (col("sim_escape_p") - 2.0 / 252.0).abs() < 1e-12
            && (col("loop_escape_p") - 2.0 / 252.0).abs() < 1e-12
    );
    assert!(col("loop_escape_diff") > 25_000.0 && col("loop_escape_diff") < 26_000.0);
    let md = swap_doc(&f, "100k", root.path(), std::path::Path::new("data/paper")).unwrap().markdown();
    assert!(md.contains("20k (5) / 60k (5) / 86k (4)"), "{md}");
    assert!(md.contains("+40k, p 0.008; +26k, p 0.008"), "{md}");
}
