# Sourced by the bench scripts that run adapref (learning_parity.sh, sim_rerun.sh, authors/study.sh): sets `exe` to the adapref binary it runs.
# ADAPREF=path/to/adapref runs that binary (a copy, so a rebuild cannot swap it mid-study);
# otherwise the release build, built first.
if [ -n "${ADAPREF:-}" ]; then
  exe="$ADAPREF"
else
  export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/adapref/target}"
  cargo build --release --locked -q
  exe="$CARGO_TARGET_DIR/release/adapref"
fi
