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
     "peer_rays": 9400000, "per_ray_ratio": 0.395, "sky_agreement": 0.9981},
    {"comparison": "povray", "scene": "whitted", "size": "1920x1080", "threads": 2,
     "tessera_s": 0.266, "rays": 8180000, "rays_per_s": 30.8e6, "tessera_wall_s": 0.37,
     "peer": "POV-Ray 3.7", "peer_s": 0.831, "peer_wall_s": 1.79, "ratio": 0.12,
     "peer_rays": 9400000, "per_ray_ratio": 0.14},
    {"comparison": "povray", "scene": "terrain 1000000 triangles", "size": "1920x1080",
     "threads": 1, "tessera_s": 0.64, "rays": 3510000, "rays_per_s": 5.5e6, "build_s": 0.3,
     "peak_rss_mb": 400, "peer": "POV-Ray 3.7", "peer_s": 3.04, "peer_wall_s": 3.5,
     "ratio": 0.21},
    {"comparison": "embree", "scene": "terrain 1000 triangles", "size": "1920x1080", "threads": 1,
     "tessera_s": 0.210, "peer": "Embree 3 (1 ray)", "peer_s": 0.235, "ratio": 0.89,
     "peer16_s": 0.112, "ratio16": 1.87, "rays": 3500000, "rays_per_s": 1.6e7, "build_s": 0.0003,
     "peer_build_s": 0.001, "build_ratio": 0.28, "bytes_per_triangle": 57,
     "peer_bytes_per_triangle": 92, "peak_rss_mb": 50, "hit_mismatch": 3,
     "occlusion_mismatch": 11,
     "tessera_primary_s": 0.1155, "tessera_shadow_s": 0.0891, "peer1_primary_s": 0.14,
     "peer1_shadow_s": 0.095, "peer16_primary_s": 0.0878, "peer16_shadow_s": 0.0197,
     "ratio16_primary": 1.315, "ratio16_shadow": 4.52, "peer_default_build_s": 0.0005,
     "build_threads_s": 0.0004, "peer_default_build_threads_s": 0.0005,
     "build_default_ratio": 0.8, "world_bytes_per_triangle": 97.5},
    {"comparison": "embree", "scene": "terrain 1000 triangles", "size": "1920x1080", "threads": 2,
     "tessera_s": 0.105, "peer": "Embree 3 (1 ray)", "peer_s": 0.118, "ratio": 0.89,
     "peer16_s": 0.057, "ratio16": 1.83, "rays": 3500000, "rays_per_s": 3.3e7, "build_s": 0.0003,
     "peer_build_s": 0.001, "build_ratio": 0.28, "bytes_per_triangle": 57,
     "peer_bytes_per_triangle": 92, "peak_rss_mb": 50, "hit_mismatch": 3,
     "occlusion_mismatch": 11,
     "tessera_primary_s": 0.058, "tessera_shadow_s": 0.047, "peer1_primary_s": 0.07,
     "peer1_shadow_s": 0.048, "peer16_primary_s": 0.0445, "peer16_shadow_s": 0.0102,
     "ratio16_primary": 1.30, "ratio16_shadow": 4.61, "peer_default_build_s": 0.0005,
     "build_threads_s": 0.0003, "peer_default_build_threads_s": 0.00025,
     "build_default_ratio": 1.2, "world_bytes_per_triangle": 97.5},
    {"comparison": "spd", "scene": "balls", "size": "513x513", "threads": 1, "tessera_s": 0.21,
     "tessera_wall_s": 0.3, "rays": 1400000, "rays_per_s": 6.7e6,
     "counts": (263169, 175057, 0, 954111), "published": (263169, 175095, 0, 954368),
     "count_error": 0.00027},
    {"comparison": "png", "scene": "whitted", "size": "1920x1080", "threads": 1,
     "tessera_s": 0.0183, "trace_s": 0.379, "share": 0.048, "png_bytes": 292011,
     "identical": True, "warm_encode_s": 0.0172, "warm_trace_s": 0.371, "warm_share": 0.046},
    {"comparison": "png", "scene": "whitted", "size": "1920x1080", "threads": 2,
     "tessera_s": 0.0224, "trace_s": 0.191, "share": 0.117, "png_bytes": 292011,
     "identical": True, "warm_encode_s": 0.0114, "warm_trace_s": 0.191, "warm_share": 0.059},
    {"comparison": "memory", "scene": "terrain 3998792 triangles", "size": "1920x1080",
     "threads": 2, "triangles": 3998792, "tessera_s": 0.41, "rays": 3500000, "build_s": 2.2,
     "peak_rss_mb": 772},
    {"comparison": "http", "scene": "POST /v1/render", "size": "32x32", "threads": 0,
     "tessera_s": 0.00085, "library_ms": 1.0, "http_ms": 1.9, "beyond_p50_ms": 0.85,
     "beyond_p90_ms": 1.1},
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
                 "| whitted.json | 2 | 0.266 s | 0.831 s | **0.12** | 8.18 M | 9.40 M | **0.14** "
                 "| 30.8 M |",
                 "| whitted.json | 1 | 0.516 s | 1.50 s | 0.34 | 8.18 M | 9.40 M | 0.40 |",
                 "| terrain of 1M triangles (mesh.pov) | 1 | 0.640 s | 3.04 s | 0.21 | 3.51 M | - "
                 "| - |",
                 "| 1 k | 1 | 0.116 / 0.089 s | 0.088 / 0.020 s | 1.31 | 4.52 | 1.87 | 0.235 s "
                 "| 0.89 |",
                 "| 1 k | 2 | 0.058 / 0.047 s | 0.044 / 0.010 s | 1.30 | 4.61 | 1.83 | 0.118 s "
                 "| 0.89 |",
                 "| 1 k | 1 | 0.000400 s | 0.000500 s | **0.80** | 0.000300 s (0.28x) | 57.0 "
                 "| 40.5 | 92.0 |",
                 "| 1 k | 2 | 0.000300 s | 0.000250 s | 1.20 |  |  |  |  |",
                 "| 1 | primary rays / Embree 16-ray packets | 1.31 | 1.00 | no |",
                 "| 1 | shadow rays / Embree 16-ray packets | 4.61 | 1.00 | no |",
                 "| 2 | build / Embree default, same threads | 1.20 | 1.00 | no |",
                 "| 3 | BVH + triangles, bytes per triangle | 57.0 B | 40.0 B | no |",
                 "| 3 | peak RSS of the 4M-triangle render | 772 MB |  |  |",
                 "| 4 | trace time / POV-Ray's | 0.34 | 0.15 | no |",
                 "| 4 | time per ray / POV-Ray's | 0.40 | 0.15 | no |",
                 "| 5 | PNG encoding / whitted trace, 2 threads, CLI | 11.7% | 10.0% | no |",
                 "| 5 | the same in one process, warm (render_bench) | 5.9% | 10.0% | **yes** |",
                 "| 5 | PNG bytes the same on every thread count | yes | yes | **yes** |",
                 "| 6 | 32x32 over HTTP beyond X-Render-Ms + X-Encode-Ms, p50 | 0.850 ms "
                 "| 0.500 ms | no |",
                 "| 2 | 22.4 ms | 0.191 s | 11.7% | 11.4 ms | 0.191 s | 5.9% | 292,011 bytes |",
                 "The files of every thread count: the same bytes.",
                 "peak RSS 772 MB", "p50 0.850 ms (target 6: at most 0.5 ms)",
                 "at most 3 of 2,073,600 primary rays; shadow answers on 11 to 11 of about 1.43 M",
                 "Time per ray from 1k to 1M triangles: 1.76x (Embree's own growth 1.88x).",
                 "Build: 17.3 to 17.3 ns per n log2 n", "`povray` 1.79 s", "99.8%",
                 "| 1 | 18.3 ms | 0.379 s | 4.8% | 17.2 ms | 0.371 s | 4.6% | 292,011 bytes |",
                 "| balls | 1 | 0.210 s | 1.40 M | 0.0% |",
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
