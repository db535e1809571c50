#!/usr/bin/env bash
# The real-scan validation of real-scan.md on the three labelled real scans
# (SemanticKITTI 00/000000 and 07/000964, urban; RELLIS-3D 000001,
# off-road): each cut into eight sectors, the even ones training and the
# odd ones scored (fold 0), then the other way round (fold 1); each
# objective and seed under each protocol, and the heuristic.
#
#   bash app/docs/experiments/real_scans.sh OUT [SEED...]
#   TRAVLAB_REAL_SCANS=DIR   the folder holding semantickitti/ and rellis3d/
#                            (default ../shared/real_scans)
#   SCANS="kitti00 kitti07 rellis"   the scans (default: all three)
#   PROTOCOLS="paper fast"   the training protocols (default: both)
#   FOLDS="0 1"              the folds
#   OBJECTIVES="..."         the objectives (default: supervised traverse)
#   MODE=paper               the paper's roles instead of strokes: the training
#                            half's first sector the support scene with full labels,
#                            the other three query scenes with road only positive
#
# A split holds one query scene, so the paper protocol's epoch (one episode
# per query scene) is one step: its runs take the paper's epoch of 98
# episodes (98 query scenes in the paper), 4,900 steps in all. Patches of
# 4,096 points (a split's query scene holds 38,000 to 63,000) and
# intensity. Cost: a paper-protocol run about 18 minutes on one thread,
# so the 60 of 2 objectives x 5 seeds x 2 folds x 3 scans about 9 hours
# two at a time (a second copy with other seeds may share OUT); the fast
# protocol's about a minute each. A finished run is skipped: the script
# resumes after an interruption.
set -euo pipefail
cd "$(dirname "$0")/../../.."
out=${1:?usage: real_scans.sh OUT [SEED...]}
shift
bin=${TRAVLAB:-target/release/travlab}
scans=${TRAVLAB_REAL_SCANS:-../shared/real_scans}
mkdir -p "$out"
for protocol in ${PROTOCOLS:-paper fast}; do
  cfg="$out/real-$protocol.toml"
  {
    [ "$protocol" = paper ] && echo "steps_per_epoch = 98"
    echo "patch_points = 4096"
    echo "[backbone]"
    echo "input_channels = 4"
  } >"$cfg"
done
for name in ${SCANS:-kitti00 kitti07 rellis}; do
  case $name in
    kitti00) scan="$scans/semantickitti/sequences/00/velodyne/000000.bin"; classes=semantickitti ;;
    kitti07) scan="$scans/semantickitti/sequences/07/velodyne/000964.bin"; classes=semantickitti ;;
    rellis) scan="$scans/rellis3d/velodyne/000001.bin"; classes=rellis3d ;;
    *) echo "unknown scan $name: kitti00, kitti07 or rellis" >&2; exit 2 ;;
  esac
  for fold in ${FOLDS:-0 1}; do
    mode=${MODE:-strokes}
    split="$out/$name-${MODE:+$MODE-}split$fold"
    if [ ! -f "$split/scenes.toml" ]; then
      cargo run --quiet --release -p travlab-core --example split_scan -- \
        "$scan" "$split" 8 0 "$fold" "$mode" "$classes" >&2
    fi
    if [ ! -f "$out/$name-heuristic$fold.json" ]; then
      "$bin" eval --scenes "$split" --heuristic --json >"$out/$name-heuristic$fold.json"
    fi
    for protocol in ${PROTOCOLS:-paper fast}; do
      OBJECTIVES=${OBJECTIVES:-"supervised traverse"} PROTOCOL=$protocol \
        TAG=$name-${MODE:+$MODE-}fold$fold bash app/docs/experiments/runs.sh \
        "$out" "$split" "$out/real-$protocol.toml" "split=$split" -- "$@"
    done
  done
done
python3 app/docs/experiments/ablation_table.py "$out/results.jsonl"
