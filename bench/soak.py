#!/usr/bin/env python3
"""Soak of the real tessera-server: N requests (100,000 by default) of mixed valid and hostile
work over C concurrent connections (8), at most --max-seconds (600), sampling the server's
resident memory (VmRSS), threads (/proc/PID/task) and open descriptors (/proc/PID/fd).

  render     POST /v1/render of a tiny scene                 200 (or 503 busy)
  job        POST /v1/jobs, GET it, GET its image, DELETE it  202, 200, 200, 200/202
  refused    a Content-Length over --max-body-mb              413
  gzip       a gzip body that inflates past --max-body-mb     413
  bad_json   a body that is not JSON                          400
  method     PUT /v1/jobs                                     405
  headers    70 KB of header lines                            431
  unknown    GET of a path no route has                       404
  probe      GET /healthz, /metrics, HEAD of a job's image    200
  slowloris  header bytes dripped until --request-timeout-s   408 (one request in 500)

Any other answer (a 5xx other than 503 with Retry-After, no answer) fails the run. So does
resident memory that grows 5% or more over the second half of the requests (from 20,000
requests on: a shorter run is still warming up, each of the server's ~100 workers and its
malloc arena touched for the first time by some request), and threads or descriptors that do not come back to where they were after the warm-up (after a settle of a
few seconds). Writes a CSV (time, requests, RSS, threads, fds) and a PNG of it.

    python3 bench/soak.py build/release/server/tessera-server                 # 100,000
    python3 bench/soak.py build/release/server/tessera-server --requests 2000 # CI: it runs
"""
import argparse
import gzip
import itertools
import json
import os
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests",
                                "server"))
from raw_http import JSON, Server, build, exchange  # noqa: E402

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def scene(width, height, samples=1):
    return json.dumps({
        "image": {"width": width, "height": height},
        "camera": {"position": [0, 0, -4], "look_at": [0, 0, 0], "fov": 50},
        "render": {"samples": samples, "background": [0.2, 0.3, 0.4]},
        "lights": [{"type": "point", "position": [-3, 4, -5]}],
        "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1}],
    }).encode()


TINY = scene(8, 8)
JOB = scene(16, 16)
BOMB = gzip.compress(b" " * (3 << 20))  # 3 MiB once inflated, past a 1 MiB limit

# Kinds in the order each client cycles through them (weights by repetition).
CYCLE = ["render", "job", "refused", "bad_json", "render", "method", "probe", "unknown",
         "headers", "gzip", "render", "probe"]


class Run:
    def __init__(self, server, total, deadline):
        self.server, self.total, self.deadline = server, total, deadline
        self.lock = threading.Lock()
        self.done = 0
        self.next = itertools.count()
        self.statuses = {}
        self.failures = []
        self.last_job = None

    def take(self):
        """The index of this client's next request, or None when the run is over."""
        i = next(self.next)
        return i if i < self.total and time.monotonic() < self.deadline else None

    def answered(self, kind, answer, expected, count=1):
        status = answer.status if answer else 0
        with self.lock:
            self.done += count
            key = (kind, status)
            self.statuses[key] = self.statuses.get(key, 0) + 1
            busy = status == 503 and answer.header("Retry-After")
            if status not in expected and not busy and len(self.failures) < 20:
                body = answer.body[:160] if answer else b""
                self.failures.append(f"{kind}: {status} {body!r}")
        return status


def one(run, i):
    port = run.server.port
    kind = "slowloris" if i % 500 == 499 else CYCLE[i % len(CYCLE)]
    if kind == "render":
        run.answered(kind, exchange(port, build("POST", "/v1/render", TINY, JSON))[0], {200})
    elif kind == "job":
        answer = exchange(port, build("POST", "/v1/jobs", JOB, JSON))[0]
        if run.answered(kind, answer, {202}) != 202:
            return
        job = answer.json()["id"]
        run.last_job = job
        get = build("GET", f"/v1/jobs/{job}", None, length=False)
        run.answered(kind, exchange(port, get)[0], {200})
        image = build("GET", f"/v1/jobs/{job}/image", None, length=False)
        run.answered(kind, exchange(port, image)[0], {200})
        delete = build("DELETE", f"/v1/jobs/{job}", None, length=False)
        run.answered(kind, exchange(port, delete)[0], {200, 202})
    elif kind == "refused":
        data = build("POST", "/v1/render", None, JSON + ["Content-Length: 999999999"],
                     length=False)
        run.answered(kind, exchange(port, data)[0], {413})
    elif kind == "gzip":
        data = build("POST", "/v1/render", BOMB, JSON + ["Content-Encoding: gzip"])
        run.answered(kind, exchange(port, data)[0], {413})
    elif kind == "bad_json":
        run.answered(kind, exchange(port, build("POST", "/v1/render", b"{\"image\":", JSON))[0],
                     {400})
    elif kind == "method":
        run.answered(kind, exchange(port, build("PUT", "/v1/jobs", b"{}", JSON))[0], {405})
    elif kind == "headers":
        lines = [f"X-Filler-{n}: " + "a" * 7000 for n in range(10)]
        data = build("GET", "/healthz", None, lines, length=False)
        run.answered(kind, exchange(port, data)[0], {431})
    elif kind == "unknown":
        data = build("GET", f"/no/such/path/{i}", None, length=False)
        run.answered(kind, exchange(port, data)[0], {404})
    elif kind == "probe":
        target = ["/healthz", "/metrics"][i % 2]
        run.answered(kind, exchange(port, build("GET", target, None, length=False))[0], {200})
        if run.last_job:
            head = build("HEAD", f"/v1/jobs/{run.last_job}/image", None, length=False)
            run.answered(kind, exchange(port, head)[0], {200, 404})
    elif kind == "slowloris":
        # A request line and one header, then a byte every 0.4 s: cut off at the time limit.
        data = b"GET /healthz HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Slow: " + b"a" * 40
        answer = exchange(port, data, bound=10, pace=(1, 0.4, 40))[0]
        run.answered(kind, answer, {408})


def client(run):
    while (i := run.take()) is not None:
        try:
            one(run, i)
        except Exception as e:  # noqa: BLE001: any failure of the client is the run's
            with run.lock:
                run.failures.append(f"request {i}: {type(e).__name__}: {e}")


def sample(server, run, start):
    return (round(time.monotonic() - start, 2), run.done, server.status_field("VmRSS"),
            server.threads(), server.fds())


def settle(server, threads, fds, seconds=15):
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if server.threads() == threads and server.fds() <= fds:
            return True
        time.sleep(0.2)
    return False


def chart(rows, path, title):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: no chart", file=sys.stderr)
        return
    fig, rss_axis = plt.subplots(figsize=(8, 4.5))
    requests = [r[1] for r in rows]
    rss_axis.plot(requests, [r[2] / 1024 for r in rows], color="tab:blue", label="RSS (MB)")
    rss_axis.set_xlabel("requests answered")
    rss_axis.set_ylabel("resident memory (MB)", color="tab:blue")
    rss_axis.set_ylim(bottom=0)
    counts = rss_axis.twinx()
    counts.plot(requests, [r[3] for r in rows], color="tab:orange", label="threads")
    counts.plot(requests, [r[4] for r in rows], color="tab:green", label="open fds")
    counts.set_ylabel("threads, open descriptors")
    counts.set_ylim(bottom=0)
    lines = rss_axis.get_lines() + counts.get_lines()
    rss_axis.legend(lines, [line.get_label() for line in lines], loc="center right")
    rss_axis.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)


# Fewer requests than this reach some workers and arenas for the first time in the second half.
kGrowthCheckedFrom = 20_000


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("server", help="the tessera-server binary")
    parser.add_argument("--requests", type=int, default=100_000)
    parser.add_argument("--clients", type=int, default=8)
    parser.add_argument("--max-seconds", type=float, default=600)
    parser.add_argument("--out", default=os.path.join(ROOT, "docs", "charts", "soak"),
                        help="path of the CSV and PNG, without .csv/.png")
    args = parser.parse_args()

    server = Server(args.server, "--host", "127.0.0.1", "--threads", "1", "--max-concurrent",
                    "2", "--max-queue", "16", "--max-body-mb", "1", "--request-timeout-s", "2",
                    "--job-ttl-s", "5", "--max-jobs", "50")
    failures = []
    try:
        start = time.monotonic()
        # Warm-up (1%): the worker pool and the allocator reach their working size first;
        # "where they started" is measured after it.
        warm = Run(server, max(args.requests // 100, 50), start + args.max_seconds)
        threads = [threading.Thread(target=client, args=(warm,)) for _ in range(args.clients)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        time.sleep(1)
        base_threads, base_fds = server.threads(), server.fds()

        run = Run(server, args.requests, start + args.max_seconds)
        rows = [sample(server, run, start)]
        threads = [threading.Thread(target=client, args=(run,)) for _ in range(args.clients)]
        for t in threads:
            t.start()
        while any(t.is_alive() for t in threads):
            time.sleep(0.5)
            rows.append(sample(server, run, start))
        for t in threads:
            t.join()
        rows.append(sample(server, run, start))
        settled = settle(server, base_threads, base_fds)
        rows.append(sample(server, run, start))
        elapsed = time.monotonic() - start
        failures += run.failures + warm.failures
        if not server.alive():
            failures.append("the server died")
    finally:
        server.stop()

    with open(args.out + ".csv", "w") as f:
        f.write("seconds,requests,rss_kb,threads,fds\n")
        for r in rows:
            f.write(",".join(str(v) for v in r) + "\n")
    chart(rows, args.out + ".png",
          f"tessera-server soak: {run.done:,} requests, {args.clients} connections")

    # The second half: the median RSS around its start (40-60% of the requests) against the
    # median over its last tenth (before settling), so that one sample's noise does not count.
    def median_rss(low, high):
        window = sorted(r[2] for r in rows[:-1] if low * run.done <= r[1] <= high * run.done)
        return window[len(window) // 2] if window else rows[-2][2]

    half_rss, last_rss = median_rss(0.4, 0.6), median_rss(0.9, 1.0)
    growth = (last_rss - half_rss) / half_rss
    print(f"requests answered: {run.done} in {elapsed:.0f} s ({run.done / elapsed:.0f}/s)")
    for (kind, status), n in sorted(run.statuses.items()):
        print(f"  {kind:10} {status}: {n}")
    print(f"RSS: start {rows[0][2] / 1024:.1f} MB, half {half_rss / 1024:.1f} MB, "
          f"end {last_rss / 1024:.1f} MB (second half {growth * 100:+.1f}%), "
          f"peak {max(r[2] for r in rows) / 1024:.1f} MB")
    print(f"threads: {base_threads} after warm-up, {rows[-1][3]} after settling; "
          f"fds: {base_fds} after warm-up, {rows[-1][4]} after settling")
    if run.done < args.requests:
        failures.append(f"only {run.done} of {args.requests} requests in {args.max_seconds} s")
    if run.done < kGrowthCheckedFrom:
        print(f"(RSS growth not judged under {kGrowthCheckedFrom:,} requests: still warming up)")
    elif growth >= 0.05:
        failures.append(f"RSS grew {growth * 100:.1f}% over the second half")
    if not settled:
        failures.append(f"threads {rows[-1][3]} (were {base_threads}), fds {rows[-1][4]} "
                        f"(were {base_fds}) after settling")
    for f in failures:
        print(f"FAIL: {f}", file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
