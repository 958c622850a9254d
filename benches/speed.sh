#!/usr/bin/env bash
# Training throughput side by side in one run (issue 14), HalfCheetah, one core each, in
# alternating rounds (the machine is shared and noisy: each ratio is taken within a round, and
# the summary is the median over rounds):
#   env   adapref's env under uniform random actions (`adapref env`), the simulator's own rate;
#   ppo   adapref PPO, SB3 defaults, evaluation off;
#   rlhf  adapref RLHF, Ada-Pref with Table 5's settings (`--preset paper`), evaluation off;
#   mj    SB3 2.3.2 PPO on MuJoCo HalfCheetah (gymnasium; v5, else v4: the same model);
#   pb    SB3 2.3.2 PPO on PyBullet 3.2.7 (the authors' stack).
# Usage: PEER_PYTHON=/tmp/pyb/bin/python bash benches/speed.sh [timesteps] [rounds]
# Without PEER_PYTHON the SB3 columns are skipped.
set -euo pipefail
cd "$(dirname "$0")/.."
steps="${1:-40960}"
rounds="${2:-5}"
cargo build --release -q
bin="${CARGO_TARGET_DIR:-target}/release/adapref"
out="$(mktemp -d)"
"$bin" rlhf --preset paper --env half-cheetah --method ada-pref --print-config \
  | sed -e "s/^total_timesteps = .*/total_timesteps = $steps/" -e "s/^eval_every = .*/eval_every = 0/" > "$out/rlhf.toml"
sps() { tr '\r' '\n' | grep SPS | tail -1 | sed -E 's/.* ([0-9]+) SPS.*/\1/'; }
echo "round env ppo rlhf mj pb" > "$out/rows"
for round in $(seq 1 "$rounds"); do
  env_rate=$("$bin" env --name half-cheetah --steps "$steps" | grep 'steps/s' | sed -E 's/ steps\/s//')
  ppo=$("$bin" ppo --env half-cheetah --steps "$steps" --eval-every 0 --checkpoint-every 0 --out "$out/ppo" 2>&1 | sps)
  rlhf=$("$bin" rlhf --config "$out/rlhf.toml" --checkpoint-every 0 --out "$out/rlhf" 2>&1 | sps)
  mj=nan; pb=nan
  if [ -n "${PEER_PYTHON:-}" ]; then
    mj=$(OMP_NUM_THREADS=1 "$PEER_PYTHON" benches/peer_sb3_ppo.py "$steps" | sed -E 's/.*= ([0-9]+) timesteps\/s/\1/')
    (cd benches/pybullet && OMP_NUM_THREADS=1 "$PEER_PYTHON" sb3_pybullet.py half-cheetah 0 "$steps" "$out/sb3.json" 0 >/dev/null 2>&1)
    pb=$(python3 -c "import json; print('%.0f' % json.load(open('$out/sb3.json'))['timesteps_per_second'])")
  fi
  echo "$round $env_rate $ppo $rlhf $mj $pb" | tee -a "$out/rows"
done
python3 - "$out/rows" <<'PY'
import math, statistics, sys
rows = [l.split() for l in open(sys.argv[1])][1:]
col = lambda i: [float(r[i]) for r in rows]
env, ppo, rlhf, mj, pb = (col(i) for i in range(1, 6))
med = lambda xs: statistics.median(xs)
def ratio(a, b):
    rs = [x / y for x, y in zip(a, b) if not (math.isnan(x) or math.isnan(y))]
    return "%.2f (%.2f–%.2f)" % (med(rs), min(rs), max(rs)) if rs else "-"
print(f"median over {len(rows)} rounds: env {med(env):.0f} steps/s, PPO {med(ppo):.0f}, RLHF {med(rlhf):.0f}, "
      f"SB3 MuJoCo {med(mj):.0f}, SB3 PyBullet {med(pb):.0f} timesteps/s")
print(f"within-round ratios, median (range): PPO/env {ratio(ppo, env)}, PPO/SB3-MuJoCo {ratio(ppo, mj)}, "
      f"PPO/SB3-PyBullet {ratio(ppo, pb)}, PPO/RLHF time ratio {ratio(ppo, rlhf)}")
PY
