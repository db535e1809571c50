#!/usr/bin/env bash
# Serves web/dist/ (bash web/build.sh builds it) on 127.0.0.1:PORT (8080),
# cross-origin isolated so that jobs run on every core (web/serve.py; its
# --plain serves without the headers, on one thread).
set -euo pipefail
cd "$(dirname "$0")/.."
[ -d web/dist ] || { echo "no web/dist: run bash web/build.sh first" >&2; exit 1; }
exec python3 web/serve.py --dir web/dist "$@"
