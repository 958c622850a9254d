//! `adapref figures` writes every figure's frame (with its config) and PNG+SVG files, draws
//! nothing it has no data for, and rewrites nothing whose numbers did not change.

use adapref::figures::{LossShapeConfig, Outcome, Outputs, figure1, loss_shape_frame, regenerate};
use adapref::store::{f64_column, read_parquet, str_column};

/// The adaptive loss of eq. (4) written out here, independently of the crate:
/// `ℓ(d, τ) = -τ log σ(d/τ) + (ρ0 - ln 2) τ`.
fn adaptive_loss(d: f64, tau: f64, rho0: f64) -> f64 {
    tau * (-d / tau).exp().ln_1p() + (rho0 - std::f64::consts::LN_2) * tau
}

/// What `cargo run --release` does on a fresh data folder: Figure 1 comes from the equations
/// alone and holds their values; every other figure and table is reported missing and has no
/// file; a second run rewrites no frame.
#[test]
fn regenerate_draws_figure1_from_the_equations_and_nothing_without_data() {
    let dir = tempfile::tempdir().unwrap();
    let out = Outputs { data_dir: dir.path().join("data"), figure_dir: dir.path().join("figures") };
    let outcomes = regenerate(&out).unwrap();
    let wrote: Vec<_> = outcomes
        .iter()
        .filter_map(|o| match o {
            Outcome::Wrote(r) => Some(r),
            Outcome::Missing { .. } => None,
        })
        .collect();
    assert_eq!(
        wrote.len(),
        1,
        "only Figure 1 needs no runs: {:?}",
        wrote.iter().map(|r| r.name).collect::<Vec<_>>()
    );
    let missing = outcomes.len() - 1;
    assert!(missing >= 10, "Figures 2–8 and the tables are reported missing ({missing})");
    let mut figures: Vec<String> = std::fs::read_dir(&out.figure_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    figures.sort();
    assert_eq!(figures.len(), 2, "Figure 1's PNG and SVG only: {figures:?}");
    assert!(figures.iter().all(|f| f.starts_with("fig1")), "{figures:?}");

    let frame = &wrote[0].files[0];
    let (df, prov) = read_parquet(frame).unwrap();
    let config: LossShapeConfig = serde_json::from_value(prov["config"].clone()).unwrap();
    let (rho0, tau0, tau_max) = (config.adaptive.rho0, config.adaptive.tau0, config.adaptive.tau_max);
    let method = str_column(&df, "method").unwrap();
    let [d, tau, loss, grad] = ["reward_diff", "tau", "loss", "grad"].map(|c| f64_column(&df, c).unwrap());
    let mut checked = 0;
    for i in 0..df.height() {
        if method[i] == "cross-entropy" {
            assert!((loss[i] - (-d[i]).exp().ln_1p()).abs() < 1e-12, "BT loss at d = {}", d[i]);
            assert!((grad[i] + 1.0 / (1.0 + d[i].exp())).abs() < 1e-12, "BT gradient at d = {}", d[i]);
        } else {
            assert!(tau[i] >= tau0 && tau[i] <= tau_max, "τ in [τ0, τmax] at d = {}", d[i]);
            let at = adaptive_loss(d[i], tau[i], rho0);
            assert!((loss[i] - at).abs() < 1e-9, "ℓ(d, τ*) at d = {}: {} vs {at}", d[i], loss[i]);
            // τ* minimises ℓ(d, ·) over [τ0, τmax] (eq. 4): no grid point does better.
            for k in 0..=200 {
                let t = tau0 + (tau_max - tau0) * k as f64 / 200.0;
                assert!(
                    adaptive_loss(d[i], t, rho0) >= at - 1e-9,
                    "τ = {t} beats τ* = {} at d = {}",
                    tau[i],
                    d[i]
                );
            }
            // The gradient with τ held fixed: -σ(-d/τ).
            assert!((grad[i] + 1.0 / (1.0 + (d[i] / tau[i]).exp())).abs() < 1e-9, "gradient at d = {}", d[i]);
            checked += 1;
        }
    }
    assert_eq!(checked, config.points);

    let bytes = std::fs::read(frame).unwrap();
    let modified = std::fs::metadata(frame).unwrap().modified().unwrap();
    regenerate(&out).unwrap();
    assert_eq!(std::fs::read(frame).unwrap(), bytes);
    assert_eq!(
        std::fs::metadata(frame).unwrap().modified().unwrap(),
        modified,
        "an unchanged frame is not rewritten"
    );
}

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
    // The per-run summary: one row per finished run, its last evaluation as `final_eval`.
    let summary = adapref::analysis::summary::ppo_run_summary(&runs).unwrap();
    assert_eq!(str_column(&summary, "run").unwrap(), ["hopper-s0", "hopper-s1"]);
    let (evals, _) = read_parquet(&runs.join("hopper-s1/evals.parquet")).unwrap();
    let last = *f64_column(&evals, "eval/mean_return").unwrap().last().unwrap();
    assert_eq!(f64_column(&summary, "final_eval").unwrap()[1], last);
    std::fs::remove_file(runs.join("hopper-s1/done.json")).unwrap();
    assert_eq!(
        adapref::analysis::summary::ppo_run_summary(&runs).unwrap().height(),
        1,
        "unfinished runs are left out"
    );
    std::fs::write(runs.join("hopper-s1/done.json"), "{}").unwrap();
    let out = Outputs { data_dir: dir.path().join("data"), figure_dir: dir.path().join("figures") };
    let report = ppo_curves(&out, Some(&runs)).unwrap().unwrap();
    let (df, _) = read_parquet(&report.files[0]).unwrap();
    assert_eq!(df.height(), 4, "2 seeds × 2 evaluations");
    assert!(std::fs::metadata(&report.files[1]).unwrap().len() > 1000);
    std::fs::remove_file(&report.files[1]).unwrap();
    let again = ppo_curves(&out, None).unwrap().unwrap();
    assert!(again.files[1].exists(), "redrawn from the saved frame");
}
