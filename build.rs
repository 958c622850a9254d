//! Records the commit the library is built from (`git describe --always --dirty`), so a
//! result's provenance names the code that made it rather than whatever is checked out when
//! the file is written. Absent outside a git checkout.

use std::process::Command;

fn main() {
    // The library's own sources and the checked-out commit; not the whole tree, so that
    // writing results into data/ (or `git status` refreshing the index) rebuilds nothing.
    for path in ["src", "build.rs", "Cargo.toml", ".git/HEAD", ".git/logs/HEAD"] {
        println!("cargo:rerun-if-changed={path}");
    }
    let described = Command::new("git")
        .args(["describe", "--always", "--dirty", "--abbrev=12"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty());
    if let Some(commit) = described {
        println!("cargo:rustc-env=ADAPREF_BUILD_COMMIT={commit}");
    }
}
