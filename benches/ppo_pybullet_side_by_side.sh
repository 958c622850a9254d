#!/usr/bin/env bash
# PPO training throughput (SB3 defaults, evaluation off), adapref on its env vs Stable-Baselines3 on
# PyBullet 3.2.7 (the authors' stack), back to back per task, one core each.
# Usage: PEER_PYTHON=/tmp/pyb/bin/python bash benches/ppo_pybullet_side_by_side.sh [timesteps]
set -euo pipefail
cd "$(dirname "$0")/.."
steps="${1:-40960}"
cargo build --release -q
bin="${CARGO_TARGET_DIR:-target}/release/adapref"
out="$(mktemp -d)"
for env in half-cheetah hopper; do
  "$bin" ppo --env "$env" --steps "$steps" --eval-every 0 --out "$out/$env" 2>&1 \
    | tr '\r' '\n' | grep SPS | tail -1 | sed "s/^/adapref PPO $env: /"
  if [ -n "${PEER_PYTHON:-}" ]; then
    (cd benches/pybullet && OMP_NUM_THREADS=1 "$PEER_PYTHON" sb3_pybullet.py "$env" 0 "$steps" "$out/sb3-$env.json" 0 >/dev/null 2>&1)
    python3 -c "import json; d=json.load(open('$out/sb3-$env.json')); print('SB3 PPO on PyBullet $env: %.0f timesteps/s' % d['timesteps_per_second'])"
  fi
done
