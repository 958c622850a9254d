//! The one-off corrections of committed runs' metadata (`adapref::experiments::restate`), each
//! rewriting what runs under a data folder *say* and no number they measured:
//!
//! - `regularizer`: the quadratic runs state the regulariser they trained;
//! - `sim`: the Ant runs made on the first simulator model state `sim = "motor-only-ankles"`.
//!
//!     cargo run --release --example restate -- regularizer|sim [DATA]   (default data)

use adapref::experiments::restate::{restate_regularizer, restate_sim};

fn main() {
    let mut args = std::env::args().skip(1);
    let which = args.next().unwrap_or_default();
    let restate = match which.as_str() {
        "regularizer" => restate_regularizer,
        "sim" => restate_sim,
        _ => {
            eprintln!("usage: restate regularizer|sim [DATA]; '{which}' is neither");
            std::process::exit(2);
        }
    };
    let root = args.next().unwrap_or_else(|| "data".into());
    match restate(std::path::Path::new(&root)) {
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
