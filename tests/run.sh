#!/usr/bin/env bash
# The test command: installs the virtual display the screenshot test uses,
# the Rerun SDK the recording tests read .rrd files with and the other
# writers the format tests compare against, builds the
# travlab binary the end-to-end tests drive, then runs every test of the
# workspace, then the web build's test in headless Chromium.
set -euo pipefail
cd "$(dirname "$0")/.."
# The screenshot test needs a virtual display: installed when missing.
bash tests/install_display.sh
# The recording tests read .rrd back with rerun-sdk (a venv under ~/.cache).
bash tests/install_rerun.sh >/dev/null
# The format tests read files laspy and pypcd4 write (a venv under ~/.cache).
bash tests/install_formats.sh >/dev/null
cargo build -p travlab-app --bin travlab
cargo test --workspace
# The web build, served and driven in headless Chromium (installs chromium,
# wasm-bindgen-cli, binaryen and playwright-core when missing).
bash tests/web/run.sh
