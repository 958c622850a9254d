//! τ and the learned reward gap against preference strength (5 equal-count bins of the true
//! return difference) for the last stage of each RLHF run: the data of the paper's Figure 4
//! (middle and right). `cargo run --release --example rlhf_strength -- RUNS_DIR`.
use adapref::rlhf::{PairRecord, strength_bins};
use adapref::store::read_parquet;
fn main() {
    let runs = std::path::PathBuf::from(std::env::args().nth(1).expect("RUNS_DIR"));
    let dirs = adapref::store::run_dirs(&runs, "pairs.parquet").unwrap();
    for d in dirs {
        let (df, _) = read_parquet(&d.join("pairs.parquet")).unwrap();
        let col = |n: &str| -> Vec<f64> {
            let c = df.column(n).unwrap().cast(&polars::prelude::DataType::Float64).unwrap();
            c.f64().unwrap().into_no_null_iter().collect()
        };
        let (t, l, tau) = (col("true_diff"), col("learned_diff"), col("tau"));
        let pairs: Vec<PairRecord> = (0..t.len())
            .map(|i| PairRecord { true_diff: t[i] as f32, learned_diff: l[i] as f32, tau: tau[i] as f32 })
            .collect();
        let bins = strength_bins(&pairs, 5);
        let fmt = |f: fn(&(f64, f64, f64)) -> f64| {
            bins.iter().map(|b| format!("{:.3}", f(b))).collect::<Vec<_>>().join(" / ")
        };
        println!(
            "{} ({} pairs)\n  strength {}\n  mean tau {}\n  learned gap {}",
            d.file_name().unwrap().to_string_lossy(),
            pairs.len(),
            fmt(|b| b.0),
            fmt(|b| b.1),
            fmt(|b| b.2)
        );
    }
}
