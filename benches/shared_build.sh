#!/usr/bin/env bash
# Do the README's two commands share one build? From a cold, empty target directory, time
# `cargo build --release` (what `cargo run --release` compiles) and then `cargo test --release
# --no-run`, and list the crates the second command compiles again. With the feature
# alignment in Cargo.toml the second list holds only the dev-dependencies and adapref's own
# test targets.
#   bash benches/shared_build.sh [target-dir]   (default: a fresh temporary directory)
set -euo pipefail
cd "$(dirname "$0")/.."
target="${1:-$(mktemp -d)}"
mkdir -p "$target"
export CARGO_TARGET_DIR="$target" CARGO_TERM_COLOR=never
log1="$target/first.log" log2="$target/second.log"
t0=$(date +%s)
cargo build --release --locked 2>"$log1"
t1=$(date +%s)
cargo test --release --locked --no-run 2>"$log2"
t2=$(date +%s)
echo "machine: $(nproc) cores, $(uname -m), $(date -u +%F)"
echo "cargo build --release (cold):          $((t1 - t0)) s, $(grep -c '^ *Compiling' "$log1") crates compiled"
echo "cargo test --release --no-run (after): $((t2 - t1)) s, $(grep -c '^ *Compiling' "$log2") crates compiled:"
grep '^ *Compiling' "$log2" | awk '{print "  " $2 " " $3}'
