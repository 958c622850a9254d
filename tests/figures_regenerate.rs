//! `adapref figures` writes every figure's frame (with its config) and PNG+SVG files.

use adapref::figures::{LossShapeConfig, Outputs, figure1, loss_shape_frame};
use adapref::store::{f64_column, read_parquet};

#[test]
fn figure1_frame_matches_the_losses_and_carries_its_config() {
    let dir = tempfile::tempdir().unwrap();
    let out = Outputs { data_dir: dir.path().join("data"), figure_dir: dir.path().join("figures") };
    let config = LossShapeConfig { points: 41, ..LossShapeConfig::default() };
    let report = figure1(&out, &config).unwrap();
    for f in &report.files {
        assert!(std::fs::metadata(f).unwrap().len() > 1000, "{} is written", f.display());
    }
    let (df, prov) = read_parquet(&report.files[0]).unwrap();
    assert_eq!(df.height(), 82);
    let back: LossShapeConfig = serde_json::from_value(prov["config"].clone()).unwrap();
    assert_eq!(back, config);
    assert!(df.equals(&loss_shape_frame(&config).unwrap()));
    // The adaptive gradient stays non-trivial at large d, cross-entropy's vanishes (Section 3.3).
    let grad = f64_column(&df, "grad").unwrap();
    assert!(grad[40].abs() < 1e-6 && grad[81].abs() > 0.04, "{} {}", grad[40], grad[81]);
    let svg = std::fs::read_to_string(&report.files[2]).unwrap();
    assert!(svg.contains("cross-entropy"), "text is in the SVG");
}

/// The PPO curves figure is built from real (tiny) run directories and rebuilt from its frame.
#[test]
fn ppo_curves_come_from_run_directories_and_redraw_from_their_frame() {
    use adapref::envs::EnvName;
    use adapref::figures::ppo_curves;
    use adapref::ppo::{PpoConfig, TrueReward, train, write_run};
    let dir = tempfile::tempdir().unwrap();
    let runs = dir.path().join("runs");
    for seed in [0, 1] {
        let config = PpoConfig {
            env: EnvName::Hopper,
            total_timesteps: 512,
            n_steps: 256,
            n_epochs: 1,
            eval_every: 256,
            eval_episodes: 1,
            seed,
            ..PpoConfig::default()
        };
        let r = train(&config, &mut TrueReward, |_, _| {});
        write_run(&runs.join(format!("hopper-s{seed}")), &config, &r).unwrap();
    }
    let out = Outputs { data_dir: dir.path().join("data"), figure_dir: dir.path().join("figures") };
    let report = ppo_curves(&out, Some(&runs)).unwrap().unwrap();
    let (df, _) = read_parquet(&report.files[0]).unwrap();
    assert_eq!(df.height(), 4, "2 seeds × 2 evaluations");
    assert!(std::fs::metadata(&report.files[1]).unwrap().len() > 1000);
    std::fs::remove_file(&report.files[1]).unwrap();
    let again = ppo_curves(&out, None).unwrap().unwrap();
    assert!(again.files[1].exists(), "redrawn from the saved frame");
}
