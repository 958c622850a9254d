//! `adapref env`: the JSON report has the documented keys and sane values; a GIF can be written.

use std::process::Command;

fn adapref(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_adapref")).args(args).output().expect("the adapref binary runs")
}

#[test]
fn json_report_has_every_documented_key() {
    let o = adapref(&[
        "env", "--name", "hopper", "--steps", "500", "--seed", "3", "--policy", "zero", "--format", "json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for key in [
        "obs_dim",
        "act_dim",
        "steps",
        "episodes",
        "episode_returns",
        "episode_lengths",
        "terminated",
        "truncated",
        "reward_terms",
        "steps_per_sec",
        "episode_dx",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {v}");
    }
    assert_eq!(
        (v["obs_dim"].as_u64(), v["act_dim"].as_u64(), v["steps"].as_u64()),
        (Some(15), Some(3), Some(500))
    );
    assert!(v["terminated"].as_u64().unwrap() >= 1, "a zero-torque hopper falls");
    assert_eq!(v["reward_terms"]["electricity"].as_f64(), Some(0.0));
    assert_eq!(v["episode_returns"].as_array().unwrap().len() as u64, v["episodes"].as_u64().unwrap());
}

#[test]
fn gif_flag_writes_an_animation() {
    let dir = tempfile::tempdir().unwrap();
    let gif = dir.path().join("cheetah.gif");
    let o = adapref(&["env", "--name", "half-cheetah", "--steps", "50", "--gif", gif.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(&std::fs::read(&gif).unwrap()[..6], b"GIF89a");
}

#[test]
fn unknown_env_name_is_rejected_with_the_choices() {
    let o = adapref(&["env", "--name", "walker"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("walker") && err.contains("half-cheetah"), "{err}");
}

#[test]
fn actions_file_is_replayed_row_by_row_across_resets() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("acts.csv");
    let rows: String =
        (0..300).map(|i| format!("{},0,{}\n", (i % 7) as f64 / 7.0, -((i % 3) as f64) / 3.0)).collect();
    std::fs::write(&file, rows).unwrap();
    let run = |extra: &[&str]| {
        let mut args =
            vec!["env", "--name", "hopper", "--actions", file.to_str().unwrap(), "--format", "json"];
        args.extend(extra);
        let o = adapref(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let v = run(&[]);
    assert_eq!(v["steps"].as_u64(), Some(300), "every row is one step");
    assert!(v["episodes"].as_u64().unwrap() >= 2, "the hopper falls and the file continues: {v}");
    assert_eq!(v["episode_dx"].as_array().unwrap().len() as u64, v["episodes"].as_u64().unwrap());
    assert_eq!(run(&[])["episode_returns"], v["episode_returns"], "replays are deterministic");
    assert_eq!(run(&["--steps", "50"])["steps"].as_u64(), Some(50));
    let o = adapref(&["env", "--name", "hopper", "--actions", file.to_str().unwrap(), "--steps", "301"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("301"));
    std::fs::write(&file, "0,0\n").unwrap();
    let o = adapref(&["env", "--name", "hopper", "--actions", file.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("row 1") && err.contains("expects 3"), "{err}");
}

#[test]
fn env_server_answers_reset_and_step_lines_like_the_library() {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_adapref"))
        .args(["env-server", "--name", "hopper"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(b"reset 4\nstep 0.5 -0.25 1\nterms\nstep 0 0 0\n\n").unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<Vec<f64>> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(|w| w.parse().unwrap()).collect())
        .collect();
    use adapref::envs::{Env, EnvName, make};
    let mut env = make(EnvName::Hopper);
    assert_eq!(lines[0], env.reset(Some(4)), "reset: the observation, bit for bit");
    let s = env.step(&[0.5, -0.25, 1.0]).unwrap();
    assert_eq!(lines[1][0], s.reward);
    assert_eq!((lines[1][1], lines[1][2]), (0.0, 0.0));
    assert_eq!(&lines[1][3..], s.obs.as_slice());
    let t = s.terms;
    assert_eq!(lines[2], [t.alive, t.progress, t.electricity, t.joints_at_limit], "terms: the last step's");
    assert!(t.alive != 0.0 && t.electricity != 0.0, "the terms are the step's, not the defaults: {t:?}");
    assert_eq!(lines.len(), 4);
    let o = Command::new(env!("CARGO_BIN_EXE_adapref"))
        .args(["env-server", "--name", "hopper"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .and_then(|mut c| {
            c.stdin.take().unwrap().write_all(b"reset\nstep 1 x 0\n")?;
            c.wait_with_output()
        })
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("\"x\" is not a number"), "{err}");
}
