//! Summarises RLHF run directories: `cargo run --release --example rlhf_summary -- RUNS_DIR`.
//! Per run: final and best evaluation return, mean reward-model test accuracy and ECE over the
//! run, mean τ and the shares at τ0 / τmax at the last stage.
use adapref::store::{f64_column, read_parquet};
fn main() {
    let runs = std::path::PathBuf::from(std::env::args().nth(1).expect("RUNS_DIR"));
    let dirs = adapref::store::run_dirs(&runs, "stages.parquet").unwrap();
    println!(
        "run,final_eval,best_eval,mean_accuracy,mean_ece,last_tau_mean,last_at_tau0,last_at_taumax,final_sps"
    );
    for d in dirs {
        let (ev, _) = read_parquet(&d.join("evals.parquet")).unwrap();
        let (st, _) = read_parquet(&d.join("stages.parquet")).unwrap();
        let (up, _) = read_parquet(&d.join("updates.parquet")).unwrap();
        let r = f64_column(&ev, "eval/mean_return").unwrap();
        let acc = f64_column(&st, "rm/test_accuracy").unwrap();
        let ece = f64_column(&st, "rm/test_ece").unwrap();
        let tm = f64_column(&st, "rm/tau_mean").unwrap();
        let t0 = f64_column(&st, "rm/tau_at_min").unwrap();
        let tx = f64_column(&st, "rm/tau_at_max").unwrap();
        let sps = f64_column(&up, "charts/SPS").unwrap();
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        println!(
            "{},{:.1},{:.1},{:.4},{:.4},{:.3},{:.3},{:.3},{:.0}",
            d.file_name().unwrap().to_string_lossy(),
            r.last().unwrap(),
            r.iter().cloned().fold(f64::MIN, f64::max),
            mean(&acc),
            mean(&ece),
            tm.last().unwrap(),
            t0.last().unwrap(),
            tx.last().unwrap(),
            sps.last().unwrap()
        );
    }
}
