#!/usr/bin/env bash
# PPO learning parity on the true reward, SB3's defaults, under one protocol fixed before the runs:
# 10 deterministic evaluation episodes every 50k timesteps and 20 of the final policy at the end
# (a seed's "final" is the mean of those 20). Three studies:
#
#   hop-rate       Hopper 300k: adapref PPO (64 seeds) against SB3 on adapref's env (24); a seed
#                  "hops" above 1500 (analysis::hop_rate)
#   cheetah        HalfCheetah 300k: adapref PPO (16 seeds) against SB3 on adapref's env (8);
#                  the difference of mean finals (analysis::cheetah_learning)
#   ant-placement  Ant 1M, 5 seeds a stack: adapref PPO, SB3 on adapref's env, SB3 on PyBullet's;
#                  places Ant's plateau in the simulator or the learner (analysis::ant_placement).
#                  At 3 + 3 seeds the exact permutation test cannot reach p < 0.05 (its smallest
#                  two-sided p is 2/20); at 5 + 5 it is 2/252.
#
# Sides: adapref (adapref PPO on adapref's env), sb3-adapref (SB3 2.3.2 through `adapref
# env-server`), sb3-pybullet (SB3 on PyBullet 3.2.7; ant-placement only).
#
#   bash benches/learning_parity.sh hop-rate adapref 0 63                         # ~40 s a seed
#   PY=~/.venvs/sb3/bin/python bash benches/learning_parity.sh hop-rate sb3-adapref 0 23   # ~8 min
#   bash benches/learning_parity.sh cheetah adapref 0 15
#   PY=~/.venvs/sb3/bin/python bash benches/learning_parity.sh cheetah sb3-adapref 0 7     # ~8 min
#   PY=~/.venvs/sb3/bin/python bash benches/learning_parity.sh ant-placement sb3-pybullet 0 4  # ~35 min
#
# Idempotent: a finished run (its done.json, or its JSON) is skipped; each run is written
# atomically, so a killed one leaves nothing. Runs are niced (NICE, default 10). Outputs under
# data/parity_learning/<hop_rate|cheetah|ant_placement>/, redrawn by `adapref parity`. SB3 needs
# the venv of benches/pybullet/README.md.
set -euo pipefail
cd "$(dirname "$0")/.."
study="${1:?hop-rate, cheetah or ant-placement}" side="${2:?adapref, sb3-adapref or sb3-pybullet}"
first="${3:?first seed}" last="${4:?last seed}"
case "$study" in
  hop-rate) task=hopper steps=300000 out=hop_rate sides="adapref sb3-adapref" ;;
  cheetah) task=half-cheetah steps=300000 out=cheetah sides="adapref sb3-adapref" ;;
  ant-placement) task=ant steps=1000000 out=ant_placement sides="adapref sb3-adapref sb3-pybullet" ;;
  *) echo "study: hop-rate, cheetah or ant-placement, not '$study'" >&2; exit 2 ;;
esac
case " $sides " in *" $side "*) ;; *) echo "side of $study: one of $sides, not '$side'" >&2; exit 2 ;; esac
out="data/parity_learning/$out"
mkdir -p "$out"
source benches/adapref_exe.sh
for s in $(seq "$first" "$last"); do
  if [ "$side" = adapref ]; then
    dir="$out/adapref-$task-s$s"
    [ -f "$dir/done.json" ] && continue
    echo "$study adapref seed $s"
    nice -n "${NICE:-10}" "$exe" ppo --env "$task" --steps "$steps" --seed "$s" --eval-every 50000 --eval-episodes 10 \
      --final-eval-episodes 20 --checkpoint-every 0 --out "$dir" 2> /dev/null
  else
    file="$out/$side-$task-s$s.json"
    [ -f "$file" ] && continue
    engine=adapref; [ "$side" = sb3-pybullet ] && engine=pybullet
    echo "$study $side seed $s"
    (cd benches/pybullet && ENGINE=$engine ADAPREF="$exe" OMP_NUM_THREADS=1 nice -n "${NICE:-10}" "${PY:?set PY to the SB3 venv python}" \
      sb3_pybullet.py "$task" "$s" "$steps" "../../$file" 50000 10 20 > /dev/null)
  fi
done
