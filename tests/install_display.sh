#!/usr/bin/env bash
# Installs what the screenshot test needs: a virtual X display (Xvfb), Mesa's
# software OpenGL, and ImageMagick to take and read the screenshot.
set -euo pipefail
need=()
command -v xvfb-run >/dev/null || need+=(xvfb xauth)
command -v import >/dev/null || need+=(imagemagick)
[ -e /usr/lib/x86_64-linux-gnu/dri/swrast_dri.so ] || [ -e /usr/lib/x86_64-linux-gnu/libGLX_mesa.so.0 ] || need+=(libgl1-mesa-dri)
ldconfig -p | grep -q libEGL.so.1 || need+=(libegl1)
ldconfig -p | grep -q libxkbcommon-x11.so.0 || need+=(libxkbcommon-x11-0)
ldconfig -p | grep -q libXcursor.so.1 || need+=(libxcursor1)
ldconfig -p | grep -q libXrandr.so.2 || need+=(libxrandr2)
ldconfig -p | grep -q libXi.so.6 || need+=(libxi6)
if [ ${#need[@]} -eq 0 ]; then
  exit 0
fi
echo "installing: ${need[*]}" >&2
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq >&2
$sudo apt-get install -y -qq --no-install-recommends "${need[@]}" libgl1-mesa-dri >&2
