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
