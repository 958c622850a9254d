#!/usr/bin/env bash
# Issue 13's runs: the learned-reward offset on Hopper, the authors' loop against the port's
# original one, and the remedies beyond the paper. Idempotent: a run whose policy.json exists is
# skipped, one with a checkpoint resumes. Two runs at a time (the machine's two cores).
#
#   bash benches/loop_study.sh [ADAPREF_BINARY] [ROOT]      (default: target/release/adapref, data/loop)
#
# Sets under ROOT:
#   offset/hopper-c<c>-s<seed>        PPO on the true reward minus c per step, 300k steps
#   order/<env>-<loss>-<loop>-s<seed> the paper preset, 1M steps; loop = authors (lagged,
#                                     sampled, buffer) or port (fresh, clipped, env)
#   remedy/hopper-<loss>-<remedy>-s<seed>  the authors' loop plus a remedy, 500k steps
set -euo pipefail
BIN=${1:-target/release/adapref}
ROOT=${2:-data/loop}
JOBS=$(mktemp)
job() { # dir, command...
  local dir=$1; shift
  [ -f "$dir/policy.json" ] && return 0
  local resume=""
  [ -f "$dir/checkpoint.json" ] && resume="--resume"
  echo "mkdir -p $dir && $* --out $dir $resume > $dir.log 2>&1 && echo done $dir" >> "$JOBS"
}
for c in 0 0.5 1 1.5; do
  for s in 0 1; do
    job "$ROOT/offset/hopper-c$c-s$s" "$BIN" ppo --env hopper --steps 300000 --seed $s --reward-offset $c
  done
done
authors="--relabel lagged --action-input sampled --label-reward buffer"
port="--relabel fresh --action-input clipped --label-reward env"
for env in hopper half-cheetah; do
  for s in 0 1 2; do
    for m in pref ada-pref; do
      job "$ROOT/order/$env-$m-authors-s$s" "$BIN" rlhf --preset paper --env $env --method $m --seed $s --steps 1000000 $authors
      job "$ROOT/order/$env-$m-port-s$s" "$BIN" rlhf --preset paper --env $env --method $m --seed $s --steps 1000000 $port
    done
  done
done
for s in 0 1 2; do
  for m in pref ada-pref; do
    job "$ROOT/remedy/hopper-$m-fixed-horizon-s$s" "$BIN" rlhf --preset paper --env hopper --method $m --seed $s --steps 500000 --fixed-horizon
    job "$ROOT/remedy/hopper-$m-standardize-s$s" "$BIN" rlhf --preset paper --env hopper --method $m --seed $s --steps 500000 --transform standardize
    job "$ROOT/remedy/hopper-$m-shift-s$s" "$BIN" rlhf --preset paper --env hopper --method $m --seed $s --steps 500000 --transform shift-live-nonnegative
  done
done
echo "$(wc -l < "$JOBS") runs to do"
xargs -P 2 -I{} bash -c {} < "$JOBS"
rm -f "$JOBS"
