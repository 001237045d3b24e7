#!/usr/bin/env python3
"""The heavy scene of the benches: one height-field mesh of about N triangles, given as the OBJ
text of a JSON mesh (no normals), under one point light. 1M triangles at 1920x1080 make
37.6 MB of JSON: the scene of issue 20 (docs/distributed.md, "Heavy scenes").

    bench/heavy_scene.py [--triangles 1000000] [--size 1920x1080] OUT.json
"""

import argparse
import json
import math


def terrain_cells(n, size, phase=0.0, samples=1):
    """The scene's JSON text, encoded: an n x n grid of cells, two triangles a cell, its
    height field shifted by `phase` (another phase, other bytes)."""
    lines = []
    for j in range(n + 1):
        for i in range(n + 1):
            x, z = i / n * 10 - 5, j / n * 10 - 5
            y = 0.4 * math.sin(3 * x + phase) * math.cos(2 * z)
            lines.append(f"v {x:.5f} {y:.5f} {z:.5f}")
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i + 1
            b, c, d = a + 1, a + n + 1, a + n + 2
            lines.append(f"f {a} {b} {d}")
            lines.append(f"f {a} {d} {c}")
    width, height = size
    scene = {"image": {"width": width, "height": height}}
    if samples != 1:
        scene["render"] = {"samples": samples}
    scene.update({
        "camera": {"position": [0, 6, -9], "look_at": [0, 0, 0], "fov": 50},
        "lights": [{"type": "point", "position": [-4, 8, -4]}],
        "objects": [{"type": "mesh", "obj": "\n".join(lines) + "\n"}],
    })
    return json.dumps(scene).encode()


def terrain(triangles, size):
    """The scene of about `triangles` triangles at size (width, height)."""
    return terrain_cells(max(2, int(math.sqrt(triangles / 2))), size)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out")
    parser.add_argument("--triangles", type=int, default=1_000_000)
    parser.add_argument("--size", default="1920x1080")
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))
    with open(args.out, "wb") as f:
        f.write(terrain(args.triangles, size))


if __name__ == "__main__":
    main()
