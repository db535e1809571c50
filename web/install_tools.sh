#!/usr/bin/env bash
# Installs what building and testing the web folder needs, each only when
# missing: the wasm32 target (and, for the threaded worker, the nightly
# toolchain with its wasm32 target and rust-src), wasm-bindgen-cli at the version Cargo.lock
# pins, Binaryen's wasm-opt and playwright-core (npm, under ~/.cache), and
# Debian's chromium for the headless test (`--test`).
set -euo pipefail
cd "$(dirname "$0")/.."
TOOLS="${TRAVLAB_WEB_TOOLS:-$HOME/.cache/travlab-tools}"
mkdir -p "$TOOLS"
rustup target add wasm32-unknown-unknown >/dev/null 2>&1 || rustup target add wasm32-unknown-unknown
if ! rustup toolchain list | grep -q '^nightly'; then
  echo "installing the nightly toolchain (the threaded worker's build)" >&2
  rustup toolchain install nightly --profile minimal >&2
fi
rustup +nightly component list --installed 2>/dev/null | grep -q '^rust-src' \
  || rustup +nightly component add rust-src >&2
rustup +nightly target list --installed 2>/dev/null | grep -q '^wasm32-unknown-unknown' \
  || rustup +nightly target add wasm32-unknown-unknown >&2
want=$(awk '/^name = "wasm-bindgen"$/ {getline; gsub(/version = |"/, ""); print; exit}' Cargo.lock)
have=$("$TOOLS/bin/wasm-bindgen" --version 2>/dev/null | awk '{print $2}' || true)
if [ "$have" != "$want" ]; then
  echo "installing wasm-bindgen-cli $want (about 3 min)" >&2
  cargo install wasm-bindgen-cli --version "$want" --root "$TOOLS" >&2
fi
if [ ! -x "$TOOLS/node_modules/.bin/wasm-opt" ] || { [ "${1:-}" = "--test" ] && [ ! -d "$TOOLS/node_modules/playwright-core" ]; }; then
  echo "installing binaryen and playwright-core (npm)" >&2
  (cd "$TOOLS" && npm install --silent --no-audit --no-fund binaryen@132.0.0 playwright-core@1.66.1 >&2)
fi
if [ "${1:-}" = "--test" ] && ! command -v chromium >/dev/null; then
  echo "installing chromium (Debian)" >&2
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq >&2
  $sudo apt-get install -y -qq --no-install-recommends chromium fonts-dejavu-core >&2
fi
echo "$TOOLS"
