//! The one-off correction of the committed quadratic runs: their configs and frame provenance under
//! a data folder state the regulariser they trained (`adapref::experiments::restate`).
//!
//!     cargo run --release --example restate_regularizer -- data

fn main() {
    let root = std::env::args().nth(1).unwrap_or_else(|| "data".into());
    match adapref::experiments::restate::restate_regularizer(std::path::Path::new(&root)) {
        Ok(files) => {
            for f in &files {
                println!("{}", f.display());
            }
            eprintln!("restated {} files under {root}", files.len());
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
