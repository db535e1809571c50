"""The other writers' speed on the files `travlab bench io` times: laspy
(with lazrs) reading and writing LAS 1.4 and LAZ, pypcd4 reading and
writing binary PCD, 4,000,000 points of x, y, z, intensity and a label.

    bash tests/install_formats.sh   # prints the venv's bin folder
    ~/.cache/travlab-formats-venv/bin/python app/docs/bench_formats.py [POINTS]
"""
import sys
import tempfile
import time
from pathlib import Path

import laspy
import numpy as np
from pypcd4 import Encoding, PointCloud

n = int(sys.argv[1]) if len(sys.argv) > 1 else 4_000_000
rng = np.random.default_rng(1)
xyz = rng.uniform(0, 100, (n, 3))
intensity = rng.uniform(0, 1, n).astype(np.float32)
label = rng.integers(0, 3, n).astype(np.uint8)


def median(f, repeat=3):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return sorted(times)[len(times) // 2]


rows = []
with tempfile.TemporaryDirectory() as d:
    for ext in ["las", "laz"]:
        path = Path(d) / f"bench.{ext}"

        def write():
            h = laspy.LasHeader(point_format=6, version="1.4")
            h.scales = np.array([0.001] * 3)
            las = laspy.LasData(h)
            las.x, las.y, las.z = xyz[:, 0], xyz[:, 1], xyz[:, 2]
            las.intensity = (intensity * 65535).astype(np.uint16)
            las.classification = label
            las.write(path)

        rows.append((f"laspy {ext.upper()} write", median(write)))
        rows.append((f"laspy {ext.upper()} read", median(lambda: laspy.read(path).xyz)))
    path = Path(d) / "bench.pcd"
    fields = ("x", "y", "z", "intensity", "label")
    types = (np.float32, np.float32, np.float32, np.float32, np.uint8)
    arrays = [xyz[:, 0].astype(np.float32), xyz[:, 1].astype(np.float32),
              xyz[:, 2].astype(np.float32), intensity, label]

    def write_pcd():
        PointCloud.from_points(arrays, fields, types).save(path, encoding=Encoding.BINARY)

    rows.append(("pypcd4 PCD write (binary)", median(write_pcd)))
    rows.append(("pypcd4 PCD read (binary)", median(lambda: PointCloud.from_path(path).numpy())))

print(f"{n} points, median of 3 runs")
for what, secs in rows:
    print(f"{what:<30} {secs:>8.3f} s {n / secs / 1e6:>8.1f} M points/s")
