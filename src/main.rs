//! The `adapref` binary; everything lives in [`adapref::cli`].

fn main() -> std::process::ExitCode {
    adapref::cli::main(std::env::args_os())
}
