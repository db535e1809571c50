#!/usr/bin/env bash
# The real-scan validation of real-scan.md: SemanticKITTI scan 000000 (the
# only real scan with ground truth) cut into eight sectors, the even ones
# training and the odd ones scored (fold 0), then the other way round
# (fold 1); every objective, seeds 0 to 2 (or those given), and the
# heuristic. The config: sample_scenes/train.toml with 20 steps an epoch.
#
#   bash app/docs/experiments/real_scans.sh OUT [SEED...]
#   TRAVLAB_REAL_SCANS=DIR   the folder holding semantickitti/ (default ../shared/real_scans)
#   FOLDS="0 1"              the folds; OBJECTIVES and BUDGETS as runs.sh takes them
#   MODE=paper               the paper's protocol instead of strokes: the training
#                            half's first sector the support scene with full labels,
#                            the other three query scenes with road only positive
set -euo pipefail
cd "$(dirname "$0")/../../.."
out=${1:?usage: real_scans.sh OUT [SEED...]}
shift
bin=${TRAVLAB:-target/release/travlab}
scans=${TRAVLAB_REAL_SCANS:-../shared/real_scans}
scan="$scans/semantickitti/sequences/00/velodyne/000000.bin"
mkdir -p "$out"
cfg="$out/real.toml"
{ echo "steps_per_epoch = 20"; grep -v '^steps_per_epoch' sample_scenes/train.toml; } >"$cfg"
for fold in ${FOLDS:-0 1}; do
  mode=${MODE:-strokes}
  split="$out/${MODE:+$MODE-}split$fold"
  if [ ! -f "$split/scenes.toml" ]; then
    cargo run --quiet --release -p travlab-core --example split_scan -- "$scan" "$split" 8 0 "$fold" "$mode" >&2
  fi
  if [ ! -f "$out/heuristic$fold.json" ]; then
    "$bin" eval --scenes "$split" --heuristic --json >"$out/heuristic$fold.json"
  fi
  TAG=${MODE:+$MODE-}fold$fold bash app/docs/experiments/runs.sh "$out" "$split" "$cfg" "split=$split" -- "$@"
done
python3 app/docs/experiments/ablation_table.py "$out/results.jsonl"
