"""Writes LAS, LAZ and PCD files with laspy and pypcd4 (other writers than
travlab's), and the values they hold as JSON, for the format tests.

    python other_writers.py OUT_DIR
"""
import json
import sys
from pathlib import Path

import laspy
import numpy as np
from pypcd4 import Encoding, PointCloud

out = Path(sys.argv[1])
out.mkdir(parents=True, exist_ok=True)
rng = np.random.default_rng(7)
n = 1000
# Georeferenced, as survey data is: UTM metres at centimetre scale.
xyz = np.column_stack([
    352_000 + rng.uniform(0, 50, n),
    5_600_000 + rng.uniform(0, 50, n),
    100 + rng.uniform(0, 5, n),
]).round(2)
intensity = rng.integers(0, 65536, n, dtype=np.uint16)
classes = rng.choice(np.array([1, 2, 5, 6, 7], dtype=np.uint8), n)
expected = {}

for name, version, fmt in [("laspy_12.las", "1.2", 3), ("laspy_14.laz", "1.4", 6)]:
    header = laspy.LasHeader(point_format=fmt, version=version)
    header.scales = np.array([0.01, 0.01, 0.01])
    header.offsets = np.array([352_000.0, 5_600_000.0, 0.0])
    las = laspy.LasData(header)
    las.x, las.y, las.z = xyz[:, 0], xyz[:, 1], xyz[:, 2]
    las.intensity = intensity
    las.classification = classes
    las.write(out / name)
    expected[name] = {
        "xyz": xyz.tolist(),
        "intensity": (intensity / 65535.0).tolist(),
        "class": classes.tolist(),
    }

# PCL-style PCD: float coordinates near the origin, intensity, a label
# field of travlab's labels, in each of PCD's three encodings.
local = rng.uniform(-20, 20, (n, 3)).astype(np.float32)
pcd_intensity = rng.uniform(0, 255, n).astype(np.float32)
labels = rng.integers(0, 3, n).astype(np.uint32)
points = np.column_stack([local, pcd_intensity, labels])
for encoding in [Encoding.ASCII, Encoding.BINARY, Encoding.BINARY_COMPRESSED]:
    name = f"pypcd4_{encoding.value}.pcd"
    PointCloud.from_xyzil_points(points).save(out / name, encoding=encoding)
    expected[name] = {
        "xyz": local.astype(np.float64).tolist(),
        "intensity": pcd_intensity.astype(np.float64).tolist(),
        "label": labels.tolist(),
    }

(out / "expected.json").write_text(json.dumps(expected))
