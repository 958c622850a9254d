#!/usr/bin/env bash
# The side-by-side study of the authors' code, in the order the comparison needs it, as idempotent
# calls of run_authors.py (a converted run is skipped). The authors' code cannot checkpoint, so
# pass the latest UTC time a run may start: the session's end minus a run's duration, measured
# here at ~2–3 h for HalfCheetah 1M, ~45–50 min for Hopper 300k and ~3 h for Ant 1M with
# 20-episode evaluations every 10k steps, two runs at a time.
#   bash benches/authors/study.sh CODE_DIR LATEST_START   (e.g. /work/peers/authors/robotic_control 10:00)
set -euo pipefail
cd "$(dirname "$0")/../.."
code="${1:?the authors' robotic_control/ folder}" latest="${2:?latest UTC start, HH:MM}"
py="${AUTHORS_PYTHON:-$HOME/.venvs/authors/bin/python}"
runs=()
for s in 0 1 2 3 4 5 6 7 8 9; do runs+=("half-cheetah:pref:$s:1000000" "half-cheetah:ada-pref:$s:1000000"); done
for s in 0 1 2 3 4 5 6 7 8 9; do runs+=("hopper:pref:$s:300000" "hopper:ada-pref:$s:300000"); done
for s in 0 1 2 3 4; do runs+=("ant:pref:$s:1000000"); done
exec "$py" benches/authors/run_authors.py --code "$code" --commit fd1da08c01c70f2e5ab295e8bf92a20e1c9532b7 \
  --work "${AUTHORS_WORK:-/work/peers/authors/runs}" --jobs 2 --latest-start "$latest" "${runs[@]}"
