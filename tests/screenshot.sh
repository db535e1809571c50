#!/usr/bin/env bash
# Starts the app under a virtual display on a sample scene and takes a
# screenshot of the whole screen, once the labelled points are drawn.
#
#   bash tests/screenshot.sh [TRAVLAB] [OUT.png] [SCENE]
#
# defaults: target/debug/travlab, screenshot.png,
# sample_scenes/support/support_000.ply (a labelled support scene).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="$(realpath "${1:-$root/target/debug/travlab}")"
out="$(realpath -m "${2:-screenshot.png}")"
scene="$(realpath "${3:-$root/sample_scenes/support/support_000.ply}")"
bash "$root/tests/install_display.sh"
[ -x "$bin" ] || { echo "no travlab binary at $bin" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# The app's own state stays out of the user's home.
export XDG_CONFIG_HOME="$work" XDG_DATA_HOME="$work" HOME="$work"
export BIN="$bin" OUT="$out" SCENE="$scene" WORK="$work"
xvfb-run -a -s '-screen 0 1280x800x24' bash -c '
  "$BIN" "$SCENE" >"$WORK/app.log" 2>&1 &
  app=$!
  ready=0
  for _ in $(seq 1 120); do
    sleep 0.5
    kill -0 $app 2>/dev/null || break
    import -window root "$WORK/probe.png" 2>/dev/null || continue
    # Ready once points in the positive label colour are on screen.
    green=$(convert "$WORK/probe.png" -fill black +opaque "rgb(40,200,90)" -fill white -opaque "rgb(40,200,90)" -format "%[fx:mean]" info: 2>/dev/null || echo 0)
    if awk -v g="$green" "BEGIN { exit !(g > 0.0005) }"; then ready=1; break; fi
  done
  sleep 1
  import -window root "$OUT"
  kill $app 2>/dev/null || true
  wait $app 2>/dev/null || true
  if [ $ready -ne 1 ]; then echo "the app did not draw the scene; its log:" >&2; cat "$WORK/app.log" >&2; exit 1; fi
'
echo "$out"
