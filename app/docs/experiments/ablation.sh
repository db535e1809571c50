#!/usr/bin/env bash
# The paper's ablation on the sample scenes: every objective, seeds 0 to 2
# (or those given), both budgets, trained with sample_scenes/train.toml;
# scored on the sample eval scenes and on a validation set of other worlds.
#
#   bash app/docs/experiments/ablation.sh OUT [SEED...]
set -euo pipefail
cd "$(dirname "$0")/../../.."
out=${1:?usage: ablation.sh OUT [SEED...]}
shift
bin=${TRAVLAB:-target/release/travlab}
val="$out/validation"
if [ ! -f "$val/scenes.toml" ]; then
  "$bin" synth --out "$val" --seed 2 --points 80000 --query 1 --support 1 --eval 4 >/dev/null
fi
bash app/docs/experiments/runs.sh "$out" sample_scenes sample_scenes/train.toml \
  eval=sample_scenes validation="$val" -- "$@"
python3 app/docs/experiments/ablation_table.py "$out/results.jsonl"
