#!/usr/bin/env bash
# Installs other writers of the formats travlab reads (laspy with its LAZ
# backend lazrs, and pypcd4) into a virtual environment outside the clone,
# so the format tests can check travlab against files they write. Prints
# the venv's bin folder.
set -euo pipefail
venv="${TRAVLAB_FORMATS_VENV:-$HOME/.cache/travlab-formats-venv}"
if ! "$venv/bin/python" -c "import laspy, lazrs, pypcd4" 2>/dev/null; then
  echo "installing laspy, lazrs and pypcd4 into $venv" >&2
  python3 -m venv "$venv" >&2
  "$venv/bin/pip" install --quiet --disable-pip-version-check \
    "laspy==2.7.0" "lazrs==0.8.2" "pypcd4==1.5.1" >&2
fi
echo "$venv/bin"
