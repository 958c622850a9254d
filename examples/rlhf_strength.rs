//! τ and the learned reward gap against preference strength (5 equal-count bins of the true
//! return difference) for the last stage of each RLHF run: the data of the paper's Figure 4
//! (middle and right), per run. `cargo run --release --example rlhf_strength -- RUNS_DIR`
//! ([`adapref::analysis::summary::strength_summary`]).
fn main() {
    // Print every row and column. SAFETY: set before any other thread exists.
    unsafe {
        std::env::set_var("POLARS_FMT_MAX_ROWS", "10000");
        std::env::set_var("POLARS_FMT_MAX_COLS", "100");
        std::env::set_var("POLARS_TABLE_WIDTH", "400");
    }
    let runs = std::path::PathBuf::from(std::env::args().nth(1).expect("usage: rlhf_strength RUNS_DIR"));
    let df = adapref::analysis::summary::strength_summary(&runs, 5).expect("run directories");
    println!("{}", df);
}
