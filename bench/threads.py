#!/usr/bin/env python3
"""The threads a server's renders keep busy, against the bound that --threads sets.

    bench/threads.py --server BUILD/server/tessera-server [--threads 2] [--concurrent 2]
                     [--triangles 300000] [--size 640x480]

Starts tessera-server with --threads N --max-concurrent M, sends M heavy renders at once (a
terrain mesh, so that each builds a large BVH before it traces, then a PNG), and samples the
server's threads in /proc every 10 ms: how many exist, and how many are busy (ran more than a
tenth of the interval, from /proc/PID/task/TID/schedstat: a thread that wakes for a moment to
poll is not busy, and on a machine of fewer cores than threads each still counts). Every thread a render starts (tiles, the BVH build, PNG bands) is bounded by N, so
the busy threads stay at or below M x N plus the HTTP workers that read and parse the M
bodies at the same moments (at most M): it fails above M x N + M. Prints the peaks; CI runs
it at a tiny size only to prove it runs.
"""
import argparse
import os
import subprocess
import sys
import threading
import time
import urllib.request

from heavy_scene import terrain  # bench/heavy_scene.py: the terrain mesh as a JSON scene


def run_times(pid):
    """Thread id -> nanoseconds it has run, for every thread of the process now."""
    times = {}
    try:
        tasks = os.listdir(f"/proc/{pid}/task")
    except FileNotFoundError:
        return times
    for task in tasks:
        try:
            with open(f"/proc/{pid}/task/{task}/schedstat") as f:
                times[task] = int(f.read().split()[0])
        except (FileNotFoundError, ProcessLookupError, IndexError, ValueError):
            continue
    return times


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--server", required=True)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--concurrent", type=int, default=2)
    parser.add_argument("--triangles", type=int, default=300_000)
    parser.add_argument("--size", default="640x480")
    args = parser.parse_args()
    size = tuple(int(v) for v in args.size.split("x"))
    body = terrain(args.triangles, size)

    server = subprocess.Popen(
        [args.server, "--port", "0", "--threads", str(args.threads),
         "--max-concurrent", str(args.concurrent), "--max-rays", "1e15"],
        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    try:
        url = server.stdout.readline().split("listening on ")[-1].strip()
        time.sleep(0.5)  # the HTTP workers start after the listening line
        idle_threads = len(run_times(server.pid))
        statuses, peaks = [], {"threads": 0, "running": 0}
        done = threading.Event()

        def sample():
            before, then = run_times(server.pid), time.monotonic_ns()
            while not done.is_set():
                time.sleep(0.01)
                now, at = run_times(server.pid), time.monotonic_ns()
                busy = sum(1 for t, ns in now.items() if ns - before.get(t, ns) > (at - then) / 10)
                peaks["threads"] = max(peaks["threads"], len(now))
                peaks["running"] = max(peaks["running"], busy)
                before, then = now, at

        def render():
            request = urllib.request.Request(url + "v1/render", data=body,
                                             headers={"Content-Type": "application/json"})
            with urllib.request.urlopen(request, timeout=600) as answer:
                answer.read()
                statuses.append(answer.status)

        sampler = threading.Thread(target=sample)
        sampler.start()
        started = time.monotonic()
        clients = [threading.Thread(target=render) for _ in range(args.concurrent)]
        for c in clients:
            c.start()
        for c in clients:
            c.join()
        seconds = time.monotonic() - started
        done.set()
        sampler.join()
    finally:
        server.terminate()
        server.wait(60)

    bound = args.concurrent * args.threads + args.concurrent
    print(f"{args.concurrent} renders at once of {args.triangles} triangles at {args.size}, "
          f"--threads {args.threads}: {seconds:.2f} s; threads idle {idle_threads}, "
          f"at most {peaks['threads']}; busy at most {peaks['running']} "
          f"(bound {args.concurrent} x {args.threads} + {args.concurrent} = {bound}); "
          f"answers {statuses}")
    if statuses != [200] * args.concurrent:
        sys.exit("threads: a render did not answer 200")
    if peaks["running"] > bound:
        sys.exit(f"threads: {peaks['running']} busy threads, over the bound of {bound}")


if __name__ == "__main__":
    main()
