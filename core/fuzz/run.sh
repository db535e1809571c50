#!/usr/bin/env bash
# Runs each fuzz target for a bounded time (default 60 s each).
# Usage: core/fuzz/run.sh [SECONDS] [TARGET...]   (needs the nightly toolchain
# and cargo-fuzz; installs cargo-fuzz if missing). Seeds each corpus with
# small real-shaped files (LAS and LAZ written by laspy).
set -euo pipefail
secs=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(ply_read kitti_read pcd_read las_read)
here=$(cd "$(dirname "$0")" && pwd)
cd "$here"
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
mkdir -p corpus/ply_read corpus/kitti_read corpus/pcd_read corpus/las_read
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
pcd_header() { printf '# a comment\nVERSION 0.7\nFIELDS x y z intensity label\nSIZE 4 4 4 4 1\nTYPE F F F F U\nCOUNT 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA %s\n' "$1"; }
{ pcd_header ascii; printf '1 2 3 0.5 1\nnan nan nan 0 0\n'; } > corpus/pcd_read/ascii.pcd
{ pcd_header binary; python3 -c "import struct,sys; sys.stdout.buffer.write(struct.pack('<ffffB',1,2,3,.5,1)+struct.pack('<ffffB',4,5,6,.25,2))"; } > corpus/pcd_read/binary.pcd
bin=$(bash "$here/../../tests/install_formats.sh")
"$bin/python" - "$here/corpus" <<'PY'
import sys, numpy as np, laspy
from pypcd4 import Encoding, PointCloud
out = sys.argv[1]
for name, version, fmt in [("las_read/small.las", "1.2", 1), ("las_read/small.laz", "1.4", 6)]:
    h = laspy.LasHeader(point_format=fmt, version=version)
    h.scales = np.array([0.01] * 3)
    las = laspy.LasData(h)
    las.x, las.y, las.z = [1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]
    las.classification = np.array([1, 2, 6], dtype=np.uint8)
    las.write(f"{out}/{name}")
pts = np.array([[1, 2, 3, 0.5, 1], [4, 5, 6, 0.25, 2]], dtype=np.float32)
PointCloud.from_xyzil_points(pts).save(f"{out}/pcd_read/compressed.pcd", encoding=Encoding.BINARY_COMPRESSED)
PY
scan="$here/../../../shared/real_scans/semantickitti/sequences/00"
if [ -f "$scan/velodyne/000000.bin" ]; then
  { printf '\x80'; head -c 1600 "$scan/velodyne/000000.bin"; head -c 400 "$scan/labels/000000.label"; } > corpus/kitti_read/real
fi
status=0
for target in "${targets[@]}"; do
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
