#!/usr/bin/env bash
# The test command: builds the travlab binary the end-to-end tests drive,
# then runs every test of the workspace.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build -p travlab-app --bin travlab
cargo test --workspace
