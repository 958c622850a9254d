#!/usr/bin/env bash
# Reruns the paper-scale Ant runs on the current simulator model (the Ant's ankles changed; the
# cheetah's and the Hopper's runs are the same on every model), beside the committed ones; `swap`
# moves a set in once it is complete.
#
#   bash benches/sim_rerun.sh plan             stage every Ant run not yet on the current model
#                                              under data/paper/rerun/ (examples/plan_sim_rerun.rs)
#   bash benches/sim_rerun.sh run [SET...]     run the staged jobs of SET (default every set,
#                                              Table 1's seg1 first), JOBS at a time (default 1),
#                                              niced; ADAPREF=path/to/adapref runs that binary
#   bash benches/sim_rerun.sh status           finished / staged runs per set
#   bash benches/sim_rerun.sh swap SET         move a complete staged set into data/paper/rlhf/SET,
#                                              removing the old model's Ant runs there (then
#                                              `cargo run --release` and commit both together)
#
# Idempotent: a finished run (done.json) is skipped, an interrupted one resumes from its
# checkpoint (every 10 updates). No figure reads data/paper/rerun/: a set is drawn from one model.
set -euo pipefail
shopt -s nullglob
cd "$(dirname "$0")/.."
STAGING=data/paper/rerun
SETS="seg1 seg1-acc rho0 seg25 seg25-acc seg25-episode"
cmd="${1:?plan, run, status or swap}"
shift
case "$cmd" in
  plan)
    # An example builds with the dev-dependencies' features, which the main job's build does not
    # share: planning is a step of its own, not repeated by every `run`.
    cargo run --release --locked -q --example plan_sim_rerun -- data/paper "$STAGING"
    ;;
  run)
    source benches/adapref_exe.sh
    specs=()
    for set in ${*:-$SETS}; do
      [ -d "$STAGING/$set" ] || continue
      specs+=("$STAGING/$set"/*/job.toml)
    done
    # The local job pool: finished runs skipped, each run logging to its log.txt, a progress line
    # per finished run.
    [ ${#specs[@]} -eq 0 ] || nice -n "${NICE:-10}" "$exe" job --parallel "${JOBS:-1}" "${specs[@]}"
    ;;
  status)
    for set in $SETS; do
      [ -d "$STAGING/$set" ] || continue
      staged=$(find "$STAGING/$set" -mindepth 2 -maxdepth 2 -name job.toml | wc -l)
      done=$(find "$STAGING/$set" -mindepth 2 -maxdepth 2 -name done.json | wc -l)
      echo "$set: $done of $staged done"
    done
    ;;
  swap)
    set="${1:?which set}"
    [ -d "$STAGING/$set" ] || { echo "no staged set $set" >&2; exit 2; }
    for dir in "$STAGING/$set"/*/; do
      [ -f "$dir/done.json" ] || { echo "$dir is not finished: $set is not complete" >&2; exit 1; }
    done
    for dir in "$STAGING/$set"/*/; do
      name=$(basename "$dir")
      dest="$PWD/data/paper/rlhf/$set/$name"
      # The new run is copied whole beside the old one first, so a failed copy replaces nothing.
      rm -rf "$dest.new" && mkdir -p "$dest.new"
      cp -p "$dir"config.toml "$dir"done.json "$dir"*.parquet "$dest.new/"
      [ ! -f "$dir"policy.json ] || cp -p "$dir"policy.json "$dest.new/"
      git rm -r -q --ignore-unmatch "$dest"
      rm -rf "$dest" && mv "$dest.new" "$dest"
      git add "$dest"
      git rm -r -q --cached --ignore-unmatch "$dir"
      rm -rf "$dir"
    done
    rmdir "$STAGING/$set" 2>/dev/null || true
    echo "swapped $set; now: cargo run --release, then commit"
    ;;
  *) echo "plan, run, status or swap, not '$cmd'" >&2; exit 2 ;;
esac
