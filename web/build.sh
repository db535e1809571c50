#!/usr/bin/env bash
# Builds the static web folder web/dist/: index.html and worker.js, the
# page's wasm (the GUI) and the worker's (the network, fetched when the
# first job starts) in two builds, one threaded (atomics and shared
# memory: nightly with -Z build-std, for a page served cross-origin
# isolated) and one not, each with its JS glue (wasm-bindgen) and shrunk by
# Binaryen's wasm-opt, and the bundled sample (one support scene drawn at
# load, the model, the query scenes a browser trains on). Installs the
# tools it needs first (web/install_tools.sh). `bash web/serve.sh` serves it.
set -euo pipefail
cd "$(dirname "$0")/.."
TOOLS=$(bash web/install_tools.sh "$@")
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$(pwd)/target}"
DIST=web/dist
TMP="$DIST.tmp"
rm -rf "$TMP" && mkdir -p "$TMP"
for module in page worker; do
  echo "== travlab-web, the $module's module" >&2
  features=(--no-default-features --features "$module")
  cargo build --profile web --target wasm32-unknown-unknown -p travlab-web --lib "${features[@]}" >&2
  "$TOOLS/bin/wasm-bindgen" --target web --no-typescript --out-dir "$TMP" --out-name "travlab_$module" \
    "$CARGO_TARGET_DIR/wasm32-unknown-unknown/web/travlab_web.wasm"
done
# The threaded worker: std rebuilt with atomics, in a target dir of its own
# (other flags, another compiler); memory may grow to wasm32's 4 GiB.
echo "== travlab-web, the worker's threaded module (nightly)" >&2
MT_TARGET="$CARGO_TARGET_DIR/threads"
LINK="--shared-memory --import-memory --max-memory=4294967296 --export=__wasm_init_tls --export=__tls_size --export=__tls_align --export=__tls_base"
RUSTFLAGS="--cfg getrandom_backend=\"wasm_js\" -C target-feature=+simd128,+atomics,+bulk-memory,+mutable-globals $(printf -- ' -C link-arg=%s' $LINK)" \
  CARGO_TARGET_DIR="$MT_TARGET" cargo +nightly build -Z build-std=panic_abort,std --profile web \
  --target wasm32-unknown-unknown -p travlab-web --lib --no-default-features --features threads >&2
"$TOOLS/bin/wasm-bindgen" --target web --no-typescript --out-dir "$TMP" --out-name travlab_worker_mt \
  "$MT_TARGET/wasm32-unknown-unknown/web/travlab_web.wasm"
# The page for size; the worker for speed (-Oz takes it over 10 min).
echo "== wasm-opt, the three modules at once" >&2
pids=()
for module in page worker worker_mt; do
  level=-O2
  [ "$module" = page ] && level=-Oz
  "$TOOLS/node_modules/.bin/wasm-opt" "$level" --enable-simd --enable-bulk-memory --enable-threads \
    --enable-nontrapping-float-to-int --enable-sign-ext --enable-mutable-globals \
    --enable-reference-types --enable-multivalue \
    "$TMP/travlab_${module}_bg.wasm" -o "$TMP/travlab_${module}_bg.wasm" &
  pids+=($!)
done
for pid in "${pids[@]}"; do wait "$pid"; done
cp web/index.html web/worker.js "$TMP/"
# The sample: the first support scene opens at load; the query scenes and
# train.toml are what training in the page learns from.
S=sample_scenes
mkdir -p "$TMP/sample/support" "$TMP/sample/query" "$TMP/sample/sample-model"
cp "$S/support/support_000.ply" "$TMP/sample/support/"
cp "$S"/query/*.ply "$TMP/sample/query/"
cp "$S/model/model.json" "$S/model/model.safetensors" "$TMP/sample/sample-model/"
cp "$S/train.toml" "$TMP/sample/"
query=$(cd "$TMP/sample" && ls query/*.ply | sed 's/.*/"&"/' | paste -sd, -)
cat >"$TMP/sample/index.json" <<JSON
{"open": ["support/support_000.ply"], "model": ["sample-model/model.json", "sample-model/model.safetensors"], "query": [$query], "train_toml": "train.toml"}
JSON
rm -rf "$DIST" && mv "$TMP" "$DIST"
for module in page worker worker_mt; do
  wasm="$DIST/travlab_${module}_bg.wasm"
  echo "web/dist: the $module's wasm is $(stat -c %s "$wasm") bytes, $(gzip -9 -c "$wasm" | wc -c) gzipped" >&2
done
