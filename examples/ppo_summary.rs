//! Summarises PPO run directories: `cargo run --release --example ppo_summary -- RUNS_DIR`.
//! Per finished run: final evaluation return, mean of the last 5 evaluations, training and
//! evaluation wall-clock seconds, the last update's SPS ([`adapref::analysis::summary::ppo_run_summary`]).
fn main() {
    // Print every row and column. SAFETY: set before any other thread exists.
    unsafe {
        std::env::set_var("POLARS_FMT_MAX_ROWS", "10000");
        std::env::set_var("POLARS_FMT_MAX_COLS", "100");
        std::env::set_var("POLARS_TABLE_WIDTH", "400");
    }
    let runs = std::path::PathBuf::from(std::env::args().nth(1).expect("usage: ppo_summary RUNS_DIR"));
    println!("{}", adapref::analysis::summary::ppo_run_summary(&runs).expect("run directories"));
}
