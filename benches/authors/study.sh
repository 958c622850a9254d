#!/usr/bin/env bash
# The side-by-side study of the authors' code, in the order the comparison needs it, as idempotent
# calls of run_authors.py (a converted run is skipped). The authors' code cannot checkpoint, so
# pass the latest UTC time a run may start: the session's end minus a run's duration, measured
# here at ~70–80 min for HalfCheetah 1M with the machine quiet (~2 h beside other work),
# ~10–30 min for Hopper 300k and ~1.5–2 h (estimated) for Ant 1M, with 20-episode evaluations
# every 10k steps, two runs at a time.
#   bash benches/authors/study.sh CODE_DIR LATEST_START   (e.g. /work/peers/authors/robotic_control 10:00)
#   bash benches/authors/study.sh CODE_DIR LATEST_START swap
# `swap` runs the same code on adapref's robot instead (`run_authors.py --env adapref`, frames
# under data/authors/rlhf-on-adapref/): HalfCheetah 1M, Ada-Pref and Pref, seeds 0–4, about
# 45 min a run on a free core. ADAPREF=path/to/adapref runs that binary (a copy), else the
# release build, built first. NICE=0 runs them un-niced (default 10).
set -euo pipefail
cd "$(dirname "$0")/../.."
code="${1:?expected CODE_DIR, the robotic_control/ folder of the authors code}" latest="${2:?latest UTC start, HH:MM}"
py="${AUTHORS_PYTHON:-$HOME/.venvs/authors/bin/python}"
runs=()
if [ "${3:-}" = swap ]; then
  source benches/adapref_exe.sh
  for s in 0 1 2 3 4; do runs+=("half-cheetah:ada-pref:$s:1000000" "half-cheetah:pref:$s:1000000"); done
  exec "$py" benches/authors/run_authors.py --code "$code" --commit fd1da08c01c70f2e5ab295e8bf92a20e1c9532b7 \
    --work "${AUTHORS_WORK:-/work/peers/authors/runs}" --jobs 2 --latest-start "$latest" \
    --env adapref --adapref "$exe" "${runs[@]}"
fi
for s in 0 1 2 3 4 5 6 7 8 9; do runs+=("half-cheetah:pref:$s:1000000" "half-cheetah:ada-pref:$s:1000000"); done
for s in 0 1 2 3 4 5 6 7 8 9; do runs+=("hopper:pref:$s:300000" "hopper:ada-pref:$s:300000"); done
for s in 0 1 2 3 4; do runs+=("ant:pref:$s:1000000"); done
exec "$py" benches/authors/run_authors.py --code "$code" --commit fd1da08c01c70f2e5ab295e8bf92a20e1c9532b7 \
  --work "${AUTHORS_WORK:-/work/peers/authors/runs}" --jobs 2 --latest-start "$latest" "${runs[@]}"
