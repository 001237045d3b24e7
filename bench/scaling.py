#!/usr/bin/env python3
"""Scaling over servers: 1 and 2 tessera-server processes of one render thread each, given to
the client directly and behind nginx (docker/nginx.conf), against the local render.

For each scene: the local render on 1 and 2 threads, then the client over 1 and 2 servers,
each run on fresh servers, so that it pays for the upload and the build of the scene
(`tessera render --server`: hash, GET, PUT once a server, then tiles by id), then again on
the same servers, which have the scene kept ("scene kept": no upload). Every image is
checked byte for byte against the local one. The time split comes from the client's --stats:
upload (hashing, HEAD and PUT, the servers' parse and build included), build (the servers'
build_ms), trace and encode (the servers' X-Render-Ms and X-Encode-Ms, summed over tiles),
transfer (each tile request's time less those two), stitch (decoding and pasting here); and
the bytes sent to each server. whitted, soft-shadows and mesh-obj are also rendered with the
tiling of before, 64-pixel tiles (--tile 64), for comparison in the same run. The heavy scene is bench/heavy_scene.py's 1M-triangle terrain,
the scene of issue 20; the target is 2 servers within 1.3x of the local 2-thread wall time.

    bench/scaling.py --tessera build/release/client/tessera \\
                     --server build/release/server/tessera-server [--quick] [--json OUT]
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

SOURCE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(SOURCE, "tests", "distributed"))
sys.path.insert(0, os.path.join(SOURCE, "bench"))
import balancer  # noqa: E402  (tests/distributed/balancer.py: docker/nginx.conf on loopback)
import heavy_scene  # noqa: E402


class Server:
    def __init__(self):
        self.process = subprocess.Popen(
            [ARGS.server, "--port", "0", "--threads", "1", "--max-concurrent", "1"],
            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        line = self.process.stdout.readline()
        prefix = "tessera-server: listening on http://127.0.0.1:"
        if not line.startswith(prefix):
            sys.exit(f"scaling: the server did not start: {line!r}")
        self.port = int(line[len(prefix):].rstrip("/\n"))
        self.url = f"http://127.0.0.1:{self.port}"

    def stop(self):
        self.process.terminate()
        self.process.wait(timeout=60)


def scene_file(name, size, workdir):
    """The scene's file, at WIDTHxHEIGHT when given: scenes/NAME.json, or the heavy terrain."""
    w, h = (int(v) for v in size.split("x")) if size else (None, None)
    path = os.path.join(workdir, f"{name}.json")
    if name.startswith("heavy"):
        with open(path, "wb") as f:
            f.write(heavy_scene.terrain(int(name.split(":")[1]), (w, h)))
        return path
    with open(os.path.join(SOURCE, "scenes", name + ".json")) as f:
        scene = json.load(f)
    if size:
        scene["image"] = {"width": w, "height": h}
    with open(path, "w") as f:
        json.dump(scene, f)
    return path


def render(args, out):
    """The client's --stats and its wall time as this script saw it (the process's start, the
    file's read and the image's write included)."""
    start = time.perf_counter()
    r = subprocess.run([ARGS.tessera, "render", *args, "--stats", "--quiet", "-o", out],
                       capture_output=True, text=True)
    wall = time.perf_counter() - start
    if r.returncode != 0:
        sys.exit(f"scaling: tessera {' '.join(args)}: exit {r.returncode}\n{r.stderr}")
    stats = json.loads(r.stderr.strip().splitlines()[-1])
    stats["wall_s"] = wall
    return stats


def same_bytes(a, b):
    with open(a, "rb") as fa, open(b, "rb") as fb:
        return fa.read() == fb.read()


def median(runs):
    return sorted(runs, key=lambda s: s["wall_s"])[len(runs) // 2]


def over_servers(path, n, via_nginx, repeats, expected, workdir, extra=()):
    """The medians of `repeats` renders, each on n fresh servers (behind nginx if asked): the
    first render there (it uploads and builds the scene), then a second one, which finds the
    scene kept."""
    cold, kept = [], []
    for k in range(repeats):
        servers = [Server() for _ in range(n)]
        nginx = None
        try:
            if via_nginx:
                nginx = balancer.Balancer([s.port for s in servers])
                flags = ["--server", nginx.url]
            else:
                flags = sum((["--server", s.url] for s in servers), [])
            for runs in (cold, kept):
                out = os.path.join(workdir, f"out-{n}-{via_nginx}-{k}.png")
                s = render([path, *flags, *extra], out)
                s["identical"] = same_bytes(out, expected)
                runs.append(s)
        finally:
            if nginx:
                nginx.stop()
            for server in servers:
                server.stop()
    return median(cold), median(kept)


def measure(name, size, repeats, nginx_too, workdir):
    path = scene_file(name, size, workdir)
    local_out = os.path.join(workdir, "local.png")
    row = {"scene": name, "size": size or "scene's", "scene_bytes": os.path.getsize(path),
           "runs": []}
    for threads in (1, 2):
        s = median([render([path, "--threads", str(threads)], local_out)
                    for _ in range(repeats)])
        row[f"local_{threads}_threads_s"] = s["wall_s"]
    for via_nginx in ((False, True) if nginx_too else (False,)):
        for n in (1, 2):
            cold, kept = over_servers(path, n, via_nginx, repeats, local_out, workdir)
            # The client's per-server reports stay under "servers"; n is "count".
            for s, warm in ((cold, False), (kept, True)):
                row["runs"].append({**s, "count": n, "nginx": via_nginx, "kept": warm,
                                    "fixed": False})
    if not nginx_too:
        # The tiling of before (--tile auto), 64-pixel tiles, in the same run.
        for n in (1, 2):
            cold, _ = over_servers(path, n, False, repeats, local_out, workdir, ["--tile", "64"])
            row["runs"].append({**cold, "count": n, "nginx": False, "kept": False, "fixed": True})
    return row


def fmt_bytes(n):
    return f"{n / 1e6:.1f} MB" if n >= 1e6 else f"{n / 1e3:.1f} kB" if n >= 1e3 else f"{n} B"


def report(rows):
    print("| scene | route | servers | wall | vs local 2 threads | speed-up over 1 server |"
          " upload | build | trace | transfer | stitch | tiles | tile px | sent a server |"
          " identical |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
          " --- |")
    for row in rows:
        one = {}
        for r in row["runs"]:
            route = ("nginx" if r["nginx"] else "direct") + (", scene kept" if r["kept"] else "") + (
                ", 64 px tiles" if r["fixed"] else "")
            if r["count"] == 1:
                one[route] = r["wall_s"]
            # Through nginx the client knows one server, the balancer.
            sent = [x["upload_bytes"] + x["request_bytes"] for x in r["servers"]]
            sent_text = ", ".join(fmt_bytes(b) for b in sent)
            tiles = r.get("tiles", 0)
            print(f"| {row['scene']} {row['size']} | {route} | {r['count']} |"
                  f" {r['wall_s']:.3f} s | {r['wall_s'] / row['local_2_threads_s']:.2f} |"
                  f" {one[route] / r['wall_s']:.2f} | {r.get('upload_s', 0):.3f} s |"
                  f" {r.get('build_s', 0):.3f} s | {r.get('trace_s', 0):.3f} s |"
                  f" {r.get('transfer_s', 0):.3f} s | {r.get('stitch_s', 0):.3f} s |"
                  f" {tiles} | {r.get('tile', '')} | {sent_text} |"
                  f" {'yes' if r['identical'] else 'NO'} |")
    print()
    print("| scene | scene bytes | local 1 thread | local 2 threads |")
    print("| --- | --- | --- | --- |")
    for row in rows:
        print(f"| {row['scene']} {row['size']} | {fmt_bytes(row['scene_bytes'])} |"
              f" {row['local_1_threads_s']:.3f} s | {row['local_2_threads_s']:.3f} s |")


def main():
    global ARGS
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--tessera", required=True)
    p.add_argument("--server", required=True)
    p.add_argument("--quick", action="store_true", help="tiny images, one run: proves it runs")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--json", help="also write the measurements here")
    ARGS = p.parse_args()
    # (scene, size, through nginx too: else 64-pixel tiles too, the tiling of before)
    cases = [("heavy:1000000", "1920x1080", True), ("whitted", "1920x1080", False),
             ("soft-shadows", None, False), ("mesh-obj", None, False)]
    repeats = ARGS.repeats
    if ARGS.quick:
        cases = [("heavy:20000", "96x64", True)] + [(name, "96x64", False)
                                                    for name, _, _ in cases[1:]]
        repeats = 1
    with tempfile.TemporaryDirectory() as workdir:
        rows = [measure(name, size, repeats, nginx_too, workdir)
                for name, size, nginx_too in cases]
    report(rows)
    if ARGS.json:
        with open(ARGS.json, "w") as f:
            json.dump({"machine_cores": os.cpu_count(), "rows": rows}, f, indent=1)
    if not all(r["identical"] for row in rows for r in row["runs"]):
        sys.exit("scaling: an image over servers differs from the local render")


main()
