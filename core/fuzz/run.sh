#!/usr/bin/env bash
# Runs each fuzz target for a bounded time (default 60 s each).
# Usage: core/fuzz/run.sh [SECONDS]   (needs the nightly toolchain and cargo-fuzz;
# installs cargo-fuzz if missing). Seeds the PLY corpus with real files.
set -euo pipefail
secs=${1:-60}
here=$(cd "$(dirname "$0")" && pwd)
cd "$here"
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
mkdir -p corpus/ply_read corpus/kitti_read
# Seeds: small real-shaped PLY files (binary and ASCII) and a SemanticKITTI scan prefix.
printf 'ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty uchar label\nproperty float traversability\nend_header\n1 2 3 1 0.5\n4 5 6 2 nan\n' > corpus/ply_read/ascii.ply
python3 - <<'PY'
import struct
hdr = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty float intensity\nproperty uchar label\nend_header\n"
rows = b"".join(struct.pack("<ffffB", i, 2 * i, 0.5, 0.1, i % 3) for i in range(3))
open("corpus/ply_read/binary.ply", "wb").write(hdr + rows)
hdr = b"ply\nformat binary_big_endian 1.0\nelement vertex 2\nproperty double x\nproperty double y\nproperty double z\nproperty ushort class\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
rows = b"".join(struct.pack(">dddH", 352000.0 + i, 5.6e6, 100.0, 40) for i in range(2)) + struct.pack(">Biii", 3, 0, 1, 0)
open("corpus/ply_read/big.ply", "wb").write(hdr + rows)
PY
scan="$here/../../../shared/real_scans/semantickitti/sequences/00"
if [ -f "$scan/velodyne/000000.bin" ]; then
  { printf '\x80'; head -c 1600 "$scan/velodyne/000000.bin"; head -c 400 "$scan/labels/000000.label"; } > corpus/kitti_read/real
fi
status=0
for target in ply_read kitti_read; do
  echo "== fuzzing $target for ${secs}s"
  if ! cargo +nightly fuzz run "$target" "corpus/$target" -- -max_total_time="$secs" -rss_limit_mb=4096 2>&1 | tail -n 4; then
    status=1
  fi
  if [ -d "artifacts/$target" ] && [ -n "$(ls -A "artifacts/$target" 2>/dev/null)" ]; then
    echo "!! $target found crashes: $(ls "artifacts/$target")"
    status=1
  fi
done
exit $status
