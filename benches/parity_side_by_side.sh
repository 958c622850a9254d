#!/usr/bin/env bash
# Env step rate, adapref vs PyBullet 3.2.7, random actions, one process each, back to back per task.
# Usage: PEER_PYTHON=/tmp/pyb/bin/python bash benches/parity_side_by_side.sh [steps]
set -euo pipefail
cd "$(dirname "$0")/.."
steps="${1:-20000}"
cargo build --release -q
bin="${CARGO_TARGET_DIR:-target}/release/adapref"
for env in half-cheetah ant hopper; do
  "$bin" env --name "$env" --steps "$steps" --policy random --format json \
    | python3 -c "import json,sys; print('adapref $env: %.0f steps/s' % json.load(sys.stdin)['steps_per_sec'])"
  if [ -n "${PEER_PYTHON:-}" ]; then
    (cd benches/pybullet && OMP_NUM_THREADS=1 "$PEER_PYTHON" step_rate.py "$env" "$steps" 2>/dev/null | tail -1)
  fi
done
