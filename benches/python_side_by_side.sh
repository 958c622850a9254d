#!/usr/bin/env bash
# The Python package's speed, side by side in one run (optional; BENCHMARKS.md, "Python"):
#  1. SB3 PPO with its defaults on Hopper, training only (no evaluation), on adapref's env
#     in-process (the package), on the same env through `adapref env-server`, and on PyBullet
#     3.2.7's HopperBulletEnv-v0: timesteps/s, in alternating rounds;
#  2. raw env steps/s under random actions per task: Rust alone (`adapref env`), the package
#     in-process (bare, behind gym.make, and the vector env), env-server, PyBullet.
#
#   PY=~/.venvs/sb3/bin/python PYVEC=~/.cache/adapref/pyvenv/bin/python \
#     bash benches/python_side_by_side.sh [TIMESTEPS=20480] [STEPS=20000] [ROUNDS=2]
#
# PY: a venv with "stable-baselines3==2.3.2" "gymnasium==0.29.1" "numpy<2" torch
# "pybullet==3.2.7" "gym==0.26.2" and the package (`PY -m pip install ./python`); PYVEC
# (default PY): a venv with gymnasium >= 1.0 and the package, for the vector env.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/adapref/target}"
cargo build --release --locked -q
bin="$CARGO_TARGET_DIR/release/adapref"
ts="${1:-20480}" steps="${2:-20000}" rounds="${3:-2}"
py="${PY:?set PY to the SB3 venv python}" pyvec="${PYVEC:-$PY}"
out="$(mktemp -d)"
echo "machine: $(nproc) cores; $(date -u +%FT%TZ)"
for r in $(seq 1 "$rounds"); do
  for engine in inprocess adapref pybullet; do
    (cd benches/pybullet && ENGINE=$engine ADAPREF="$bin" OMP_NUM_THREADS=1 "$py" sb3_pybullet.py hopper 0 "$ts" \
      "$out/$engine-$r.json" 0 2> /dev/null > /dev/null)
    "$py" -c "import json,sys; d=json.load(open(sys.argv[1])); print('round $r SB3 PPO hopper, %s: %.0f timesteps/s' % (d['stack'], d['timesteps_per_second']))" "$out/$engine-$r.json"
  done
done
for env in hopper half-cheetah ant; do
  "$bin" env --name "$env" --steps "$steps" --policy random --format json \
    | python3 -c "import json,sys; print('Rust alone (adapref env) $env: %.0f steps/s' % json.load(sys.stdin)['steps_per_sec'])"
  (cd benches/pybullet && ADAPREF="$bin" OMP_NUM_THREADS=1 "$pyvec" python_step_rate.py "$env" "$steps")
  (cd benches/pybullet && OMP_NUM_THREADS=1 "$py" step_rate.py "$env" "$steps" 2> /dev/null | tail -1)
done
rm -rf "$out"
