//! The reward model's accuracy in the swap's three stacks: each seed is averaged over the
//! stages inside a window fixed in code (the stages beside it do not count), Ada-Pref's lead is
//! tested within each stack, and a lead that one simulator shows and the other does not is put
//! in the simulator by a difference in differences.

use adapref::analysis::peer_accuracy::{EARLY, accuracy_frame, late};
use adapref::analysis::peer_authors::{ON_PYBULLET, frames_under};
use adapref::analysis::peer_swap::{Stack, ours};
use adapref::figures::tables::peer_accuracy::accuracy_doc;
use adapref::store::str_column;
use polars::prelude::*;

mod common;
use common::{authors_run, stack};

/// One stack's runs on HalfCheetah at a 1M budget: per method and seed `s` (0–4), stages at the
/// given timesteps with accuracy `acc(method, s, t)`, and flat curves; tagged `set`.
fn runs(set: &str, times: &[f64], acc: impl Fn(&str, u64, f64) -> f64) -> (DataFrame, DataFrame) {
    let (mut curves, mut stages) = (vec![], vec![]);
    for method in ["pref", "ada-pref"] {
        for seed in 0..5u64 {
            let tags = |t: &[f64]| {
                let n = t.len();
                vec![
                    Column::new("set".into(), vec![set; n]),
                    Column::new("env".into(), vec!["half-cheetah"; n]),
                    Column::new("method".into(), vec![method; n]),
                    Column::new("seed".into(), vec![seed; n]),
                    Column::new("budget".into(), vec![1e6; n]),
                    Column::new("timesteps".into(), t.to_vec()),
                ]
            };
            let evals = [1e6];
            let mut c = tags(&evals);
            c.push(Column::new("mean_return".into(), vec![2000.0]));
            c.push(Column::new("mean_length".into(), vec![1000.0]));
            curves.push(DataFrame::new_infer_height(c).unwrap());
            let mut s = tags(times);
            s.push(Column::new(
                "test_accuracy".into(),
                times.iter().map(|&t| acc(method, seed, t)).collect::<Vec<_>>(),
            ));
            stages.push(DataFrame::new_infer_height(s).unwrap());
        }
    }
    (stack(curves), stack(stages))
}

/// In a window: is `t` early, late (to `end`), or neither.
fn inside(t: f64, end: f64) -> (bool, bool) {
    (t > EARLY.0 && t <= EARLY.1, t > late(1e6).0 && t <= end)
}

#[test]
fn an_early_accuracy_lead_that_pybullet_shows_and_our_robot_does_not_is_put_in_the_simulator() {
    // Stages on the windows' edges and beside them; 0.0 outside the windows must not count.
    let theirs = [100_000.0, 150_000.0, 200_000.0, 300_000.0, 500_000.0, 750_000.0, 1e6];
    // Ours also at the first rollout boundary past 1M (1,001,472: counts) and after it (not).
    let mine = [100_000.0, 150_000.0, 200_000.0, 300_000.0, 750_000.0, 1_001_472.0, 1_003_520.0];
    let spread = |s: u64| 0.001 * s as f64;
    // PyBullet: Ada-Pref leads by 0.06 early; late both at 0.93.
    let (pc, ps) = runs("1m", &theirs, |m, s, t| match inside(t, 1e6) {
        (true, _) => 0.80 + spread(s) + if m == "ada-pref" { 0.06 } else { 0.0 },
        (_, true) => 0.93 + spread(s),
        _ => 0.0,
    });
    // Their code on our robot: no lead early; late both at 0.90.
    let (wc, ws) = runs("1m", &theirs, |_, s, t| match inside(t, 1e6) {
        (true, _) => 0.80 + spread(s),
        (_, true) => 0.90 + spread(s),
        _ => 0.0,
    });
    // Ours: as their code on our robot, but its last counted stage (1,001,472) reads 0.96.
    let (oc, os) = runs("seg1", &mine, |_, s, t| match inside(t, 1_001_472.0) {
        (true, _) => 0.80 + spread(s),
        (_, true) if t > 1e6 => 0.96,
        (_, true) => 0.90 + spread(s),
        _ => 0.0,
    });
    let on = |curves, stages| Stack { curves, stages, set: "1m" };
    let f = accuracy_frame(on(&wc, &ws), on(&pc, &ps), ours(&oc, &os)).unwrap();
    assert_eq!(str_column(&f, "window").unwrap(), ["early", "late"], "{f}");
    let col = |c: &str, i: usize| -> f64 { f.column(c).unwrap().f64().unwrap().get(i).unwrap() };
    let close = |x: f64, want: f64| (x - want).abs() < 1e-12;
    // Early: the seeds' means, 0.802 over seeds 0–4, only the two stages inside (100k, 200k].
    assert!(close(col("pybullet_pref", 0), 0.802) && close(col("pybullet_ada", 0), 0.862), "{f}");
    assert_eq!((col("pybullet_ada_seeds", 0), col("ours_pref_seeds", 0)), (5.0, 5.0));
    // PyBullet's lead separates its 5 + 5 seeds completely: p = 2/252, differs.
    assert!(close(col("pybullet_gap", 0), 0.06) && close(col("pybullet_gap_p", 0), 2.0 / 252.0));
    let v = |c: &str, i: usize| str_column(&f, c).unwrap()[i].clone();
    assert_eq!(v("pybullet_gap_verdict", 0), "differs (higher)");
    assert_eq!(
        (v("swap_gap_verdict", 0), v("ours_gap_verdict", 0)),
        ("undecided at this n".into(), "undecided at this n".into())
    );
    // The simulator takes the lead away (−0.06, its interval below 0); the learner and loop do not.
    assert!(close(col("sim_did", 0), -0.06) && col("sim_did_hi", 0) < 0.0, "{f}");
    assert_eq!(v("sim_did_verdict", 0), "differs (lower)");
    assert!(close(col("loop_did", 0), 0.0));
    assert_eq!(v("loop_did_verdict", 0), "undecided at this n");
    // Late: (500k, 1M] for theirs, to 1,001,472 for ours, whose last stage lifts each seed's mean
    // from 0.90 + 0.001 s to the mean with 0.96.
    assert_eq!((col("from", 1), col("to", 1), col("ours_budget", 1)), (500_000.0, 1e6, 1_001_472.0));
    assert!(close(col("pybullet_pref", 1), 0.932) && close(col("swap_pref", 1), 0.902));
    assert!(close(col("ours_pref", 1), (0.902 + 0.96) / 2.0), "{}", col("ours_pref", 1));
    // The simulator part of each method's level late: −0.03, p = 2/252.
    assert!(close(col("sim_pref_diff", 1), -0.03) && close(col("sim_pref_p", 1), 2.0 / 252.0));
    let md = accuracy_doc(&f, "1m", std::path::Path::new("data/authors"), std::path::Path::new("data/paper"))
        .unwrap()
        .markdown();
    assert!(
        md.contains("| half-cheetah | early (100k–200k] | 5 / 5; 5 / 5; 5 / 5 | 0.802 / 0.862 |"),
        "{md}"
    );
    assert!(md.contains("+0.060 [") && md.contains("p 0.008 | differs (higher)"), "{md}");
}

#[test]
fn the_authors_stages_carry_their_logged_test_accuracy() {
    let root = tempfile::tempdir().unwrap();
    authors_run(root.path(), "rlhf", "100k", ("half-cheetah", "pref", 0), &[2000.0; 3], f64::NAN, &[]);
    let (_, stages) = frames_under(root.path(), ON_PYBULLET).unwrap();
    let acc: Vec<f64> = stages.column("test_accuracy").unwrap().f64().unwrap().into_no_null_iter().collect();
    // The fixture logs `rm_accuracy` 0.9 at each of its three stages.
    assert_eq!(acc, [0.9; 3]);
}
