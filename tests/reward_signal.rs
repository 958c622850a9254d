//! What PPO receives from each reward model (`analysis::reward_signal`, drawn by `figures::tables::reward_signal`), from hand-made frames
//! whose answers are known: only the late window counts, medians resist a seed that stands
//! still, the comparisons with Pref are the differences built in, loops stay apart, and across
//! sets each set is set against its own Pref.

use adapref::analysis::reward_signal::{LATE_FROM, reward_signal_frame};
use adapref::figures::tables::reward_signal::reward_signal_doc;
use polars::prelude::*;

mod common;
use common::stack;

const BUDGET: f64 = 3_000_000.0;

fn tags(set: &str, env: &str, lp: &str, method: &str, seed: u64, rows: usize) -> Vec<Column> {
    vec![
        Column::new("set".into(), vec![set; rows]),
        Column::new("env".into(), vec![env; rows]),
        Column::new("method".into(), vec![method; rows]),
        Column::new("seed".into(), vec![seed; rows]),
        Column::new("budget".into(), vec![BUDGET as u64; rows]),
        Column::new("loop".into(), vec![lp; rows]),
    ]
}

fn frame(mut tags: Vec<Column>, cols: Vec<(&str, Vec<f64>)>) -> DataFrame {
    tags.extend(cols.into_iter().map(|(n, v)| Column::new(n.into(), v)));
    DataFrame::new_infer_height(tags).unwrap()
}

/// One run: stages and updates at 1M (before the late window, with values that would show if
/// counted), 2.5M and 3M; evaluations every 0.5M with a flat final `ret`.
struct Run {
    set: &'static str,
    lp: &'static str,
    method: &'static str,
    seed: u64,
    slopes: [f64; 2],
    accuracy: f64,
    value_loss: f64,
    ev: f64,
    ret: f64,
}

fn frames(runs: &[Run]) -> (DataFrame, DataFrame, DataFrame) {
    let (mut c, mut s, mut u) = (vec![], vec![], vec![]);
    let t = vec![1_000_000.0, 2_500_000.0, BUDGET];
    assert!(t[0] < LATE_FROM * BUDGET && t[1] >= LATE_FROM * BUDGET);
    for r in runs {
        let tg = || tags(r.set, "half-cheetah", r.lp, r.method, r.seed, 3);
        s.push(frame(
            tg(),
            vec![
                ("timesteps", t.clone()),
                ("rhat_slope", vec![1e6, r.slopes[0], r.slopes[1]]),
                ("test_accuracy", vec![0.0, r.accuracy, r.accuracy]),
            ],
        ));
        u.push(frame(
            tg(),
            vec![
                ("timesteps", t.clone()),
                ("value_loss", vec![1e9, r.value_loss, r.value_loss]),
                ("explained_variance", vec![-5.0, r.ev, r.ev]),
            ],
        ));
        let te: Vec<f64> = (1..=6).map(|k| 500_000.0 * k as f64).collect();
        let ret: Vec<f64> = te.iter().map(|_| r.ret).collect();
        c.push(frame(
            tags(r.set, "half-cheetah", r.lp, r.method, r.seed, te.len()),
            vec![("timesteps", te), ("mean_return", ret)],
        ));
    }
    (stack(c), stack(s), stack(u))
}

/// `df` with the runs of `set` given another budget.
fn with_budget(mut df: DataFrame, set: &str, budget: u64) -> DataFrame {
    let sets = adapref::store::str_column(&df, "set").unwrap();
    let old: Vec<u64> = df.column("budget").unwrap().u64().unwrap().into_no_null_iter().collect();
    let new: Vec<u64> = sets.iter().zip(old).map(|(s, b)| if s == set { budget } else { b }).collect();
    df.with_column(Column::new("budget".into(), new)).unwrap();
    df
}

fn col(f: &DataFrame, c: &str) -> Vec<f64> {
    f.column(c).unwrap().cast(&DataType::Float64).unwrap().f64().unwrap().into_no_null_iter().collect()
}

fn study() -> Vec<Run> {
    let mut runs = vec![];
    for seed in 0..4u64 {
        let x = seed as f64;
        // Pref's seed 3 stands still: its slope is meaningless and huge.
        let pref_slopes = if seed == 3 { [9_000.0, 11_000.0] } else { [2.0, 4.0] };
        runs.push(Run {
            set: "seg1",
            lp: "authors",
            method: "pref",
            seed,
            slopes: pref_slopes,
            accuracy: 0.90 + 0.001 * x,
            value_loss: 100.0 + x,
            ev: 0.90 + 0.001 * x,
            ret: 1000.0 + 10.0 * x,
        });
        runs.push(Run {
            set: "seg1",
            lp: "authors",
            method: "ada-pref",
            seed,
            slopes: [6.0, 8.0],
            accuracy: 0.92 + 0.001 * x,
            value_loss: 400.0 + 4.0 * x,
            ev: 0.80 + 0.001 * x,
            ret: 900.0 + 10.0 * x,
        });
    }
    runs
}

#[test]
fn the_signal_reads_only_the_late_window_and_sets_each_adaptive_row_against_pref() {
    let (c, s, u) = frames(&study());
    let f = reward_signal_frame(&c, &s, &u, "seg1").unwrap();
    assert_eq!(f.height(), 2);
    assert_eq!(col(&f, "seeds"), [4.0, 4.0]);
    // Slopes: each seed's median over its late stages (3 for Pref, 7 for Ada-Pref), then the
    // median over seeds, which Pref's standing seed (10,000) does not move.
    assert_eq!(col(&f, "slope"), [3.0, 7.0]);
    assert!((col(&f, "slope_ratio")[1] - 7.0 / 3.0).abs() < 1e-12);
    // Value loss: medians over seeds, 101.5 and 406; the 1M update (1e9) is outside the window.
    assert_eq!(col(&f, "value_loss"), [101.5, 406.0]);
    assert!((col(&f, "value_loss_ratio")[1] - 4.0).abs() < 1e-12);
    // Means over seeds, and the built-in differences with intervals that hold them.
    let acc = col(&f, "accuracy");
    assert!((acc[0] - 0.9015).abs() < 1e-12 && (acc[1] - 0.9215).abs() < 1e-12, "{acc:?}");
    for (d, lo, hi, want) in [
        ("accuracy_diff", "accuracy_lo", "accuracy_hi", 0.02),
        ("ev_diff", "ev_lo", "ev_hi", -0.10),
        ("final_diff", "final_lo", "final_hi", -100.0),
    ] {
        let (d, lo, hi) = (col(&f, d)[1], col(&f, lo)[1], col(&f, hi)[1]);
        assert!((d - want).abs() < 1e-9, "{d} vs {want}");
        assert!(
            lo <= d && d <= hi && lo.signum() == want.signum() && hi.signum() == want.signum(),
            "{lo} {hi}"
        );
    }
    // Pref's own row compares with nothing.
    assert!(col(&f, "slope_ratio")[0].is_nan() && col(&f, "final_diff")[0].is_nan());
    let md = reward_signal_doc(&f, "seg1", std::path::Path::new("data/paper")).unwrap().markdown();
    assert!(md.contains("| half-cheetah | authors | Ada-Pref | 4 | 7.00 | 2.33 |"), "{md}");
    assert!(md.contains("-100 ["), "{md}");
}

#[test]
fn each_loop_gets_its_own_rows_and_its_own_pref() {
    let mut runs = study();
    // A port-loop Pref far from the authors' one: it must neither join nor move their rows.
    runs.extend((0..2u64).map(|seed| Run {
        set: "seg1",
        lp: "port",
        method: "pref",
        seed,
        slopes: [50.0, 50.0],
        accuracy: 0.5,
        value_loss: 1.0,
        ev: 0.1,
        ret: 0.0,
    }));
    let (c, s, u) = frames(&runs);
    let f = reward_signal_frame(&c, &s, &u, "seg1").unwrap();
    let loops = adapref::store::str_column(&f, "loop").unwrap();
    assert_eq!(loops, ["authors", "authors", "port"]);
    assert_eq!(col(&f, "slope"), [3.0, 7.0, 50.0]);
    assert!((col(&f, "final_diff")[1] + 100.0).abs() < 1e-9);
    assert!(reward_signal_frame(&c, &s, &u, "seg25").unwrap().height() == 0, "no runs in that set");
}

#[test]
fn the_notebook_document_names_each_frame_not_saved_yet_and_the_command_that_writes_it() {
    let dir = tempfile::tempdir().unwrap();
    let md =
        adapref::figures::tables::reward_signal::reward_signal_markdown(dir.path(), &["seg1", "matched"])
            .unwrap();
    for set in ["seg1", "matched"] {
        assert!(md.contains(&format!("table_signal_{set}.parquet is not under")), "{md}");
    }
    assert!(md.contains("`cargo run --release` writes it"), "{md}");
}

#[test]
fn a_seed_without_an_offset_fit_leaves_the_median_slope_to_the_others() {
    // Slopes 1, 2, 3 and two older runs that record no r̂ fit (NaN): the median is 2, not the
    // 3 a sort that kept the NaNs would give. Their other columns still count.
    let run = |seed: u64, slope: f64| Run {
        set: "seg1",
        lp: "authors",
        method: "pref",
        seed,
        slopes: [slope, slope],
        accuracy: 0.9,
        value_loss: 100.0,
        ev: 0.9,
        ret: 1000.0,
    };
    let runs: Vec<Run> =
        [1.0, 2.0, 3.0, f64::NAN, f64::NAN].iter().enumerate().map(|(s, &x)| run(s as u64, x)).collect();
    let (c, s, u) = frames(&runs);
    let f = reward_signal_frame(&c, &s, &u, "seg1").unwrap();
    assert_eq!(col(&f, "seeds"), [5.0]);
    assert_eq!(col(&f, "slope"), [2.0]);
}

#[test]
fn across_sets_each_set_keeps_its_own_pref_in_the_plans_order() {
    use adapref::analysis::signal_across_sets::signal_across_sets_frame;
    use adapref::figures::tables::signal_across_sets::signal_across_sets_doc;
    // Table 1's runs (Ada-Pref 100 below Pref), a `standardize` set where the gap is gone, a `rho0`
    // set without Pref (nothing to compare: left out) and a set outside the plan (last).
    let mut runs = study();
    let other = |set: &'static str, method: &'static str, seed: u64, ret: f64| Run {
        set,
        lp: "authors",
        method,
        seed,
        slopes: [3.0, 3.0],
        accuracy: 0.9,
        value_loss: 100.0,
        ev: 0.9,
        ret,
    };
    for seed in 0..3u64 {
        let x = 10.0 * seed as f64;
        runs.push(other("standardize", "pref", seed, 2000.0 + x));
        runs.push(other("standardize", "ada-pref", seed, 2000.0 + x));
        runs.push(other("rho0", "ada-pref", seed, 500.0));
        runs.push(other("custom", "pref", seed, 10.0 + x));
        runs.push(other("custom", "ada-pref", seed, 30.0 + x));
    }
    // The set outside the plan ran for 1M timesteps: its gap is compared with no 3M set's.
    let (c, s, u) = frames(&runs);
    let (c, s, u) = (
        with_budget(c, "custom", 1_000_000),
        with_budget(s, "custom", 1_000_000),
        with_budget(u, "custom", 1_000_000),
    );
    let f = signal_across_sets_frame(&c, &s, &u, "half-cheetah").unwrap();
    assert_eq!(adapref::store::str_column(&f, "set").unwrap(), ["seg1", "standardize", "custom"]);
    assert_eq!(adapref::store::str_column(&f, "method").unwrap(), ["ada-pref"; 3]);
    assert_eq!(col(&f, "pref_seeds"), [4.0, 3.0, 3.0]);
    assert_eq!(col(&f, "seeds"), [4.0, 3.0, 3.0]);
    // Pref's own final return of the same set, and the difference against it alone.
    assert_eq!(col(&f, "pref_final_return"), [1015.0, 2010.0, 20.0]);
    let d = col(&f, "final_diff");
    assert!((d[0] + 100.0).abs() < 1e-9 && d[1].abs() < 1e-9 && (d[2] - 20.0).abs() < 1e-9, "{d:?}");
    // How much `standardize` moved the gap against the first 3M set (seg1, −100): +100, with an
    // interval around it. The first set has nothing to be moved from, and neither has the first
    // (only) 1M set.
    assert_eq!(adapref::store::str_column(&f, "baseline_set").unwrap(), ["seg1", "seg1", "custom"]);
    let (did, lo, hi) = (col(&f, "did"), col(&f, "did_lo"), col(&f, "did_hi"));
    for k in [0, 2] {
        assert!(did[k].is_nan() && lo[k].is_nan() && hi[k].is_nan(), "{k}: {did:?}");
    }
    assert!((did[1] - 100.0).abs() < 1e-9, "{did:?}");
    assert!(lo[1] < did[1] && did[1] < hi[1] && hi[1] - lo[1] < 60.0, "[{}, {}]", lo[1], hi[1]);
    // Standardised r̂: the slopes and value losses are Pref's, ratio 1; seg1's are its own.
    assert_eq!(col(&f, "slope_ratio")[1], 1.0);
    assert!((col(&f, "value_loss_ratio")[0] - 4.0).abs() < 1e-12);
    assert_eq!(col(&f, "budget"), [BUDGET, BUDGET, 1e6]);
    let md =
        signal_across_sets_doc(&f, "half-cheetah", std::path::Path::new("data/paper")).unwrap().markdown();
    assert!(
        md.contains(
            "| standardize | r̂ standardised per rollout, both losses | authors | Ada-Pref | 3, 3 × 3M |"
        ),
        "{md}"
    );
    assert!(md.contains("| -100 [") && md.contains("| +100 ["), "{md}");
    assert!(signal_across_sets_frame(&c, &s, &u, "ant").unwrap().height() == 0, "no runs on that task");
}
