#!/usr/bin/env python3
"""Writes a binary PLY of N points (a gently rolling 2000 x 2000 grid at
5 cm, x y z as float), fast, for the web test's big-scene autosave.

    python3 tests/web/big_scene.py OUT.ply [N]
"""
import array
import math
import sys

out = sys.argv[1]
n = int(sys.argv[2]) if len(sys.argv) > 2 else 4_000_000
side = math.isqrt(n - 1) + 1
xyz = array.array("f")
for i in range(n):
    x, y = (i % side) * 0.05, (i // side) * 0.05
    xyz.extend((x, y, 0.3 * math.sin(x * 0.2) * math.cos(y * 0.15)))
if sys.byteorder != "little":
    xyz.byteswap()
with open(out, "wb") as f:
    f.write(
        (
            "ply\nformat binary_little_endian 1.0\n"
            f"element vertex {n}\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
        ).encode()
    )
    xyz.tofile(f)
