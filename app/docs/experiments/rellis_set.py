"""RELLIS-3D frame 000001 as a scene set for `travlab simulate`: its
no-returns (points at the sensor's origin) dropped, its class map named.

python3 app/docs/experiments/rellis_set.py [REAL_SCANS] OUT
"""

import os
import struct
import sys

args = sys.argv[1:]
if len(args) not in (1, 2):
    sys.exit(__doc__)
src = os.path.join(args[0] if len(args) == 2 else "../shared/real_scans", "rellis3d")
out = args[-1]
points = open(os.path.join(src, "velodyne", "000001.bin"), "rb").read()
labels = open(os.path.join(src, "labels", "000001.label"), "rb").read()
kept_points, kept_labels = bytearray(), bytearray()
for i in range(len(points) // 16):
    if struct.unpack_from("<3f", points, 16 * i) != (0.0, 0.0, 0.0):
        kept_points += points[16 * i : 16 * i + 16]
        kept_labels += labels[4 * i : 4 * i + 4]
for folder in ("velodyne", "labels"):
    os.makedirs(os.path.join(out, folder), exist_ok=True)
open(os.path.join(out, "velodyne", "000001.bin"), "wb").write(kept_points)
open(os.path.join(out, "labels", "000001.label"), "wb").write(kept_labels)
# RELLIS-3D's ids (../shared/real_scans/README.md): dirt, grass, asphalt,
# concrete, puddle and mud traversable; dirt, asphalt and concrete the
# drivable ground a query scene's positives are.
open(os.path.join(out, "scenes.toml"), "w").write(
    """# RELLIS-3D frame 000001 without its no-returns, for travlab simulate
eval = ["velodyne/000001.bin"]

[class_map]
positive = [1, 3, 10, 23, 31, 33]
ignore = [0]
query_positive = [1, 10, 23]
"""
)
print(f"{out}: {len(kept_points) // 16} of {len(points) // 16} points")
