//! Placing Ant's plateau (issue 31): the three stacks' final evaluations are read from their
//! run files, the simulator and learner comparisons are the house's permutation test and
//! equivalence test on those finals, and the placement follows from their verdicts.

use adapref::analysis::ant_placement::{
    MARGIN, ant_comparisons_frame, ant_placement_frame, ant_stacks_frame, placement,
};
use adapref::ppo::FinalEval;
use adapref::stats::{Claim, compare_means, mean, t_interval};
use adapref::store::{num_column, str_column};

fn adapref_run(dir: &std::path::Path, task: &str, seed: u64, ret: f64, done: bool) {
    let run = dir.join(format!("adapref-{task}-s{seed}"));
    std::fs::create_dir_all(&run).unwrap();
    let f = FinalEval {
        timesteps: 1_001_472,
        seed: 7,
        lengths: vec![1000; 2],
        returns: vec![ret - 1.0, ret + 1.0],
        mean_return: ret,
    };
    let path = run.join("final_eval.json");
    std::fs::write(&path, serde_json::to_string(&f).unwrap()).unwrap();
    if done {
        adapref::store::mark_done(&run, &[path]).unwrap();
    }
}

fn sb3_run(dir: &std::path::Path, stack: &str, seed: u64, ret: Option<f64>) {
    let mut v = serde_json::json!({"env": "ant", "seed": seed, "timesteps": 1000000, "evaluations": []});
    if let Some(r) = ret {
        v["final"] =
            serde_json::json!({"returns": [r - 10.0, r + 10.0], "lengths": [1000, 1000], "mean_return": r});
    }
    std::fs::write(dir.join(format!("{stack}-ant-s{seed}.json")), v.to_string()).unwrap();
}

fn study(dir: &std::path::Path, ours: &[f64], sb3_ours: &[f64], sb3_pybullet: &[f64]) {
    for (s, &r) in ours.iter().enumerate() {
        adapref_run(dir, "ant", s as u64, r, true);
    }
    for (s, &r) in sb3_ours.iter().enumerate() {
        sb3_run(dir, "sb3-adapref", s as u64, Some(r));
    }
    for (s, &r) in sb3_pybullet.iter().enumerate() {
        sb3_run(dir, "sb3-pybullet", s as u64, Some(r));
    }
}

#[test]
fn the_stacks_finals_are_read_and_compared_by_the_permutation_test() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (ours, sb3_ours, sb3_pybullet) = (
        [2690.0, 2860.0, 2086.0, 2875.0, 2715.0],
        [2500.0, 2610.0, 2400.0, 2550.0, 2700.0],
        [1500.0, 1300.0, 1650.0, 1420.0, 1580.0],
    );
    study(d, &ours, &sb3_ours, &sb3_pybullet);
    adapref_run(d, "ant", 9, 100.0, false); // unfinished: left out
    adapref_run(d, "hopper", 0, 900.0, true); // another task: left out
    let runs = ant_placement_frame(d).unwrap();
    let stack = str_column(&runs, "stack").unwrap();
    assert_eq!(stack.iter().filter(|s| *s == "adapref").count(), 5);
    assert_eq!(stack[0], "adapref");
    assert_eq!(stack[14], "sb3-pybullet");
    assert_eq!(num_column(&runs, "final_return").unwrap()[..5], ours);

    let stacks = ant_stacks_frame(&runs).unwrap();
    let ci = t_interval(&sb3_ours, 0.95);
    assert_eq!(num_column(&stacks, "mean").unwrap()[1], mean(&sb3_ours));
    assert_eq!(
        (num_column(&stacks, "ci_lo").unwrap()[1], num_column(&stacks, "ci_hi").unwrap()[1]),
        (ci.lo, ci.hi)
    );

    let c = ant_comparisons_frame(&runs).unwrap();
    let sim = compare_means(&sb3_pybullet, &sb3_ours, Claim::direction(true), false, 61);
    assert_eq!(num_column(&c, "diff").unwrap()[0], sim.diff);
    assert_eq!(num_column(&c, "p").unwrap()[0], sim.p);
    // 5 + 5 seeds with no overlap: the exact test's smallest p, 2/252.
    assert!((sim.p - 2.0 / 252.0).abs() < 1e-12, "{}", sim.p);
    let verdict = str_column(&c, "verdict").unwrap();
    assert_eq!(verdict[0], "differs (adapref's env higher)");
    assert_eq!(num_column(&c, "margin").unwrap()[0], MARGIN * mean(&sb3_pybullet));
    // The learner comparison: SB3 against adapref PPO on the same env, overlapping seeds.
    assert!(verdict[1].starts_with("undecided at this n"), "{}", verdict[1]);
    assert_eq!(placement(&c).unwrap(), "the simulator");
}

#[test]
fn equivalence_needs_both_one_sided_tests_and_places_the_plateau_nowhere() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let base = [2600.0, 2610.0, 2590.0, 2605.0, 2595.0];
    let shifted = base.map(|x| x + 5.0);
    study(d, &base, &shifted, &base);
    let c = ant_comparisons_frame(&ant_placement_frame(d).unwrap()).unwrap();
    let verdict = str_column(&c, "verdict").unwrap();
    assert_eq!(verdict, ["equivalent within ±260", "equivalent within ±260"]);
    assert_eq!(placement(&c).unwrap(), "neither");

    // The same gap with wide spreads is not equivalence.
    let dir = tempfile::tempdir().unwrap();
    let wide = [1600.0, 3600.0, 2100.0, 3100.0, 2600.0];
    study(dir.path(), &wide, &wide.map(|x| x + 5.0), &wide);
    let c = ant_comparisons_frame(&ant_placement_frame(dir.path()).unwrap()).unwrap();
    assert!(str_column(&c, "verdict").unwrap().iter().all(|v| v == "undecided at this n"));
    assert_eq!(placement(&c).unwrap(), "not placed at this n");
}

#[test]
fn missing_stacks_and_runs_of_another_protocol_are_said_so() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    study(d, &[2600.0, 2700.0], &[], &[]);
    let c = ant_comparisons_frame(&ant_placement_frame(d).unwrap()).unwrap();
    assert_eq!(str_column(&c, "verdict").unwrap(), ["no runs yet", "no runs yet"]);
    sb3_run(d, "sb3-pybullet", 0, None);
    let e = ant_placement_frame(d).unwrap_err().to_string();
    assert!(
        e.contains("sb3-pybullet-ant-s0.json") && e.contains("benches/learning_parity.sh ant-placement"),
        "{e}"
    );
}
