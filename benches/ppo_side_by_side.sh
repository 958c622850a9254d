#!/usr/bin/env bash
# PPO training throughput on HalfCheetah, adapref then Stable-Baselines3, back to back.
# Usage: PEER_PYTHON=/path/to/venv/bin/python bash benches/ppo_side_by_side.sh [timesteps]
set -euo pipefail
cd "$(dirname "$0")/.."
steps="${1:-40960}"
cargo build --release -q
out="$(mktemp -d)"
"${CARGO_TARGET_DIR:-target}/release/adapref" ppo --env half-cheetah --steps "$steps" --eval-every 0 --out "$out" 2>&1 \
  | tr '\r' '\n' | grep SPS | tail -1 | sed 's/^/adapref PPO half-cheetah: /'
if [ -n "${PEER_PYTHON:-}" ]; then
  "$PEER_PYTHON" benches/peer_sb3_ppo.py "$steps"
fi
