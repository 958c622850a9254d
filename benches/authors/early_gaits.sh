#!/usr/bin/env bash
# The same-policy probe at early gaits (`adapref::analysis::same_policy`, gaits `early` and
# `untrained`): the authors' code trains Ada-Pref on HalfCheetah for 150k steps on PyBullet and
# on our robot (Table 5 settings, seeds SEEDS), its EvalCallback's best model of each run and
# SB3's untrained policy of each seed act on both robots, and Pref's and Ada-Pref's reward models
# train on every recording (`same_policy.sh`).
#
#   PY=~/.venvs/authors/bin/python CODE=/path/to/robotic_control WORK=/scratch \
#     ADAPREF=path/to/adapref SEEDS="0 1 2 3" bash benches/authors/early_gaits.sh
#
# The 150k runs' own frames go to WORK, not to data/ (they are a means to the policies, not a
# result); the probes go to data/authors/same-policy/ and are committed. Idempotent: a finished
# run, recording or probe is reused. A 150k run takes about 13 min on PyBullet and 7 min on our
# robot with a core to itself; a recording about 5 min. JOBS=2 runs the training two at a time.
set -euo pipefail
cd "$(dirname "$0")/../.."
: "${PY:?set PY to the python of the authors venv}" "${CODE:?set CODE to the robotic_control folder of the authors code}"
: "${WORK:?set WORK to a scratch folder}"
source benches/adapref_exe.sh
seeds=(${SEEDS:-0 1 2 3})
runs=()
for s in "${seeds[@]}"; do runs+=("half-cheetah:ada-pref:$s:150000"); done
common=(--code "$CODE" --commit fd1da08c01c70f2e5ab295e8bf92a20e1c9532b7 --work "$WORK/runs" --out "$WORK/frames"
  --jobs "${JOBS:-2}" --nice "${NICE:-5}")
"$PY" benches/authors/run_authors.py "${common[@]}" "${runs[@]}"
"$PY" benches/authors/run_authors.py "${common[@]}" --env adapref --adapref "$exe" "${runs[@]}"
specs=()
for s in "${seeds[@]}"; do
  for where in pybullet adapref; do
    sub=$([ "$where" = pybullet ] && echo "" || echo "rlhf-on-adapref/")
    zip=$(ls "$WORK"/runs/${sub}150k/half-cheetah-ada-pref-s"$s"/rlhf_*/best_model.zip 2>/dev/null | head -1)
    [ -n "$zip" ] || { echo "no best model for $where seed $s under $WORK/runs/${sub}150k" >&2; exit 1; }
    specs+=("$where-ada-pref-s$s-150k=$zip")
  done
done
# The untrained policies last (UNTRAINED=0 leaves them out).
if [ "${UNTRAINED:-1}" = 1 ]; then for s in "${seeds[@]}"; do specs+=("init-s$s=init:$s"); done; fi
# JOBS lanes of recordings side by side, each lane every JOBS-th policy.
jobs="${JOBS:-2}" pids=()
for ((lane = 0; lane < jobs; lane++)); do
  mine=()
  for ((i = lane; i < ${#specs[@]}; i += jobs)); do mine+=("${specs[i]}"); done
  [ ${#mine[@]} -gt 0 ] && { ADAPREF="$exe" bash benches/authors/same_policy.sh "${mine[@]}" & pids+=($!); }
done
status=0
for pid in "${pids[@]}"; do wait "$pid" || status=1; done
exit $status
