//! The robotic-control figures: every plot draws a hand-made frame with the texts, legend and
//! colours it should (read back from its SVG and its bitmap),
//! the curve statistics are the documented ones, and the main command reports missing data
//! (failing only when asked to be strict).

use adapref::analysis::{CurveSummary, ema, pair_bins, summarise_curves};
use adapref::figures::tables::runs::runs_table;
use adapref::figures::{
    ADAPTIVE, BASELINE, LearningCurvesPlot, SensitivityPlot, TauAnalysisPlot, render_png_svg,
};
use adapref::stats::mean_se;
use polars::prelude::*;

mod common;
use common::{drawn, stack};

/// Tag columns as the frames carry them.
fn tagged(set: &str, env: &str, method: &str, seed: u64, rho0: f64, rows: usize) -> Vec<Column> {
    vec![
        Column::new("set".into(), vec![set; rows]),
        Column::new("env".into(), vec![env; rows]),
        Column::new("method".into(), vec![method; rows]),
        Column::new("seed".into(), vec![seed; rows]),
        Column::new("segment_len".into(), vec![1u32; rows]),
        Column::new("rho0".into(), vec![rho0; rows]),
        Column::new("tau0".into(), vec![0.1; rows]),
        Column::new("tau_max".into(), vec![1.0; rows]),
        Column::new("budget".into(), vec![40_000u64; rows]),
        Column::new("loop".into(), vec!["port"; rows]),
    ]
}

/// Curves: returns `base + seed + t/1000` at t = 10k … 40k.
fn curves() -> DataFrame {
    let mut frames = vec![];
    for (method, base, rho0) in [("pref", 0.0, 0.1), ("ada-pref", 100.0, 0.1), ("ada-pref", 50.0, 0.5)] {
        for seed in 0..3u64 {
            let set = if rho0 == 0.5 { "rho0" } else { "seg1" };
            let t: Vec<f64> = (1..=4).map(|k| 10_000.0 * k as f64).collect();
            let r: Vec<f64> = t.iter().map(|t| base + seed as f64 + t / 1000.0).collect();
            let mut cols = tagged(set, "ant", method, seed, rho0, 4);
            cols.push(Column::new("timesteps".into(), t));
            cols.push(Column::new("mean_return".into(), r));
            frames.push(DataFrame::new_infer_height(cols).unwrap());
        }
    }
    stack(frames)
}

fn stages() -> DataFrame {
    let mut frames = vec![];
    for method in ["pref", "ada-pref"] {
        let mut cols = tagged("seg1", "ant", method, 0, 0.1, 2);
        cols.push(Column::new("timesteps".into(), vec![20_000.0, 40_000.0]));
        cols.push(Column::new("test_accuracy".into(), vec![0.8, 0.9]));
        cols.push(Column::new("test_ece".into(), vec![0.05, 0.04]));
        cols.push(Column::new("tau_mean".into(), vec![0.5, 0.7]));
        cols.push(Column::new("tau_at_min".into(), vec![0.1, 0.0]));
        cols.push(Column::new("tau_at_max".into(), vec![0.2, 0.4]));
        frames.push(DataFrame::new_infer_height(cols).unwrap());
    }
    stack(frames)
}

/// Pairs whose τ grows with the true difference.
fn pairs() -> DataFrame {
    let mut frames = vec![];
    for method in ["pref", "ada-pref"] {
        let n = 50;
        let d: Vec<f64> = (0..n).map(|i| i as f64 / 10.0).collect();
        let mut cols = tagged("seg1", "ant", method, 0, 0.1, n);
        cols.push(Column::new("stage".into(), vec![3.0; n]));
        cols.push(Column::new("true_diff".into(), d.clone()));
        cols.push(Column::new("learned_diff".into(), d.iter().map(|x| 2.0 * x).collect::<Vec<_>>()));
        let tau: Vec<f64> =
            d.iter().map(|x| if method == "pref" { 1.0 } else { 0.1 + 0.9 * x / 5.0 }).collect();
        cols.push(Column::new("tau".into(), tau));
        frames.push(DataFrame::new_infer_height(cols).unwrap());
    }
    stack(frames)
}

#[test]
fn the_learning_curves_show_each_method_in_its_colour_with_its_seeds_in_the_legend() {
    let c = curves();
    let plot = LearningCurvesPlot {
        curves: &c,
        set: "seg1",
        methods: &["pref", "ada-pref"],
        envs: &[],
        title: "curves",
    };
    let d = drawn(&plot, (500, 700));
    // The legend counts each method's seeds; the panel is the task's; both charts are labelled.
    for text in [
        "curves",
        "Pref (3 seeds)",
        "Ada-Pref (3 seeds)",
        "ant",
        "timesteps",
        "return",
        "percentile of seeds (%)",
    ] {
        assert!(d.has_text(text), "no {text:?} in {:?}", d.texts);
    }
    // Per method: its mean curve and band edges above, its best and final percentile lines below.
    for colour in [BASELINE, ADAPTIVE] {
        assert!(d.lines_in(colour) >= 3, "{:?}", d.lines);
        assert!(d.pixels_of(colour) > 200, "the bitmap shows {colour:?}");
    }
    assert!(d.ink() > 0.02 && d.ink() < 0.6, "drawn, not blank and not filled: {}", d.ink());
}

#[test]
fn the_tau_analysis_shows_the_histogram_and_both_strength_panels() {
    let p = pairs();
    let plot = TauAnalysisPlot {
        pairs: &p,
        set: "seg1",
        env: "ant",
        adaptive: "ada-pref",
        baseline: "pref",
        title: "tau",
    };
    let d = drawn(&plot, (1200, 440));
    for text in [
        "preference strength vs τ",
        "preference strength vs learned gap",
        "mean τ",
        "Pref",
        "Ada-Pref",
        "τ0",
        "τmax",
    ] {
        assert!(d.has_text(text), "no {text:?} in {:?}", d.texts);
    }
    // The footer counts the pairs the histogram is drawn from.
    assert!(d.has_text("50 test pairs"), "{:?}", d.texts);
    // The learned-gap panel draws both methods; the τ panel only the adaptive one.
    assert!(d.lines_in(BASELINE) >= 1 && d.lines_in(ADAPTIVE) >= 2, "{:?}", d.lines);
    assert!(d.pixels_of(ADAPTIVE) > 200 && d.pixels_of(BASELINE) > 50);
}

#[test]
fn the_sensitivity_plot_puts_ada_pref_at_each_rho0_beside_pref() {
    let c = curves();
    let plot = SensitivityPlot { curves: &c, sets: &["seg1", "rho0"], env: "ant", title: "rho" };
    let d = drawn(&plot, (640, 460));
    for text in ["ρ0", "final return", "Ada-Pref", "Pref (no ρ0)", "ant"] {
        assert!(d.has_text(text), "no {text:?} in {:?}", d.texts);
    }
    assert!(d.pixels_of(ADAPTIVE) > 50 && d.pixels_of(BASELINE) > 50, "both methods drawn");
}

#[test]
fn ema_and_standard_error_are_the_documented_formulas() {
    assert_eq!(ema(&[0.0, 10.0, 10.0], 0.1), vec![0.0, 1.0, 1.9]);
    let (m, se) = mean_se(&[1.0, 2.0, 3.0]);
    assert!((m - 2.0).abs() < 1e-12 && (se - (1.0f64 / 3.0).sqrt()).abs() < 1e-12);
    assert_eq!(mean_se(&[5.0]), (5.0, 0.0));
}

#[test]
fn curve_summary_averages_smoothed_seeds_and_sorts_final_returns() {
    let s: CurveSummary = summarise_curves(&curves(), "seg1", "ant", "pref").unwrap().unwrap();
    assert_eq!(s.points.len(), 4);
    // Seeds differ by a constant 0, 1, 2, so the smoothed mean is seed 1's smoothed curve and
    // the band (the paper's: population std over seeds) is √(2/3).
    let seed1: Vec<f64> = ema(&[11.0, 21.0, 31.0, 41.0], 0.1);
    for (p, want) in s.points.iter().zip(&seed1) {
        assert!((p.1 - want).abs() < 1e-9 && (p.2 - (2.0f64 / 3.0).sqrt()).abs() < 1e-9, "{p:?}");
    }
    // Final return: mean of the last 5 (here all 4) evaluations: 25, 26, 27.
    assert_eq!(s.finals, vec![25.0, 26.0, 27.0]);
    // The paper's: each seed's best evaluation, and the maximum of the raw seed-mean curve.
    assert_eq!(s.bests, vec![40.0, 41.0, 42.0]);
    let p = s.paper.unwrap();
    assert!(
        (p.best - 41.0).abs() < 1e-12 && p.at == 40_000.0 && (p.std - (2.0f64 / 3.0).sqrt()).abs() < 1e-12
    );
    assert!(summarise_curves(&curves(), "seg25", "ant", "pref").unwrap().is_none());
}

#[test]
fn strength_bins_of_pairs_show_tau_rising_with_strength() {
    let b = pair_bins(&pairs(), "seg1", "ant", "ada-pref", 5).unwrap();
    assert_eq!(b.len(), 5);
    assert!(b.windows(2).all(|w| w[1].0 > w[0].0 && w[1].1 > w[0].1), "{b:?}");
}

#[test]
fn runs_table_reports_each_method_with_its_seeds_and_accuracy() {
    let md = runs_table(&curves(), &stages(), "seg1").unwrap();
    // Paper: max of the seed-mean curve (41) ± population std (0.8); final: 25, 26, 27 → 26.
    assert!(md.contains("| ant | Pref | port | – | 3 | 41 ± 1 | 26 ["), "{md}");
    assert!(md.contains("] | 26 | – | – | 85.00% |"), "{md}");
    // Ada-Pref ends above every Pref seed: P = 1 with a degenerate interval, Welch p tiny.
    assert!(md.contains("| ant | Ada-Pref | port | 0.1 | 3 | 141 ± 1 | 126 ["), "{md}");
    assert!(md.contains("] | 126 | 1.00 [1.00, 1.00] | <0.001 | 85.00% | 0.700 | 40.0% |"), "{md}");
}

#[test]
fn main_command_reports_missing_data_and_fails_only_when_strict() {
    use adapref::cli::{FiguresArgs, run_figures};
    let dir = tempfile::tempdir().unwrap();
    let args = FiguresArgs {
        data_dir: Some(dir.path().join("data")),
        figure_dir: Some(dir.path().join("figures")),
        ..FiguresArgs::default()
    };
    run_figures(&args).unwrap();
    assert!(dir.path().join("figures/fig1_loss_shape.png").exists(), "what has data is drawn");
    assert!(!dir.path().join("figures/fig2_learning_curves_seg1.png").exists(), "nothing drawn without data");
    let e = run_figures(&FiguresArgs { strict: true, ..args }).unwrap_err();
    assert!(e.to_string().contains("missing"), "{e}");
}

#[test]
fn trajectory_gif_draws_a_saved_policy_and_rejects_a_mismatched_one() {
    use adapref::envs::{EnvName, Sim};
    use adapref::ppo::ActorCritic;
    let dir = tempfile::tempdir().unwrap();
    let policy = dir.path().join("hopper.json");
    let p = ActorCritic::new(15, 3, 64, &mut adapref::rng::Rng::new(0));
    std::fs::write(&policy, serde_json::to_string(&p).unwrap()).unwrap();
    let gif = dir.path().join("hopper.gif");
    let frames = adapref::figures::trajectory_gif(EnvName::Hopper, Sim::default(), &policy, &gif).unwrap();
    assert!(frames >= 2);
    assert_eq!(&std::fs::read(&gif).unwrap()[..6], b"GIF89a");
    let e = adapref::figures::trajectory_gif(EnvName::Ant, Sim::default(), &policy, &gif)
        .unwrap_err()
        .to_string();
    assert!(e.contains("3 actions") && e.contains("ant"), "{e}");
}

#[test]
fn figure_plans_name_each_run_once_with_valid_configs() {
    use adapref::experiments::{Scale, figure_runs};
    for scale in [Scale::Quick, Scale::Reduced, Scale::Paper] {
        let runs = figure_runs(scale);
        let mut names: Vec<String> = runs.iter().map(|r| format!("{}/{}", r.set, r.name)).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), runs.len(), "{scale:?}: unique run directories");
        for r in &runs {
            let rm = r.config.reward_model.clone();
            adapref::rlhf::RewardModel::new(rm, 3, 1, &mut adapref::rng::Rng::new(0)).unwrap();
        }
    }
    let reduced = figure_runs(Scale::Reduced);
    let cheetah = reduced.iter().find(|r| r.name == "half-cheetah-ada-pref-s0").unwrap();
    let preset = adapref::rlhf::presets::paper(
        adapref::envs::EnvName::HalfCheetah,
        adapref::rlhf::Method::AdaPref,
        adapref::rlhf::presets::Criterion::BestReturn,
        0,
    );
    assert_eq!(cheetah.config.reward_model, preset.reward_model, "the paper's Table 5 settings");
    assert_eq!(cheetah.config.ppo.total_timesteps, 1_000_000);
    let sets = |runs: &[adapref::experiments::PlannedRun]| {
        let mut s: Vec<&str> = runs.iter().map(|r| r.set.as_str()).collect();
        s.dedup();
        s
    };
    assert_eq!(sets(&reduced), ["seg1", "rho0", "seg25"], "the paper-scale sets stay out of reduced");
}

/// Issue 17's paper-scale plan: the paper's tables first (Table 1's settings, then Table 2's),
/// then the side studies, each set with its own settings, and the two HalfCheetah diagnostics
/// last.
#[test]
fn the_paper_plan_runs_the_tables_first_with_their_own_settings() {
    use adapref::envs::EnvName;
    use adapref::experiments::{ExperimentSet as S, Scale, figure_runs};
    use adapref::rlhf::presets::{Criterion, paper};
    use adapref::rlhf::{Method, RewardTransform, SegmentCut};
    let runs = figure_runs(Scale::Paper);
    let count = |set: S| runs.iter().filter(|r| r.set == set).count();
    assert_eq!(
        [
            S::Seg1,
            S::Seg1Accuracy,
            S::Rho0,
            S::Seg25,
            S::Seg25Accuracy,
            S::Seg25Episode,
            S::Remedy,
            S::Noisy,
            S::NoisyRho0,
            S::Matched,
            S::Standardize
        ]
        .map(count),
        [70, 60, 10, 30, 30, 30, 10, 10, 10, 10, 10]
    );
    // The order, by name: consecutive runs of one set (the quadratic rows of seg1 apart) as
    // blocks. Tables 1 and 2 first, then the quadratic row and ρ0; the HalfCheetah diagnostics
    // (standardised r̂, then the matched optimiser); Tables 3 and 4 (segments across episodes)
    // before the other reading (inside episodes); the noisy teacher at ρ0 0.1, which came after
    // the study's first 270 runs, last.
    let mut blocks: Vec<(String, usize)> = vec![];
    for r in &runs {
        let quad = r.config.reward_model.method == Method::AdaPrefQuad;
        let name = format!("{}{}", r.set.as_str(), if quad { " (quadratic)" } else { "" });
        match blocks.last_mut() {
            Some((n, k)) if *n == name => *k += 1,
            _ => blocks.push((name, 1)),
        }
    }
    let want = [
        ("seg1", 60),
        ("seg1-acc", 60),
        ("seg1 (quadratic)", 10),
        ("rho0", 10),
        ("standardize", 10),
        ("matched", 10),
        ("seg25", 30),
        ("seg25-acc", 30),
        ("seg25-episode", 30),
        ("remedy", 10),
        ("noisy", 10),
        ("noisy-rho0", 10),
    ];
    assert_eq!(blocks, want.map(|(n, k)| (n.to_string(), k)), "the plan's order");
    for r in &runs {
        let c = &r.config;
        let (env, m, seed) = (c.ppo.env, c.reward_model.method, c.ppo.seed);
        let criterion = if matches!(r.set, S::Seg1Accuracy | S::Seg25Accuracy) {
            Criterion::BestAccuracy
        } else {
            Criterion::BestReturn
        };
        // `matched` gives Ada-Pref Pref's optimiser.
        let optimiser = if r.set == S::Matched { Method::Pref } else { m };
        let preset = paper(env, optimiser, criterion, seed).reward_model;
        let rm = &c.reward_model;
        assert_eq!(
            (rm.epochs, rm.lr, rm.batch_size),
            (preset.epochs, preset.lr, preset.batch_size),
            "{}",
            r.name
        );
        if m != Method::Pref && r.set != S::Rho0 {
            // `noisy-rho0` changes ρ0 alone.
            let mut adaptive = paper(env, m, criterion, seed).reward_model.adaptive;
            if r.set == S::NoisyRho0 {
                adaptive.rho0 = 0.1;
            }
            assert_eq!(rm.adaptive, adaptive, "{}/{}", r.set, r.name);
        }
        let seg25 = matches!(r.set, S::Seg25 | S::Seg25Accuracy | S::Seg25Episode);
        assert_eq!(rm.segment_len, if seg25 { 25 } else { 1 }, "{}", r.name);
        // Segments of 25 steps are cut across episode boundaries, but in `seg25-episode`.
        let across = matches!(r.set, S::Seg25 | S::Seg25Accuracy);
        assert_eq!(
            rm.segment_cut,
            if across { SegmentCut::Rollout } else { SegmentCut::Episode },
            "{}",
            r.name
        );
        assert_eq!(c.ppo.total_timesteps, if seg25 { 1_000_000 } else { 3_000_000 }, "{}", r.name);
        let transform = match r.set {
            S::Remedy => RewardTransform::ShiftLiveNonnegative,
            S::Standardize => RewardTransform::Standardize,
            _ => RewardTransform::None,
        };
        assert_eq!(rm.transform, transform, "{}/{}", r.set, r.name);
        assert_eq!(!rm.teacher.is_perfect(), matches!(r.set, S::Noisy | S::NoisyRho0), "{}", r.name);
        if r.set == S::Remedy {
            assert_eq!(env, EnvName::Hopper);
        }
        if matches!(r.set, S::Matched | S::Standardize) {
            assert_eq!(env, EnvName::HalfCheetah);
        }
        if matches!(r.set, S::Noisy | S::NoisyRho0) {
            assert_eq!((env, rm.teacher.beta, rm.teacher.mistake), (EnvName::HalfCheetah, Some(1.0), 0.1));
        }
    }
    let rho0: Vec<f64> =
        runs.iter().filter(|r| r.set == S::Rho0).map(|r| r.config.reward_model.adaptive.rho0).collect();
    assert_eq!(rho0, [[0.3; 5], [0.5; 5]].concat());
}

#[test]
fn the_same_frame_draws_the_same_bytes() {
    let c = curves();
    let plot =
        LearningCurvesPlot { curves: &c, set: "seg1", methods: &["pref", "ada-pref"], envs: &[], title: "t" };
    let dir = tempfile::tempdir().unwrap();
    let a = render_png_svg(&dir.path().join("a"), (500, 700), &plot).unwrap();
    let b = render_png_svg(&dir.path().join("b"), (500, 700), &plot).unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(std::fs::read(x).unwrap(), std::fs::read(y).unwrap(), "{}", x.display());
    }
}

/// Figure 8's points from a hand-made curves frame: each seed's final return is the mean of its
/// last 5 evaluations; ρ0 values pool across sets; Pref's runs give the horizontal line; a
/// run of a smaller budget is left out rather than mixed in.
#[test]
fn sensitivity_points_pool_seeds_by_rho0_at_the_largest_budget() {
    use adapref::figures::SensitivityPlot;
    use polars::prelude::*;
    // (set, method, seed, rho0, budget, return at every one of 6 evaluations)
    let runs = [
        ("seg1", "pref", 0, 0.1, 1000, 100.0),
        ("seg1", "pref", 1, 0.1, 1000, 200.0),
        ("seg1", "ada-pref", 0, 0.1, 1000, 300.0),
        ("seg1", "ada-pref", 1, 0.1, 1000, 500.0),
        ("rho0", "ada-pref", 0, 0.3, 1000, 250.0),
        ("rho0", "ada-pref", 0, 0.5, 500, 9999.0),
    ];
    type Columns<'a> =
        (Vec<&'a str>, Vec<&'a str>, Vec<&'a str>, Vec<u64>, Vec<f64>, Vec<u64>, Vec<u64>, Vec<f64>);
    let mut cols: Columns = Default::default();
    for (set, method, seed, rho0, budget, ret) in runs {
        for k in 0..6u64 {
            cols.0.push(set);
            cols.1.push("ant");
            cols.2.push(method);
            cols.3.push(seed);
            cols.4.push(rho0);
            cols.5.push(budget);
            cols.6.push(100 * (k + 1));
            // An early evaluation far off: only the last 5 count.
            cols.7.push(if k == 0 { -1e6 } else { ret });
        }
    }
    let curves = df!(
        "set" => cols.0, "env" => cols.1, "method" => cols.2, "seed" => cols.3, "rho0" => cols.4,
        "budget" => cols.5, "timesteps" => cols.6, "mean_return" => cols.7,
    )
    .unwrap();
    let plot = SensitivityPlot { curves: &curves, sets: &["seg1", "rho0"], env: "ant", title: "t" };
    let (ada, pref) = plot.points().unwrap();
    let se2 = |a: f64, b: f64| ((a - b).powi(2) / 2.0 / 2.0).sqrt(); // sample sd / √2 of two values
    assert_eq!(ada.len(), 2, "ρ0 = 0.5 ran a smaller budget: left out ({ada:?})");
    assert_eq!((ada[0].0, ada[0].1, ada[0].3), (0.1, 400.0, 2));
    assert!((ada[0].2 - se2(300.0, 500.0)).abs() < 1e-9, "{ada:?}");
    assert_eq!((ada[1].0, ada[1].1, ada[1].2, ada[1].3), (0.3, 250.0, 0.0, 1));
    let (m, se, n) = pref.unwrap();
    assert_eq!((m, n), (150.0, 2));
    assert!((se - se2(100.0, 200.0)).abs() < 1e-9);
}
