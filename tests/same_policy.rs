//! The reward model on one policy's recorded data from both robots: a recording is cut into the
//! online loop's rollouts, the reward model trained on it learns a reward its input shows and
//! not one it cannot see, and the two robots are compared policy by policy with the paired
//! sign-flip test over the late stages only.

use std::path::Path;

use adapref::analysis::same_policy::{late_stages, per_policy_frame, read_probes, same_policy_frame};
use adapref::figures::tables::same_policy::same_policy_doc;
use adapref::rlhf::recorded::{probe_frame, read_recording, train_on};
use adapref::rlhf::{Method, presets};
use adapref::rng::Rng;
use adapref::store::{num_column, str_column, write_parquet};
use polars::prelude::*;

/// A recording of `steps` steps in `same_policy_rollouts.py`'s layout: two observation and one
/// action column drawn from `seed`, the reward `reward(obs_0, obs_1, act_0)`, an episode ending
/// every 7 steps and the alive term +1 on even steps.
fn recording(path: &Path, steps: usize, seed: u64, mut reward: impl FnMut(f64, f64, f64) -> f64) {
    let mut rng = Rng::new(seed);
    let mut draw = |_| rng.uniform_in(-1.0, 1.0);
    let (o0, o1, a0): (Vec<f64>, Vec<f64>, Vec<f64>) = (
        (0..steps).map(&mut draw).collect(),
        (0..steps).map(&mut draw).collect(),
        (0..steps).map(&mut draw).collect(),
    );
    let r: Vec<f64> = (0..steps).map(|t| reward(o0[t], o1[t], a0[t])).collect();
    let mut df = df!(
        "obs_0" => o0.iter().map(|&x| x as f32).collect::<Vec<_>>(),
        "obs_1" => o1.iter().map(|&x| x as f32).collect::<Vec<_>>(),
        "act_0" => a0.iter().map(|&x| x as f32).collect::<Vec<_>>(),
        "reward" => r,
        "terminated" => (0..steps).map(|t| t % 7 == 6).collect::<Vec<_>>(),
        "truncated" => vec![false; steps],
        "alive" => (0..steps).map(|t| if t % 2 == 0 { 1.0 } else { -1.0 }).collect::<Vec<f64>>(),
    )
    .unwrap();
    write_parquet(&mut df, path, &serde_json::json!({"engine": "test"})).unwrap();
}

#[test]
fn a_recording_is_cut_into_whole_rollouts_and_a_malformed_one_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("r.parquet");
    recording(&path, 9, 1, |a, _, _| a);
    let rec = read_recording(&path, 4).unwrap();
    assert_eq!(rec.rollouts.len(), 2, "9 steps give two rollouts of 4; the partial ninth step is dropped");
    let ro = &rec.rollouts[1];
    assert_eq!((ro.obs.dim(), ro.actions.dim(), ro.obs_dim, ro.act_dim), ((4, 2), (4, 1), 2, 1));
    // Steps 4..8 of the file: the episode ends after step 6.
    assert_eq!(ro.dones, [false, false, true, false]);
    assert_eq!(ro.true_rewards, ro.rewards);
    assert_eq!(ro.true_rewards[0], num_column(&read_parquet_df(&path), "reward").unwrap()[4]);
    assert_eq!(rec.alive_share, [0.5, 0.5]);
    // The alive term alternates: rollout 0 (steps 0–3, no episode end) flips at steps 1, 2, 3;
    // rollout 1 (steps 4–7) at 5 and 6 but not at 7, the first step after the episode ends at 6.
    assert_eq!(rec.alive_flips, [0.75, 0.5]);
    let r = &ro.true_rewards;
    let mean = r.iter().sum::<f64>() / 4.0;
    let sd = (r.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 4.0).sqrt();
    assert!((rec.reward_sd[1] - sd).abs() < 1e-12 && sd > 0.0, "{} vs {sd}", rec.reward_sd[1]);
    assert_eq!(rec.provenance["engine"], "test");

    let err = read_recording(&path, 10).unwrap_err().to_string();
    assert!(err.contains("r.parquet") && err.contains("9 steps") && err.contains("10"), "{err}");
    let mut bad = df!("obs_0" => [0.0f32], "act_0" => [0.0f32], "reward" => [1.0]).unwrap();
    let bad_path = dir.path().join("bad.parquet");
    write_parquet(&mut bad, &bad_path, &serde_json::Value::Null).unwrap();
    let err = read_recording(&bad_path, 1).unwrap_err().to_string();
    assert!(err.contains("bad.parquet") && err.contains("no alive column"), "{err}");
}

fn read_parquet_df(path: &Path) -> DataFrame {
    adapref::store::read_parquet(path).unwrap().0
}

#[test]
fn the_reward_model_learns_a_reward_its_input_shows_and_not_one_it_cannot_see() {
    let dir = tempfile::tempdir().unwrap();
    let (seen, hidden) = (dir.path().join("seen.parquet"), dir.path().join("hidden.parquet"));
    recording(&seen, 20 * 1024, 2, |o0, o1, a| o0 - 0.5 * o1 + 0.3 * a);
    // A reward drawn independently of the inputs: nothing to learn.
    let mut noise = Rng::new(9);
    recording(&hidden, 20 * 1024, 2, move |_, _, _| noise.uniform_in(-1.0, 1.0));
    let config = presets::paper(
        adapref::envs::EnvName::HalfCheetah,
        Method::AdaPref,
        presets::Criterion::BestReturn,
        0,
    )
    .reward_model;
    let late_accuracy = |path: &Path| {
        let rec = read_recording(path, 1024).unwrap();
        let stages = train_on(&rec.rollouts, &config, 0).unwrap();
        let f = probe_frame(&stages, &rec);
        assert_eq!(f.height(), 20);
        let acc = num_column(&f, "test_accuracy").unwrap();
        let late = &acc[late_stages(20)];
        late.iter().sum::<f64>() / late.len() as f64
    };
    let (a_seen, a_hidden) = (late_accuracy(&seen), late_accuracy(&hidden));
    assert!(a_seen > 0.9, "a linear reward of the inputs is learned: {a_seen}");
    assert!((a_hidden - 0.5).abs() < 0.05, "a reward the inputs do not show stays at chance: {a_hidden}");
    assert!(train_on(&[], &config, 0).unwrap().is_empty());
}

/// An `adapref rm-probe` frame of 10 stages × 2 seeds: accuracy `pref` and `ada` on the late
/// stages (5–9) and 0.0 on the early ones, which must not count; τ 1.5; alive share `alive`;
/// alive flips `flips` where given (a probe written before that column existed has none).
fn probe(path: &Path, pref: f64, ada: f64, alive: f64) {
    probe_with(path, pref, ada, alive, None)
}

fn probe_with(path: &Path, pref: f64, ada: f64, alive: f64, flips: Option<f64>) {
    let (mut method, mut seed, mut stage, mut acc) = (vec![], vec![], vec![], vec![]);
    for (m, level) in [("pref", pref), ("ada-pref", ada)] {
        for s in 0..2u64 {
            for k in 0..10u32 {
                method.push(m);
                seed.push(s);
                stage.push(k);
                // Seeds spread ±0.01 about the level; the early stages are far off.
                acc.push(if k >= 5 { level + if s == 0 { 0.01 } else { -0.01 } } else { 0.0 });
            }
        }
    }
    let n = acc.len();
    let mut df = df!(
        "stage" => stage, "test_accuracy" => acc, "train_loss" => vec![0.1; n], "tau_mean" => vec![1.5; n],
        "tau_at_min" => vec![0.2; n], "alive_share" => vec![alive; n], "method" => method, "seed" => seed,
    )
    .unwrap();
    if let Some(x) = flips {
        df.with_column(Column::new("alive_flips".into(), vec![x; n])).unwrap();
        df.with_column(Column::new("reward_sd".into(), vec![1.0; n])).unwrap();
    }
    write_parquet(&mut df, path, &serde_json::Value::Null).unwrap();
}

#[test]
fn the_robots_are_compared_policy_by_policy_over_the_late_stages() {
    let dir = tempfile::tempdir().unwrap();
    let task = dir.path().join("half-cheetah");
    std::fs::create_dir_all(&task).unwrap();
    // Six policies: on our robot Ada-Pref is 0.03–0.08 less accurate, Pref the same but for
    // ±0.005 that changes sign; a seventh recorded on PyBullet only is left out.
    for k in 0..6 {
        let shift = 0.03 + 0.01 * k as f64;
        let wobble = if k % 2 == 0 { 0.005 } else { -0.005 };
        probe(&task.join(format!("p{k}.on-pybullet.parquet")), 0.80, 0.85, 0.98);
        probe(&task.join(format!("p{k}.on-adapref.parquet")), 0.80 + wobble, 0.85 - shift, 0.96);
    }
    probe(&task.join("lone.on-pybullet.parquet"), 0.1, 0.1, 0.1);
    // Early gaits, compared on their own: four 150k policies on which our robot's alive term
    // flips 0.02 more often, two untrained ones with no difference.
    for k in 0..4 {
        probe_with(&task.join(format!("e{k}-150k.on-pybullet.parquet")), 0.7, 0.7, 0.5, Some(0.10));
        probe_with(&task.join(format!("e{k}-150k.on-adapref.parquet")), 0.7, 0.7, 0.5, Some(0.12));
    }
    for k in 0..2 {
        for engine in ["pybullet", "adapref"] {
            probe_with(&task.join(format!("init-s{k}.on-{engine}.parquet")), 0.6, 0.6, 0.4, Some(0.2));
        }
    }
    let probes = read_probes(dir.path()).unwrap();
    let f = same_policy_frame(&probes).unwrap();
    let (g, q) = (str_column(&f, "gait").unwrap(), str_column(&f, "quantity").unwrap());
    let at = |gait: &str, name: &str| (0..f.height()).find(|&i| g[i] == gait && q[i] == name).unwrap();
    let row = |name: &str| at("trained (best of 1M)", name);
    let (diff, p) = (num_column(&f, "diff").unwrap(), num_column(&f, "p").unwrap());
    let verdict = str_column(&f, "verdict").unwrap();
    let policies = num_column(&f, "policies").unwrap();
    assert!(
        (0..f.height()).filter(|&i| g[i] == "trained (best of 1M)").all(|i| policies[i] == 6.0),
        "the lone policy is left out"
    );
    // The trained probes have no flips column: no row for it rather than a NaN comparison.
    assert!(!(0..f.height()).any(|i| g[i] == "trained (best of 1M)" && q[i] == "alive flips per step"));
    let flips = at("early (best of 150k)", "alive flips per step");
    assert_eq!(policies[flips], 4.0);
    assert!((diff[flips] - 0.02).abs() < 1e-9, "{}", diff[flips]);
    // Four policies all one way: 2 of 16 flips reach it, which cannot decide.
    assert!((p[flips] - 2.0 / 16.0).abs() < 1e-12 && verdict[flips] == "undecided at this n");
    let untrained = at("untrained", "accuracy, Ada-Pref");
    assert_eq!((policies[untrained], diff[untrained]), (2.0, 0.0));
    let ada = row("accuracy, Ada-Pref");
    assert!((diff[ada] + 0.055).abs() < 1e-9, "late stages only: {}", diff[ada]);
    // Six policies all one way: 2 of the 2^6 sign flips reach it.
    assert!((p[ada] - 2.0 / 64.0).abs() < 1e-12, "{}", p[ada]);
    assert_eq!(verdict[ada], "differs (lower)");
    let gap = row("accuracy, Ada-Pref − Pref");
    assert_eq!(verdict[gap], "differs (lower)");
    let pref = row("accuracy, Pref");
    assert!(diff[pref].abs() < 1e-9 && p[pref] > 0.5);
    assert_eq!(verdict[pref], "undecided at this n");
    let alive = row("alive share");
    assert!((diff[alive] + 0.02).abs() < 1e-9 && verdict[alive] == "differs (lower)");
    let tau = row("mean τ, Ada-Pref");
    assert_eq!(diff[tau], 0.0);

    let levels = per_policy_frame(&probes).unwrap();
    assert_eq!(levels.height(), 13 + 8 + 4);
    let md = same_policy_doc(&f, &levels, dir.path()).unwrap().markdown();
    assert!(
        md.contains("| half-cheetah | trained (best of 1M) | accuracy, Ada-Pref | 6 | 0.850 | 0.795 |"),
        "{md}"
    );
    assert!(md.contains("| half-cheetah | lone | pybullet |"), "{md}");
    assert!(
        md.contains("| half-cheetah | e0-150k | adapref | 0.700 | 0.700 | 1.500 | 0.500 | 0.120 | 1.000 |"),
        "{md}"
    );

    std::fs::write(task.join("stray.parquet"), b"x").unwrap();
    let err = read_probes(dir.path()).unwrap_err().to_string();
    assert!(err.contains("stray.parquet") && err.contains("<policy>.on-<engine>.parquet"), "{err}");
    assert!(read_probes(&dir.path().join("none")).unwrap().is_empty());
}

#[test]
fn rm_probe_writes_both_losses_for_every_seed_and_stage_and_names_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let (rec, out) = (dir.path().join("p.on-adapref.parquet"), dir.path().join("probe.parquet"));
    recording(&rec, 3 * 512, 4, |o0, o1, _| o0 + o1);
    let run = |extra: &[&str]| {
        let mut args = vec!["rm-probe", "--recording", rec.to_str().unwrap(), "--env", "half-cheetah"];
        args.extend_from_slice(extra);
        std::process::Command::new(env!("CARGO_BIN_EXE_adapref")).args(&args).output().unwrap()
    };
    let o = run(&["--seeds", "2", "--n-steps", "512", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (df, prov) = adapref::store::read_parquet(&out).unwrap();
    assert_eq!(df.height(), 2 * 2 * 3, "two losses × two seeds × three stages");
    assert_eq!(str_column(&df, "method").unwrap()[..3], ["pref", "pref", "pref"]);
    assert_eq!(str_column(&df, "method").unwrap()[11], "ada-pref");
    assert_eq!(num_column(&df, "seed").unwrap()[3], 1.0);
    assert_eq!(prov["config"]["recording"], "p.on-adapref.parquet");
    assert_eq!(prov["config"]["recorded"]["engine"], "test");
    // The same recording and seed give the same numbers as the library's own training.
    let r = read_recording(&rec, 512).unwrap();
    let config =
        presets::paper(adapref::envs::EnvName::HalfCheetah, Method::Pref, presets::Criterion::BestReturn, 0)
            .reward_model;
    let stages = train_on(&r.rollouts, &config, 0).unwrap();
    let acc = num_column(&df, "test_accuracy").unwrap();
    assert_eq!(acc[..3], stages.iter().map(|m| m.test_accuracy).collect::<Vec<_>>()[..]);

    let o = run(&["--seeds", "0", "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--seeds 0"), "{err}");
    let o = run(&["--n-steps", "4096", "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("p.on-adapref.parquet") && err.contains("1536 steps"),
        "{err}"
    );
}
