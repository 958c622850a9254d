#!/usr/bin/env bash
# Issue 31's hop-rate comparison: PPO on Hopper's true reward, 300k timesteps, adapref's learner
# against Stable-Baselines3's on the same env (adapref's, through `adapref env-server`), under one
# protocol fixed before the runs: 10 deterministic evaluation episodes every 50k, 20 more of the
# final policy at the end; a seed "hops" when its final 20-episode mean return is above 1500.
#
#   bash benches/hop_rate.sh adapref 0 63        # adapref seeds 0..63 (about 40 s each, one core)
#   PY=~/.venvs/sb3/bin/python bash benches/hop_rate.sh sb3 0 23   # SB3 seeds (about 8 min each)
#
# Idempotent: a finished run (its done.json, or its JSON) is skipped; each run is written
# atomically, so a killed one leaves nothing. Runs are niced. Outputs under
# data/parity_learning/hop_rate/. SB3 needs a venv with "stable-baselines3==2.3.2"
# "gymnasium==0.29.1" "numpy<2" torch (benches/pybullet/README.md).
set -euo pipefail
cd "$(dirname "$0")/.."
side="${1:?adapref or sb3}" first="${2:?first seed}" last="${3:?last seed}"
out=data/parity_learning/hop_rate
mkdir -p "$out"
source benches/adapref_exe.sh
for s in $(seq "$first" "$last"); do
  case "$side" in
    adapref)
      dir="$out/adapref-hopper-s$s"
      [ -f "$dir/done.json" ] && continue
      echo "adapref seed $s"
      nice -n 10 "$exe" ppo --env hopper --steps 300000 --seed "$s" --eval-every 50000 --eval-episodes 10 \
        --final-eval-episodes 20 --checkpoint-every 0 --out "$dir" 2> /dev/null ;;
    sb3)
      file="$out/sb3-adapref-hopper-s$s.json"
      [ -f "$file" ] && continue
      echo "SB3 seed $s"
      (cd benches/pybullet && ENGINE=adapref ADAPREF="$exe" OMP_NUM_THREADS=1 nice -n 10 "${PY:?set PY to the SB3 venv python}" \
        sb3_pybullet.py hopper "$s" 300000 "../../$file" 50000 10 20 > /dev/null) ;;
    *) echo "side: adapref or sb3, not '$side'" >&2; exit 2 ;;
  esac
done
