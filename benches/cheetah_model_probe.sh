#!/usr/bin/env bash
# Our RLHF loop on a candidate cheetah model, at the authors' peer budget: does the simulator
# model decide HalfCheetah's Ada-Pref − Pref gap? Pref and Ada-Pref with Table 5's settings
# (`--preset paper`, criterion 1), 1M timesteps, the paper's evaluation, seeds 0..SEEDS-1, on
# model SIM (default cheetah-iterations-8), beside the paper-scale set `seg1` made on
# bullet-ankles and the authors' code on PyBullet (`figures/paper/table_peer_authors_1m.md`).
#
#   bash benches/cheetah_model_probe.sh plan      stage the runs under data/model_probe/SIM/1m/
#   bash benches/cheetah_model_probe.sh run       run them, JOBS at a time (default 2), niced
#   bash benches/cheetah_model_probe.sh status    finished / staged
#
# ADAPREF=path/to/adapref runs that binary. Idempotent: finished runs (done.json) are skipped,
# interrupted ones resume from their checkpoint. `adapref::analysis::model_probe` reads them.
set -euo pipefail
shopt -s nullglob
cd "$(dirname "$0")/.."
SIM="${SIM:-cheetah-iterations-8}"
SEEDS="${SEEDS:-10}"
STEPS=1000000
root="data/model_probe/$SIM/1m"
source benches/adapref_exe.sh
case "${1:?plan, run or status}" in
  plan)
    for method in pref ada-pref; do
      for seed in $(seq 0 $((SEEDS - 1))); do
        name="half-cheetah-$method-s$seed"
        dir="$root/$name"
        [ -f "$dir/done.json" ] && continue
        mkdir -p "$dir"
        "$exe" rlhf --preset paper --env half-cheetah --method "$method" --seed "$seed" --steps $STEPS \
          --sim "$SIM" --print-config > "$dir/config.toml.tmp"
        mv "$dir/config.toml.tmp" "$dir/config.toml"
        printf 'id = "%s"\nkind = "rlhf"\ndir = "%s"\n' "$SIM/$name" "$dir" > "$dir/job.toml"
      done
    done
    echo "staged under $root"
    ;;
  run)
    specs=("$root"/*/job.toml)
    [ ${#specs[@]} -eq 0 ] || nice -n "${NICE:-10}" "$exe" job --parallel "${JOBS:-2}" "${specs[@]}"
    ;;
  status)
    echo "$SIM: $(find "$root" -mindepth 2 -maxdepth 2 -name done.json | wc -l) of $(find "$root" -mindepth 2 -maxdepth 2 -name job.toml | wc -l) done"
    ;;
esac
