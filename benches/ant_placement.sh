#!/usr/bin/env bash
# Where does Ant's plateau come from: the simulator or the learner? PPO on Ant's true reward,
# 1M timesteps, SB3's defaults, three stacks under one protocol fixed before the runs (10
# deterministic evaluation episodes every 50k, 20 of the final policy at the end):
#   adapref       adapref PPO on adapref's Ant
#   sb3-adapref   SB3 2.3.2 on adapref's Ant (through `adapref env-server`)
#   sb3-pybullet  SB3 2.3.2 on PyBullet 3.2.7's AntBulletEnv-v0
# SB3 on the two envs tells the simulators apart (same learner); SB3 against adapref on the same
# env tells the learners apart (same simulator). Five seeds a stack: at 3 + 3 seeds the exact
# permutation test the verdicts use cannot reach p < 0.05 (its smallest two-sided p is 2/20 =
# 0.1); at 5 + 5 it is 2/252 = 0.008.
#
#   bash benches/ant_placement.sh adapref 0 4
#   PY=~/.venvs/sb3/bin/python bash benches/ant_placement.sh sb3-adapref 0 4    # ~30-40 min a seed
#   PY=~/.venvs/sb3/bin/python bash benches/ant_placement.sh sb3-pybullet 0 4
#
# Idempotent: a finished run (its done.json, or its JSON) is skipped; each run is written
# atomically, so a killed one leaves nothing. Runs are niced. Outputs under
# data/parity_learning/ant_placement/. SB3 needs the venv of benches/pybullet/README.md.
set -euo pipefail
cd "$(dirname "$0")/.."
side="${1:?adapref, sb3-adapref or sb3-pybullet}" first="${2:?first seed}" last="${3:?last seed}"
out=data/parity_learning/ant_placement
mkdir -p "$out"
source benches/adapref_exe.sh
for s in $(seq "$first" "$last"); do
  case "$side" in
    adapref)
      dir="$out/adapref-ant-s$s"
      [ -f "$dir/done.json" ] && continue
      echo "adapref seed $s"
      nice -n 10 "$exe" ppo --env ant --steps 1000000 --seed "$s" --eval-every 50000 --eval-episodes 10 \
        --final-eval-episodes 20 --checkpoint-every 0 --out "$dir" 2> /dev/null ;;
    sb3-adapref | sb3-pybullet)
      file="$out/$side-ant-s$s.json"
      [ -f "$file" ] && continue
      engine=adapref; [ "$side" = sb3-pybullet ] && engine=pybullet
      echo "$side seed $s"
      (cd benches/pybullet && ENGINE=$engine ADAPREF="$exe" OMP_NUM_THREADS=1 nice -n 10 "${PY:?set PY to the SB3 venv python}" \
        sb3_pybullet.py ant "$s" 1000000 "../../$file" 50000 10 20 > /dev/null) ;;
    *) echo "side: adapref, sb3-adapref or sb3-pybullet, not '$side'" >&2; exit 2 ;;
  esac
done
