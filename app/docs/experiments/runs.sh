#!/usr/bin/env bash
# Trains each objective and seed on one scene set under a base config,
# under the paper's budget (the warm-up is the first epochs) and at equal
# network steps (the warm-up on top), and scores each model on the named
# scene sets; the bank's health by `travlab inspect` over the training set.
# A finished run is kept and skipped, so the script resumes after an
# interruption; two copies may share OUT (one seed each).
#
#   bash app/docs/experiments/runs.sh OUT SET CONFIG NAME=EVALSET... -- [SEED...]
#   OBJECTIVES="traverse proxy"   the objectives (default: all four)
#   BUDGETS="paper equal"         the budgets (default: both)
#   PROTOCOL=paper|fast           start every run from that protocol (travlab train
#                                 --protocol) instead; the budget is the protocol's
#   EXTRA=FILE                    top-level keys laid over CONFIG (option trials)
#   TAG=name                      a prefix for the runs' names
#
# Appends one object a run to OUT/results.jsonl; ablation_table.py prints it.
set -euo pipefail
cd "$(dirname "$0")/../../.."
out=${1:?usage: runs.sh OUT SET CONFIG NAME=EVALSET... -- [SEED...]}
set_dir=${2:?}
base=${3:?}
shift 3
evals=()
while [ $# -gt 0 ] && [ "$1" != -- ]; do evals+=("$1"); shift; done
[ $# -gt 0 ] && shift
if [ $# -gt 0 ]; then seeds=("$@"); else seeds=(0 1 2); fi
bin=${TRAVLAB:-target/release/travlab}
objectives=${OBJECTIVES:-"supervised proxy traverse-no-reinit traverse"}
budgets=${BUDGETS:-"paper equal"}
protocol=()
if [ -n "${PROTOCOL:-}" ]; then
  budgets=$PROTOCOL
  protocol=(--protocol "$PROTOCOL")
fi
tag=${TAG:+$TAG-}
mkdir -p "$out"
# Top-level keys must come before the base file's first table.
config() {
  local file="$out/${tag}config-$1.toml"
  {
    if [ "$1" = equal ]; then echo "warmup_on_top = true"; fi
    if [ -n "${EXTRA:-}" ]; then grep -v '^\s*#' "$EXTRA"; fi
    cat "$base"
  } >"$file.$$"
  mv "$file.$$" "$file"
  echo "$file"
}
for seed in "${seeds[@]}"; do
  for objective in $objectives; do
    for budget in $budgets; do
      # supervised has no warm-up: one run serves both budgets.
      [ "$objective" = supervised ] && [ "$budget" = equal ] && [[ "$budgets" == *paper* ]] && continue
      name="$tag$objective-$budget-s$seed"
      dir="$out/$name"
      grep -q "\"run\":\"$name\"" "$out/results.jsonl" 2>/dev/null && continue
      cfg=$(config "$budget")
      echo "== $name" >&2
      started=$(date +%s)
      "$bin" train --scenes "$set_dir" --config "$cfg" --objective "$objective" \
        --seed "$seed" --out "$dir" "${protocol[@]}" 2>"$dir.log" || { tail -3 "$dir.log" >&2; exit 1; }
      seconds=$(( $(date +%s) - started ))
      steps=$(sed -n 's/.*(\([0-9]*\) network steps); model.*/\1/p' "$dir.log")
      scores=""
      for e in "${evals[@]}"; do
        scores+="${scores:+,}\"${e%%=*}\":$("$bin" eval --scenes "${e#*=}" --model "$dir" --json)"
      done
      health='null'
      if [ "$objective" != supervised ]; then
        health=$("$bin" inspect --model "$dir" --scenes "$set_dir" --json)
      fi
      printf '{"run":"%s","objective":"%s","budget":"%s","seed":%s,"network_steps":%s,"train_seconds":%s,"scores":{%s},"health":%s}\n' \
        "$name" "$objective" "$budget" "$seed" "${steps:-null}" "$seconds" "$scores" "$health" >>"$out/results.jsonl"
    done
  done
done
