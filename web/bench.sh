#!/usr/bin/env bash
# The web build's figures (WEB.md, README): scenes of 0.25 to 4M points,
# written by `travlab synth` into web/dist/bench/, give load to first draw,
# frames while orbiting and the brush in headless Chromium; then the
# worker's compute at 1, 2, ... all cores (`?threads=N`): the model's run
# on the sample and on the 1M-point scene, and a fine-tune step, beside the
# desktop binary's at the same thread counts (RAYON_NUM_THREADS).
# bash web/bench.sh [POINTS...]  (needs web/dist and a built travlab)
set -euo pipefail
cd "$(dirname "$0")/.."
[ -d web/dist ] || { echo "no web/dist: run bash web/build.sh first" >&2; exit 1; }
export TRAVLAB_TOOLS
TRAVLAB_TOOLS=$(bash web/install_tools.sh --test)
T="${CARGO_TARGET_DIR:-target}"
TRAVLAB="${TRAVLAB:-$T/release/travlab}"
[ -x "$TRAVLAB" ] || TRAVLAB="$T/debug/travlab"
sizes=("${@:-250000 500000 1000000 2000000 4000000}")
scenes=()
for n in ${sizes[*]}; do
  f="web/dist/bench/scene_$n.ply"
  if [ ! -f "$f" ]; then
    "$TRAVLAB" synth --out "web/dist/bench/set_$n" --points "$n" --query 1 --support 1 --eval 0 >/dev/null
    mv "web/dist/bench/set_$n/support/support_000.ply" "$f"
    rm -rf "web/dist/bench/set_$n"
  fi
  scenes+=("bench/scene_$n.ply")
done
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
python3 web/serve.py --dir web/dist "$port" >/dev/null 2>&1 &
server=$!
trap 'kill $server 2>/dev/null || true' EXIT
sleep 1
node tests/web/bench.cjs "http://127.0.0.1:$port/" "${scenes[@]}"

threads=$(seq 1 "$(nproc)" | paste -sd' ')
big=web/dist/bench/scene_1000000.ply
[ -f "$big" ] || { "$TRAVLAB" synth --out web/dist/bench/set_big --points 1000000 --query 1 --support 1 --eval 0 >/dev/null \
  && mv web/dist/bench/set_big/support/support_000.ply "$big" && rm -rf web/dist/bench/set_big; }
echo "== the worker's compute at $threads threads (browser)"
node tests/web/bench_compute.cjs "http://127.0.0.1:$port/" "$threads" sample bench/scene_1000000.ply
echo "== the desktop's, the same machine"
out=$(mktemp -d)
for n in $threads; do
  for scene in sample_scenes/support/support_000.ply "$big"; do
    start=$(date +%s.%N)
    RAYON_NUM_THREADS=$n "$TRAVLAB" infer --model sample_scenes/model --out "$out" "$scene" >/dev/null
    echo "{\"what\": \"inference\", \"threads\": $n, \"scene\": \"$scene\", \"seconds\": $(python3 -c "print(round($(date +%s.%N) - $start, 2))")}"
  done
  echo "fine-tune step, $n threads: $(RAYON_NUM_THREADS=$n "$TRAVLAB" bench step --points 8192 2>&1 | grep -m1 -i 'step')"
done
rm -rf "$out"
