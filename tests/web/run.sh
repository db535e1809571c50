#!/usr/bin/env bash
# The web build's test: builds web/dist (bash web/build.sh, which installs
# its tools and Chromium), serves it on 127.0.0.1 cross-origin isolated
# (web/serve.py) and once more without the headers, drives headless
# Chromium through it (tests/web/drive.cjs: load, strokes, reload and
# recover, download, inference, fine-tune, download the model;
# tests/web/folders.cjs: a scene set picked as a folder, a folder of scans
# dropped and walked; tests/web/store.cjs: a 4M-point scene's labels
# autosaved to IndexedDB and recovered, a full store refusing one;
# tests/web/threads.cjs: the worker on every core where isolated and on one
# where not, a corrupt LAZ dropped on labelled work) and
# checks the screenshot is not blank. Figures and the screenshot go to OUT_DIR
# (target/web-test).
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT="${1:-${CARGO_TARGET_DIR:-target}/web-test}"
mkdir -p "$OUT"
export TRAVLAB_TOOLS
TRAVLAB_TOOLS=$(bash web/install_tools.sh --test)
bash web/build.sh
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
port=$(free_port)
plain=$(free_port)
python3 web/serve.py --dir web/dist "$port" >"$OUT/server.log" 2>&1 &
server=$!
python3 web/serve.py --plain --dir web/dist "$plain" >"$OUT/server-plain.log" 2>&1 &
server_plain=$!
trap 'kill $server $server_plain 2>/dev/null || true' EXIT
for p in "$port" "$plain"; do
  for _ in $(seq 50); do
    curl -sf "http://127.0.0.1:$p/index.html" >/dev/null && break
    sleep 0.1
  done
done
node tests/web/drive.cjs "http://127.0.0.1:$port/?automation" "$OUT"
node tests/web/folders.cjs "http://127.0.0.1:$port/?automation" "$OUT" sample_scenes
mkdir -p web/dist/test
python3 tests/web/big_scene.py web/dist/test/big_4m.ply 4000000
node tests/web/store.cjs "http://127.0.0.1:$port/?automation" "$OUT" test/big_4m.ply
node tests/web/threads.cjs "http://127.0.0.1:$port/?automation" "http://127.0.0.1:$plain/?automation" "$OUT" \
  core/src/io/testdata/laz_chunk_table_corrupt.laz
# Not blank: a drawn scene has many colours and some contrast.
colours=$(convert "$OUT/web.png" -format %k info:)
spread=$(convert "$OUT/web.png" -colorspace gray -format '%[fx:standard_deviation]' info:)
echo "screenshot $OUT/web.png: $colours colours, grey spread $spread"
python3 -c "import sys; sys.exit(0 if $colours > 200 and $spread > 0.03 else 1)" \
  || { echo "the screenshot is blank" >&2; exit 1; }
echo "web test passed: $(cat "$OUT/web-figures.json" | tr -d '\n ' | head -c 600)"
