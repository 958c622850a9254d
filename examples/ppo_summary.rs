//! Summarises PPO run directories: `cargo run --release --example ppo_summary -- RUNS_DIR`.
//! Per run: final evaluation return, mean of the last 5 evaluations, training and evaluation
//! wall-clock seconds.
use adapref::store::{f64_column, read_parquet};
fn main() {
    let runs = std::path::PathBuf::from(std::env::args().nth(1).expect("RUNS_DIR"));
    let dirs = adapref::store::run_dirs(&runs, "evals.parquet").unwrap();
    println!("run,final_eval,mean_last5_eval,train_seconds,eval_seconds,final_sps");
    for d in dirs {
        let (ev, _) = read_parquet(&d.join("evals.parquet")).unwrap();
        let (up, _) = read_parquet(&d.join("updates.parquet")).unwrap();
        let r = f64_column(&ev, "eval/mean_return").unwrap();
        let es: f64 = f64_column(&ev, "eval/seconds").unwrap().iter().sum();
        let sps = f64_column(&up, "charts/SPS").unwrap();
        let ts: Vec<f64> = up
            .column("timesteps")
            .unwrap()
            .cast(&polars::prelude::DataType::Float64)
            .unwrap()
            .f64()
            .unwrap()
            .into_no_null_iter()
            .collect();
        let last5 = &r[r.len().saturating_sub(5)..];
        let train_s = ts.last().unwrap() / sps.last().unwrap();
        println!(
            "{},{:.1},{:.1},{:.0},{:.0},{:.0}",
            d.file_name().unwrap().to_string_lossy(),
            r.last().unwrap(),
            last5.iter().sum::<f64>() / last5.len() as f64,
            train_s,
            es,
            sps.last().unwrap()
        );
    }
}
