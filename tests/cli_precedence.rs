//! What a training command runs is the config file or the preset (never both), with every flag
//! given on top (flag > config > preset > default, as each command's `--help` says); no flag
//! means two things (the old spellings that did are refused, naming the new ones); and a
//! resume never silently continues another run.

use std::process::Command;

use adapref::ppo::PpoConfig;
use adapref::rlhf::RlhfConfig;

fn adapref(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_adapref")).args(args).output().expect("the adapref binary runs")
}

/// The config a `--print-config` command line prints.
fn printed_as<T: serde::de::DeserializeOwned>(args: &[&str]) -> T {
    let o = adapref(args);
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    toml::from_str(&String::from_utf8(o.stdout).unwrap()).unwrap()
}

fn printed(args: &[&str]) -> RlhfConfig {
    printed_as(args)
}

#[test]
fn flags_override_the_config_file_which_overrides_the_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let mut file = RlhfConfig::default();
    file.ppo.seed = 3;
    file.ppo.total_timesteps = 40_960;
    file.reward_model.epochs = 4;
    file.reward_model.lr = 0.02;
    let path = dir.path().join("c.toml");
    std::fs::write(&path, toml::to_string(&file).unwrap()).unwrap();
    let p = path.to_str().unwrap();
    // The file alone: exactly the file.
    assert_eq!(printed(&["rlhf", "--config", p, "--print-config"]), file);
    // Flags win over the file; what no flag names stays the file's.
    let c =
        printed(&["rlhf", "--config", p, "--seed", "7", "--rm-lr", "0.5", "--env", "ant", "--print-config"]);
    assert_eq!((c.ppo.seed, c.reward_model.lr, c.ppo.env.as_str()), (7, 0.5, "ant"));
    assert_eq!((c.ppo.total_timesteps, c.reward_model.epochs), (40_960, 4));
}

#[test]
fn flags_override_the_preset_which_overrides_the_defaults() {
    let preset =
        printed(&["rlhf", "--preset", "quick", "--env", "ant", "--method", "ada-pref", "--print-config"]);
    assert_eq!(preset.ppo.total_timesteps, 20_480, "the quick preset's budget");
    assert_ne!(preset, RlhfConfig::default());
    let c = printed(&[
        "rlhf",
        "--preset",
        "quick",
        "--env",
        "ant",
        "--method",
        "ada-pref",
        "--rho0",
        "0.3",
        "--steps",
        "4096",
        "--print-config",
    ]);
    assert_eq!((c.reward_model.adaptive.rho0, c.ppo.total_timesteps), (0.3, 4096));
    let mut back = c.clone();
    back.reward_model.adaptive.rho0 = preset.reward_model.adaptive.rho0;
    back.ppo.total_timesteps = preset.ppo.total_timesteps;
    assert_eq!(back, preset, "nothing but the two flagged values changed");
    // A config file and a preset together are refused rather than merged in some order.
    let both = adapref(&["rlhf", "--preset", "quick", "--config", "x.toml", "--print-config"]);
    assert!(!both.status.success());
    assert!(String::from_utf8_lossy(&both.stderr).contains("cannot be used with"));
}

#[test]
fn resume_without_a_checkpoint_or_from_another_run_is_an_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let out_s = out.to_str().unwrap();
    let missing = adapref(&["ppo", "--env", "hopper", "--steps", "2048", "--out", out_s, "--resume"]);
    assert!(!missing.status.success());
    let err = String::from_utf8_lossy(&missing.stderr);
    assert!(err.contains("checkpoint.json"), "{err}");
    // A checkpoint written by a 2048-step run of seed 0, resumed with seed 1: refused.
    let first = adapref(&[
        "ppo",
        "--env",
        "hopper",
        "--steps",
        "2048",
        "--eval-every",
        "0",
        "--checkpoint-every",
        "1",
        "--out",
        out_s,
    ]);
    assert!(first.status.success(), "{}", String::from_utf8_lossy(&first.stderr));
    assert!(out.join("checkpoint.json").exists() && out.join("done.json").exists());
    let other = adapref(&[
        "ppo",
        "--env",
        "hopper",
        "--steps",
        "4096",
        "--eval-every",
        "0",
        "--seed",
        "1",
        "--out",
        out_s,
        "--resume",
    ]);
    assert!(!other.status.success());
    let err = String::from_utf8_lossy(&other.stderr);
    assert!(err.contains("checkpoint.json") && err.contains("other PPO settings"), "{err}");
    // The same settings with a larger budget continue.
    let more = adapref(&[
        "ppo",
        "--env",
        "hopper",
        "--steps",
        "4096",
        "--eval-every",
        "0",
        "--out",
        out_s,
        "--resume",
    ]);
    assert!(more.status.success(), "{}", String::from_utf8_lossy(&more.stderr));
    assert!(String::from_utf8_lossy(&more.stderr).contains("resuming at 2048 timesteps"));
}

fn printed_ppo(args: &[&str]) -> PpoConfig {
    printed_as(args)
}

#[test]
fn ppo_takes_a_config_file_prints_it_back_and_lets_every_flag_override_it() {
    // Alone, the defaults: PpoConfig's, written once there.
    assert_eq!(printed_ppo(&["ppo", "--print-config"]), PpoConfig::default());
    let dir = tempfile::tempdir().unwrap();
    let file = PpoConfig { seed: 3, learning_rate: 1e-4, n_epochs: 4, ..PpoConfig::default() };
    let path = dir.path().join("ppo.toml");
    std::fs::write(&path, toml::to_string(&file).unwrap()).unwrap();
    let p = path.to_str().unwrap();
    assert_eq!(printed_ppo(&["ppo", "--config", p, "--print-config"]), file, "round trip");
    let c = printed_ppo(&[
        "ppo",
        "--config",
        p,
        "--learning-rate",
        "0.001",
        "--minibatch-size",
        "128",
        "--n-steps",
        "1024",
        "--gamma",
        "0.98",
        "--clip-range",
        "0.1",
        "--env",
        "ant",
        "--print-config",
    ]);
    assert_eq!(
        (c.learning_rate, c.batch_size, c.n_steps, c.gamma, c.clip_range),
        (1e-3, 128, 1024, 0.98, 0.1)
    );
    assert_eq!(
        (c.seed, c.n_epochs, c.env.as_str()),
        (3, 4, "ant"),
        "the file's values stand where no flag is given"
    );
}

#[test]
fn rlhf_names_the_reward_model_and_ppo_learning_rates_apart() {
    let c = printed(&[
        "rlhf",
        "--rm-lr",
        "0.02",
        "--learning-rate",
        "0.0001",
        "--rm-epochs",
        "3",
        "--n-epochs",
        "7",
        "--print-config",
    ]);
    assert_eq!((c.reward_model.lr, c.ppo.learning_rate), (0.02, 1e-4));
    assert_eq!((c.reward_model.epochs, c.ppo.n_epochs), (3, 7));
    let c = printed(&[
        "rlhf",
        "--rm-batch-size",
        "4",
        "--minibatch-size",
        "32",
        "--teacher-rationality",
        "2",
        "--print-config",
    ]);
    assert_eq!(
        (c.reward_model.batch_size, c.ppo.batch_size, c.reward_model.teacher.beta),
        (4, 32, Some(2.0))
    );
}

#[test]
fn an_old_spelling_that_meant_something_else_is_refused_with_its_new_name() {
    for (args, new) in [
        (vec!["rlhf", "--lr", "0.01", "--print-config"], "--rm-lr"),
        (vec!["rlhf", "--epochs", "3", "--print-config"], "--rm-epochs"),
        (vec!["rlhf", "--batch-size", "4", "--print-config"], "--rm-batch-size"),
        (vec!["rlhf", "--teacher-beta", "1", "--print-config"], "--teacher-rationality"),
        (vec!["sweep", "--env", "hopper", "--epochs", "1", "--out", "x", "--plan"], "--rm-epochs"),
        (vec!["sweep", "--env", "hopper", "--lrs", "1e-3", "--out", "x", "--plan"], "--rm-lrs"),
        (vec!["synthetic-prefs", "--beta", "2", "--out", "x.jsonl"], "--rationality"),
    ] {
        let o = adapref(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains("was renamed") && err.contains(new), "{args:?}: {err}");
    }
}

#[test]
fn every_training_command_says_in_its_help_which_setting_wins() {
    for command in ["ppo", "rlhf", "dpo", "sweep", "dpo-study"] {
        let o = adapref(&[command, "--help"]);
        let help = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success() && help.contains("flag > config > preset > default"), "{command}: {help}");
        assert!(help.contains("--config") && help.contains("--print-config"), "{command}: {help}");
    }
}

#[test]
fn sweep_prints_the_papers_grid_reads_it_back_and_lets_flags_override_it() {
    use adapref::envs::EnvName;
    use adapref::experiments::sweep::SweepGrid;
    let paper: SweepGrid = printed_as(&["sweep", "--env", "hopper", "--print-config"]);
    assert_eq!(paper, SweepGrid::paper(EnvName::Hopper));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("grid.toml");
    let file = SweepGrid { seeds: vec![4, 5], ..SweepGrid::paper(EnvName::Ant) };
    std::fs::write(&path, toml::to_string(&file).unwrap()).unwrap();
    let p = path.to_str().unwrap();
    assert_eq!(printed_as::<SweepGrid>(&["sweep", "--config", p, "--print-config"]), file, "round trip");
    let g: SweepGrid =
        printed_as(&["sweep", "--config", p, "--rm-lrs", "1e-2,1e-3", "--steps", "4096", "--print-config"]);
    assert_eq!((g.lrs, g.base.ppo.total_timesteps, g.seeds), (vec![1e-2, 1e-3], 4096, vec![4, 5]));
}

#[test]
fn the_language_study_prints_its_settings_and_reads_them_back() {
    use adapref::experiments::{Scale, StudyConfig};
    assert_eq!(printed_as::<StudyConfig>(&["dpo-study", "--print-config"]), StudyConfig::default());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("study.toml");
    std::fs::write(&path, "scale = \"quick\"\n").unwrap();
    let p = path.to_str().unwrap();
    assert_eq!(
        printed_as::<StudyConfig>(&["dpo-study", "--config", p, "--print-config"]).scale,
        Scale::Quick
    );
    let c: StudyConfig = printed_as(&["dpo-study", "--config", p, "--scale", "reduced", "--print-config"]);
    assert_eq!(c.scale, Scale::Reduced, "the flag overrides the file");
}
