//! Sweeps: the grid expands to unique, idempotent jobs; the paper's two criteria pick the
//! right settings; a tiny real sweep goes from jobs to a table.

use adapref::envs::EnvName;
use adapref::experiments::sweep::{SweepGrid, criteria, prepare};
use adapref::figures::tables::sweep::write_sweep_table as write_table;
use adapref::rlhf::{Method, presets, run, write_run};
use polars::prelude::*;

fn grid(steps: usize) -> SweepGrid {
    let mut base = presets::quick(EnvName::Hopper, Method::Pref, 0);
    base.ppo.total_timesteps = steps;
    base.ppo.n_steps = 256;
    base.ppo.n_epochs = 1;
    base.ppo.eval_every = 256;
    base.ppo.eval_episodes = 1;
    base.reward_model.epochs = 1;
    SweepGrid {
        base,
        methods: vec![Method::Pref, Method::AdaPref],
        epochs: vec![1],
        lrs: vec![1e-2, 1e-3],
        tau_maxes: vec![1.0, 3.0],
        rho0s: vec![0.1],
        seeds: vec![0, 1],
    }
}

#[test]
fn grid_expands_to_unique_jobs_without_repeating_pref_over_tau() {
    let jobs = grid(512).jobs();
    // Pref: 2 lrs × 2 seeds; Ada-Pref: 2 lrs × 2 τmax × 1 ρ0 × 2 seeds.
    assert_eq!(jobs.len(), 4 + 8);
    let mut ids: Vec<&str> = jobs.iter().map(|j| j.id.as_str()).collect();
    ids.sort();
    ids.dedup();
    assert_eq!(ids.len(), 12);
    let j = jobs.iter().find(|j| j.id == "ada-pref-e1-lr0.001-tm3-r0.1-s1").unwrap();
    assert_eq!(
        (j.config.reward_model.adaptive.tau_max, j.config.ppo.seed, j.config.reward_model.lr),
        (3.0, 1, 1e-3)
    );
}

#[test]
fn criteria_pick_best_return_and_best_accuracy_per_method() {
    let summary = df!(
        "setting" => ["a1", "a2", "p1", "p2"],
        "method" => ["ada-pref", "ada-pref", "pref", "pref"],
        "seeds" => [3u32, 3, 3, 3],
        "return" => [100.0, 200.0, 50.0, 40.0],
        "final_return" => [90.0, 150.0, 45.0, 30.0],
        "final_ci_lo" => [80.0, 120.0, 40.0, 20.0],
        "final_ci_hi" => [95.0, 170.0, 50.0, 35.0],
        "final_iqm" => [90.0, 150.0, 45.0, 30.0],
        "accuracy" => [0.9, 0.8, 0.7, 0.75],
    )
    .unwrap();
    let rows = criteria(&summary).unwrap();
    // Criterion 1 maximises the paper's return; the chosen row carries its final return too.
    let best = rows.iter().find(|r| r.method == "ada-pref" && r.criterion == 1).unwrap();
    assert_eq!(
        (best.ret, best.final_return, best.final_ci.lo, best.final_ci.hi),
        (200.0, 150.0, 120.0, 170.0)
    );
    let pick =
        |m: &str, c: u8| rows.iter().find(|r| r.method == m && r.criterion == c).unwrap().setting.clone();
    assert_eq!((pick("ada-pref", 1), pick("ada-pref", 2)), ("a2".to_string(), "a1".to_string()));
    assert_eq!((pick("pref", 1), pick("pref", 2)), ("p1".to_string(), "p2".to_string()));
}

#[test]
fn tiny_sweep_runs_once_and_makes_a_table() {
    let dir = tempfile::tempdir().unwrap();
    let mut g = grid(512);
    g.lrs = vec![1e-2];
    g.tau_maxes = vec![1.0];
    let jobs = prepare(dir.path(), &g).unwrap();
    assert_eq!(jobs.len(), 4);
    assert!(jobs.iter().all(|j| !j.2));
    for (job, run_dir, _) in &jobs {
        let r = run(&job.config, |_, _| {}).unwrap();
        write_run(run_dir, &job.config, &r).unwrap();
    }
    assert!(prepare(dir.path(), &g).unwrap().iter().all(|j| j.2), "a rerun finds every job done");
    let md = write_table(dir.path(), 1.0 / 3.0).unwrap().markdown();
    assert_eq!(std::fs::read_to_string(dir.path().join("table.md")).unwrap(), md, "what was written");
    assert!(dir.path().join("table.html").exists(), "and its HTML beside it");
    assert!(md.contains("| pref | 1: best return | pref-e1-lr0.01 | 2 |"), "{md}");
    assert!(md.contains("ada-pref-e1-lr0.01-tm1-r0.1"), "{md}");
    assert!(dir.path().join("table.parquet").exists());
}
