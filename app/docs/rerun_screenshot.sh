#!/usr/bin/env bash
# Screenshots a recording in the Rerun web viewer, served on 127.0.0.1 and
# shot in headless Chromium (the native viewer draws black under Xvfb).
#   bash app/docs/rerun_screenshot.sh FILE.rrd OUT.png [SECONDS]
# Needs the viewer (bash tests/install_rerun.sh) and Debian's chromium.
set -euo pipefail
rrd=$1 out=$2 wait_s=${3:-45}
bin=$(bash "$(dirname "$0")/../../tests/install_rerun.sh")
tmp=$(mktemp -d)
trap 'kill -- -$viewer 2>/dev/null || true; rm -rf "$tmp"' EXIT
# The viewer writes its config and analytics under XDG folders: keep them out of ~.
XDG_CONFIG_HOME=$tmp XDG_DATA_HOME=$tmp setsid "$bin/rerun" --serve-web --bind 127.0.0.1 \
  --web-viewer-port 9090 --port 9877 --renderer webgl "$rrd" >"$tmp/viewer.log" 2>&1 &
viewer=$!
for _ in $(seq 60); do
  curl -s -o /dev/null http://127.0.0.1:9090/ && break
  sleep 1
done
"$bin/pip" install --quiet --disable-pip-version-check websocket-client >&2
"$bin/python" "$(dirname "$0")/cdp_screenshot.py" \
  "http://127.0.0.1:9090/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A9877%2Fproxy" "$out" "$wait_s" 1600 1000
echo "$out"
