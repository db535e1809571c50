#!/usr/bin/env bash
# Serves web/dist/ (bash web/build.sh builds it) on 127.0.0.1:PORT (8080).
set -euo pipefail
cd "$(dirname "$0")/dist" 2>/dev/null || { echo "no web/dist: run bash web/build.sh first" >&2; exit 1; }
PORT="${1:-8080}"
echo "travlab: http://127.0.0.1:$PORT/" >&2
exec python3 -m http.server "$PORT" --bind 127.0.0.1
