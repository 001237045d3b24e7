#!/usr/bin/env python3
"""Checks compare.py's docs output on made-up results: the tables land between the markers,
the text around them is kept, and writing twice gives the same file."""
import os
import re
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare  # noqa: E402

ROWS = [
    {"comparison": "povray", "scene": "whitted", "size": "1920x1080", "threads": 1,
     "tessera_s": 0.516, "rays": 8180000, "rays_per_s": 15.9e6, "tessera_wall_s": 0.61,
     "peer": "POV-Ray 3.7", "peer_s": 1.50, "peer_wall_s": 2.1, "ratio": 0.344,
     "sky_agreement": 0.9981},
    {"comparison": "povray", "scene": "whitted", "size": "1920x1080", "threads": 2,
     "tessera_s": 0.266, "rays": 8180000, "rays_per_s": 30.8e6, "tessera_wall_s": 0.37,
     "peer": "POV-Ray 3.7", "peer_s": 0.831, "peer_wall_s": 1.79, "ratio": 0.32},
    {"comparison": "povray", "scene": "terrain 1000000 triangles", "size": "1920x1080",
     "threads": 1, "tessera_s": 0.64, "rays": 3510000, "rays_per_s": 5.5e6, "build_s": 0.3,
     "peak_rss_mb": 400, "peer": "POV-Ray 3.7", "peer_s": 3.04, "peer_wall_s": 3.5,
     "ratio": 0.21},
    {"comparison": "embree", "scene": "terrain 1000 triangles", "size": "1920x1080", "threads": 1,
     "tessera_s": 0.210, "peer": "Embree 3 (1 ray)", "peer_s": 0.235, "ratio": 0.89,
     "peer16_s": 0.112, "ratio16": 1.87, "rays": 3500000, "rays_per_s": 1.6e7, "build_s": 0.0003,
     "peer_build_s": 0.001, "build_ratio": 0.28, "bytes_per_triangle": 57,
     "peer_bytes_per_triangle": 92, "peak_rss_mb": 50, "hit_mismatch": 3,
     "occlusion_mismatch": 11},
    {"comparison": "embree", "scene": "terrain 1000 triangles", "size": "1920x1080", "threads": 2,
     "tessera_s": 0.105, "peer": "Embree 3 (1 ray)", "peer_s": 0.118, "ratio": 0.89,
     "peer16_s": 0.057, "ratio16": 1.83, "rays": 3500000, "rays_per_s": 3.3e7, "build_s": 0.0003,
     "peer_build_s": 0.001, "build_ratio": 0.28, "bytes_per_triangle": 57,
     "peer_bytes_per_triangle": 92, "peak_rss_mb": 50, "hit_mismatch": 3,
     "occlusion_mismatch": 11},
    {"comparison": "spd", "scene": "balls", "size": "513x513", "threads": 1, "tessera_s": 0.21,
     "tessera_wall_s": 0.3, "rays": 1400000, "rays_per_s": 6.7e6,
     "counts": (263169, 175057, 0, 954111), "published": (263169, 175095, 0, 954368),
     "count_error": 0.00027},
    {"comparison": "png", "scene": "whitted", "size": "1920x1080", "threads": 1,
     "tessera_s": 0.0183, "trace_s": 0.379, "share": 0.048},
    {"comparison": "growth", "scene": "time per ray 1000 -> 1000000", "size": "1920x1080",
     "threads": 1, "tessera_s": 1e-7, "ratio": 1.76, "peer_s": 1e-7,
     "note": "embree's own growth 1.88"},
    {"comparison": "growth", "scene": "build / (n log2 n) at 1000000", "size": "1920x1080",
     "threads": 1, "tessera_s": 0.344, "ratio": 17.26, "note": "ns per n log2 n"},
]
STAMP = {"date": "2026-12-20", "machine": "AMD EPYC (family 26, AVX-512), 2 cores",
         "system": "Debian GNU/Linux 12", "compiler": "GCC 12",
         "build": "the profile-guided release build of scripts/build-release.sh",
         "commit": "d79126b"}


def main():
    block = compare.docs_block(ROWS, ["povray is not installed"], STAMP)
    for want in ("2026-12-20", "AMD EPYC (family 26, AVX-512), 2 cores", "commit `d79126b`",
                 "| whitted.json | 2 | 0.266 s | 0.831 s | **0.32** | 8.18 M | 30.8 M |",
                 "| whitted.json | 1 | 0.516 s | 1.50 s | 0.34 |",
                 "| terrain of 1M triangles (mesh.pov) | 1 | 0.640 s | 3.04 s | 0.21 |",
                 "| 1 k | 1 | 0.210 s | 0.235 s | **0.89** | 0.112 s | 1.87 | 0.000300 s (0.28x) "
                 "| 57 / 92 |",
                 "| 1 k | 2 | 0.105 s | 0.118 s | **0.89** | 0.057 s | 1.83 |  |  |",
                 "at most 3 of 2,073,600 primary rays; shadow answers on 11 to 11 of about 1.43 M",
                 "Time per ray from 1k to 1M triangles: 1.76x (Embree's own growth 1.88x).",
                 "Build: 17.3 to 17.3 ns per n log2 n", "`povray` 1.79 s", "99.8%",
                 "| 1 | 18.3 ms | 0.379 s | 4.8% |", "| balls | 1 | 0.210 s | 1.40 M | 0.0% |",
                 "| balls | published | 263,169 | 175,095 | 0 | 954,368 |",
                 "| | Tessera | 263,169 | 175,057 | 0 | 954,111 |",
                 "Note: povray is not installed."):
        assert want in block, f"missing from the block: {want!r}\n{block}"
    # Every table row has as many cells as its header.
    cells = None
    for line in block.splitlines():
        if line.startswith("|"):
            n = line.count("|")
            cells = n if cells is None else cells
            assert n == cells, f"{line!r}: {n - 1} cells, the header has {cells - 1}"
        else:
            cells = None

    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "performance.md")
        before, after = "# Performance\n\nintro\n\n", "\n\nthe rest, kept.\n"
        with open(path, "w") as f:
            f.write(before + compare.DOCS_BEGIN + "\nold figures\n" + compare.DOCS_END + after)
        compare.write_docs(path, block)
        first = open(path).read()
        compare.write_docs(path, block)
        assert open(path).read() == first, "writing twice changed the file"
        assert first == before + compare.DOCS_BEGIN + "\n" + block + compare.DOCS_END + after
        assert "old figures" not in first
        with open(path, "w") as f:
            f.write("no markers\n")
        try:
            compare.write_docs(path, block)
            raise AssertionError("a file without markers was written")
        except SystemExit as e:
            assert "compare.py:begin" in str(e)
        assert open(path).read() == "no markers\n"

    stamp = compare.machine_stamp("a build")
    assert re.fullmatch(r"\d{4}-\d\d-\d\d", stamp["date"]), stamp
    assert re.fullmatch(r"[0-9a-f]{7,}(-dirty)?|unknown commit", stamp["commit"]), stamp
    assert stamp["machine"].endswith(f"{os.cpu_count()} cores"), stamp
    print("compare.py docs output: ok;", stamp)
    return 0


if __name__ == "__main__":
    sys.exit(main())
