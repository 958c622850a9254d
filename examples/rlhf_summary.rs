//! Summarises RLHF run directories: `cargo run --release --example rlhf_summary -- RUNS_DIR`.
//! Per finished run: final and best evaluation return, mean reward-model test accuracy and ECE
//! over the run, mean τ and the shares at τ0 / τmax at the last stage
//! ([`adapref::analysis::summary::rlhf_run_summary`]).
fn main() {
    // Print every row and column. SAFETY: set before any other thread exists.
    unsafe {
        std::env::set_var("POLARS_FMT_MAX_ROWS", "10000");
        std::env::set_var("POLARS_FMT_MAX_COLS", "100");
        std::env::set_var("POLARS_TABLE_WIDTH", "400");
    }
    let runs = std::path::PathBuf::from(std::env::args().nth(1).expect("usage: rlhf_summary RUNS_DIR"));
    println!("{}", adapref::analysis::summary::rlhf_run_summary(&runs).expect("run directories"));
}
