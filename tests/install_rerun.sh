#!/usr/bin/env bash
# Installs the Rerun viewer and its Python reader (rerun-sdk, the version of
# the rerun crate) into a virtual environment outside the clone, so the
# recording tests can read .rrd files back. Prints the venv's bin folder.
set -euo pipefail
version=0.36.3
venv="${TRAVLAB_RERUN_VENV:-$HOME/.cache/travlab-rerun-venv}"
if ! "$venv/bin/python" -c "import rerun, sys; sys.exit(rerun.__version__ != '$version')" 2>/dev/null; then
  echo "installing rerun-sdk==$version into $venv" >&2
  python3 -m venv "$venv" >&2
  "$venv/bin/pip" install --quiet --disable-pip-version-check "rerun-sdk==$version" >&2
fi
echo "$venv/bin"
