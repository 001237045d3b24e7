#!/usr/bin/env python3
"""Scaling over servers: 1 and 2 tessera-server processes with one render thread each.

For each scene: the local render on one thread (the baseline), then the client over 1 and 2
servers; the wall time, the speed-up over one server, and where the time goes, from the
client's --stats (summed over tiles): tracing and encoding (the servers' X-Render-Ms and
X-Encode-Ms), transfer (each request's time less those two: the network, HTTP, the scene's
parsing and BVH build on the server, and queueing), and stitching (decoding and pasting on
the client). Also what a tile costs on the wire (the scene up, the PNG down) and the fixed
cost of one request (a 1 x 1 region), from which the plan for 100 machines (docs/distributed.md) is drawn.

    bench/scaling.py --tessera build/release/client/tessera \
                     --server build/release/server/tessera-server [--quick] [--json OUT]
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request

SOURCE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class Server:
    def __init__(self):
        self.process = subprocess.Popen(
            [ARGS.server, "--port", "0", "--threads", "1", "--max-concurrent", "1"],
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        line = self.process.stdout.readline()
        prefix = "tessera-server: listening on http://127.0.0.1:"
        if not line.startswith(prefix):
            sys.exit(f"scaling: the server did not start: {line!r}")
        self.url = "http://127.0.0.1:" + line[len(prefix):].rstrip("/\n")

    def stop(self):
        self.process.terminate()
        self.process.wait(timeout=60)


def scene_file(name, size, workdir):
    """scenes/NAME.json, at WIDTHxHEIGHT when given."""
    with open(os.path.join(SOURCE, "scenes", name + ".json")) as f:
        scene = json.load(f)
    if size:
        w, h = (int(v) for v in size.split("x"))
        scene["image"] = {"width": w, "height": h}
    path = os.path.join(workdir, f"{name}.json")
    with open(path, "w") as f:
        json.dump(scene, f)
    return path, scene["image"]["width"], scene["image"]["height"]


def client_stats(args):
    r = subprocess.run([ARGS.tessera, "render", *args, "--stats", "-o", os.devnull],
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"scaling: tessera {' '.join(args)}: exit {r.returncode}\n{r.stderr}")
    return json.loads(r.stderr.strip().splitlines()[-1])


def post(url, body, query=""):
    """(wall seconds, answer headers, answer bytes) of POST /v1/render."""
    start = time.perf_counter()
    request = urllib.request.Request(url + "/v1/render" + query, data=body, method="POST")
    with urllib.request.urlopen(request, timeout=600) as r:
        data = r.read()
        return time.perf_counter() - start, r.headers, data


def median_run(args, repeats):
    runs = [client_stats(args) for _ in range(repeats)]
    return sorted(runs, key=lambda s: s["ms"])[len(runs) // 2]


def measure(name, size, tile, repeats, workdir):
    path, width, height = scene_file(name, size, workdir)
    body = open(path, "rb").read()
    local = median_run([path, "--threads", "1"], repeats)
    row = {"scene": name, "size": f"{width}x{height}", "tile": tile,
           "local_1_thread_ms": local["ms"], "scene_bytes": len(body), "servers": []}
    for n in (1, 2):
        servers = [Server() for _ in range(n)]
        try:
            flags = sum((["--server", s.url] for s in servers), [])
            # Two requests in flight a server: one tracing while the other travels.
            s = median_run([path, *flags, "--tile", str(tile), "--parallel", str(2 * n)],
                           repeats)
            if n == 1:
                # One request's fixed cost (a 1 x 1 region): HTTP, parsing, the BVH build.
                fixed = []
                for _ in range(5 if repeats > 1 else 1):
                    wall, headers, _ = post(servers[0].url, body, "?region=0,0,1,1")
                    fixed.append(1000 * wall - float(headers["X-Render-Ms"]))
                row["request_fixed_ms"] = statistics.median(fixed)
                # A tile's PNG, from the middle of the image.
                x, y = max(0, width // 2 - tile // 2), max(0, height // 2 - tile // 2)
                tw, th = min(tile, width), min(tile, height)
                _, _, png = post(servers[0].url, body, f"?region={x},{y},{tw},{th}")
                row["tile_png_bytes"] = len(png)
        finally:
            for server in servers:
                server.stop()
        row["servers"].append({
            "servers": n, "wall_ms": s["ms"], "tiles": s["tiles"], "retries": s["retries"],
            "trace_s": s["trace_s"], "encode_s": s["encode_s"],
            "transfer_s": s["transfer_s"], "stitch_s": s["stitch_s"]})
    return row


def report(rows):
    print("| scene | size | tile | servers | wall ms | speed-up | vs local 1 thread | trace s |"
          " encode s | transfer s | stitch s | tiles |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for row in rows:
        one = row["servers"][0]["wall_ms"]
        for s in row["servers"]:
            print(f"| {row['scene']} | {row['size']} | {row['tile']} | {s['servers']} |"
                  f" {s['wall_ms']:.0f} | {one / s['wall_ms']:.2f} |"
                  f" {row['local_1_thread_ms'] / s['wall_ms']:.2f} | {s['trace_s']:.3f} |"
                  f" {s['encode_s']:.3f} | {s['transfer_s']:.3f} | {s['stitch_s']:.3f} |"
                  f" {s['tiles']} |")
    print()
    print("| scene | local 1 thread ms | scene bytes (up, per tile) | tile PNG bytes (down) |"
          " fixed ms per request | trace ms per tile | stitch ms per tile |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for row in rows:
        s = row["servers"][0]
        print(f"| {row['scene']} | {row['local_1_thread_ms']:.0f} | {row['scene_bytes']} |"
              f" {row['tile_png_bytes']} | {row['request_fixed_ms']:.2f} |"
              f" {1000 * s['trace_s'] / s['tiles']:.2f} |"
              f" {1000 * s['stitch_s'] / s['tiles']:.3f} |")


def main():
    global ARGS
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--tessera", required=True)
    p.add_argument("--server", required=True)
    p.add_argument("--quick", action="store_true", help="tiny images, one run: proves it runs")
    p.add_argument("--json", help="also write the measurements here")
    ARGS = p.parse_args()
    cases = [("whitted", "1920x1080", 64), ("soft-shadows", None, 64), ("mesh-obj", None, 64)]
    repeats = 3
    if ARGS.quick:
        cases = [(name, "96x64", 32) for name, _, _ in cases]
        repeats = 1
    with tempfile.TemporaryDirectory() as workdir:
        rows = [measure(name, size, tile, repeats, workdir) for name, size, tile in cases]
    report(rows)
    if ARGS.json:
        with open(ARGS.json, "w") as f:
            json.dump({"machine_cores": os.cpu_count(), "rows": rows}, f, indent=1)


main()
