#!/usr/bin/env bash
# One saved policy's data on both robots, and the reward model trained on each
# (`adapref::analysis::same_policy`; table `figures/paper/table_same_policy.md`).
#
#   PY=~/.venvs/authors/bin/python ADAPREF=path/to/adapref WORK=/scratch \
#     bash benches/authors/same_policy.sh NAME=best_model.zip [NAME=best_model.zip ...]
#
# For each NAME (e.g. `pybullet-pref-s2`, `adapref-ada-pref-s0`: where the authors' code trained
# it, the loss and the seed; `init-sN=init:N` for SB3's untrained policy of seed N; an early gait
# from a run of 150k steps is named with its budget, `pybullet-ada-pref-s0-150k`) and each robot (PyBullet's, ours through `adapref env-server`):
# `same_policy_rollouts.py` records 50 rollouts of 2048 steps into WORK (17 MB each, kept out of
# the repository), then `adapref rm-probe` trains Pref's and Ada-Pref's reward models (Table 5,
# 3 seeds each) on the recording into data/authors/same-policy/half-cheetah/NAME.on-ROBOT.parquet,
# which is committed. Idempotent: a finished probe is skipped, a finished recording reused; both
# are written atomically. Niced (NICE, default 5). Optional: needs the authors' venv
# (../shared/peers/authors-robotic-code.md), never the tests.
set -euo pipefail
cd "$(dirname "$0")/../.."
: "${PY:?set PY to the python of the authors venv}" "${WORK:?set WORK to a scratch folder for the recordings}"
source benches/adapref_exe.sh
out=data/authors/same-policy/half-cheetah
mkdir -p "$out" "$WORK"
[ $# -gt 0 ] || { echo "usage: same_policy.sh NAME=POLICY.zip ..." >&2; exit 2; }
for spec in "$@"; do
  name="${spec%%=*}" policy="${spec#*=}"
  case "$policy" in
    init:*) ;;  # an untrained policy (same_policy_rollouts.py --policy init:N)
    *) [ -f "$policy" ] || { echo "$name: no policy file $policy" >&2; exit 2; } ;;
  esac
  for engine in pybullet adapref; do
    probe="$out/$name.on-$engine.parquet"
    [ -f "$probe" ] && continue
    rec="$WORK/$name.on-$engine.parquet"
    if [ ! -f "$rec" ]; then
      echo "$name on $engine: recording"
      ADAPREF="$exe" nice -n "${NICE:-5}" "$PY" benches/authors/same_policy_rollouts.py --policy "$policy" \
        --engine "$engine" --task half-cheetah --steps 102400 --seed 0 --out "$rec"
    fi
    nice -n "${NICE:-5}" "$exe" rm-probe --recording "$rec" --env half-cheetah --seeds 3 --out "$probe"
  done
done
