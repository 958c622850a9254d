//! The hop-rate comparison's reading and arithmetic (issue 31): adapref runs' final
//! evaluations and SB3 runs' final episodes become one row per seed, a seed hops above 1500,
//! and the table's counts, exact intervals, Fisher p and power are those of `adapref::stats`.

use adapref::analysis::hop_rate::{HOPS_ABOVE, hop_rate_frame, hop_rate_table_frame};
use adapref::ppo::FinalEval;
use adapref::stats::{Count, clopper_pearson, fisher_exact, fisher_power};
use adapref::store::{num_column, str_column};

fn adapref_run(dir: &std::path::Path, seed: u64, returns: Vec<f64>, done: bool) {
    let run = dir.join(format!("adapref-hopper-s{seed}"));
    std::fs::create_dir_all(&run).unwrap();
    let mean_return = returns.iter().sum::<f64>() / returns.len() as f64;
    let f =
        FinalEval { timesteps: 301_056, seed: 7, lengths: vec![1000; returns.len()], returns, mean_return };
    let path = run.join("final_eval.json");
    std::fs::write(&path, serde_json::to_string(&f).unwrap()).unwrap();
    if done {
        adapref::store::mark_done(&run, &[path]).unwrap();
    }
}

fn sb3_run(dir: &std::path::Path, seed: u64, returns: Option<Vec<f64>>) {
    let mut v = serde_json::json!({"env": "hopper", "seed": seed, "timesteps": 300000, "evaluations": []});
    if let Some(r) = returns {
        v["final"] = serde_json::json!({"returns": r, "lengths": [1000, 200], "mean_return": 0.0});
    }
    std::fs::write(dir.join(format!("sb3-adapref-hopper-s{seed}.json")), v.to_string()).unwrap();
}

#[test]
fn hops_are_counted_from_the_final_episodes_and_compared_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    adapref_run(d, 0, vec![2000.0, 1800.0], true); // 1900: hops
    adapref_run(d, 1, vec![1600.0, 1400.0], true); // 1500: not above the line
    adapref_run(d, 2, vec![300.0, 200.0], true);
    adapref_run(d, 3, vec![3000.0, 3000.0], false); // unfinished: left out
    sb3_run(d, 0, Some(vec![2500.0, 2400.0]));
    sb3_run(d, 1, Some(vec![2500.0, 100.0])); // 1300
    let runs = hop_rate_frame(d).unwrap();
    assert_eq!(
        str_column(&runs, "stack").unwrap(),
        ["adapref", "adapref", "adapref", "sb3-adapref", "sb3-adapref"]
    );
    let ret = num_column(&runs, "final_return").unwrap();
    assert_eq!(ret, vec![1900.0, 1500.0, 250.0, 2450.0, 1300.0]);
    assert_eq!(num_column(&runs, "final_length").unwrap()[3], 600.0);
    assert!(HOPS_ABOVE == 1500.0);
    let t = hop_rate_table_frame(&runs).unwrap();
    assert_eq!(num_column(&t, "hops").unwrap(), vec![1.0, 1.0]);
    assert_eq!(num_column(&t, "seeds").unwrap(), vec![3.0, 2.0]);
    let (a, b) = (Count { k: 1, n: 3 }, Count { k: 1, n: 2 });
    let ci = clopper_pearson(a, 0.95);
    assert_eq!((num_column(&t, "ci_lo").unwrap()[0], num_column(&t, "ci_hi").unwrap()[0]), (ci.lo, ci.hi));
    assert_eq!(num_column(&t, "fisher_p").unwrap()[0], fisher_exact(a, b));
    assert_eq!(num_column(&t, "power").unwrap()[1], fisher_power(3, 0.5, 2, 0.85, 0.05));
    assert_eq!(num_column(&t, "median_return").unwrap(), vec![1500.0, 1875.0]);

    // An SB3 run without its final episodes was made under another protocol: refused by name.
    sb3_run(d, 2, None);
    let e = hop_rate_frame(d).unwrap_err().to_string();
    assert!(e.contains("sb3-adapref-hopper-s2.json") && e.contains("no 'final' episodes"), "{e}");
}

#[test]
fn no_runs_is_an_empty_comparison() {
    let t = hop_rate_table_frame(&hop_rate_frame(std::path::Path::new("/nonexistent/hop")).unwrap()).unwrap();
    assert_eq!(num_column(&t, "seeds").unwrap(), vec![0.0, 0.0]);
    assert!(num_column(&t, "fisher_p").unwrap()[0].is_nan());
}
