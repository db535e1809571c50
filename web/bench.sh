#!/usr/bin/env bash
# The web build's figures (README, Speed): the sample's load, inference and
# fine-tune step come from the web test (tests/web/run.sh); this adds scenes
# of 0.25 to 4M points, written by `travlab synth` into web/dist/bench/, and
# measures load to first draw, frames while orbiting and the brush in
# headless Chromium. bash web/bench.sh [POINTS...]  (needs web/dist and a built travlab)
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
python3 -m http.server "$port" --bind 127.0.0.1 --directory web/dist >/dev/null 2>&1 &
server=$!
trap 'kill $server 2>/dev/null || true' EXIT
sleep 1
node tests/web/bench.cjs "http://127.0.0.1:$port/" "${scenes[@]}"
