#!/usr/bin/env python3
"""Load on the real tessera-server: N concurrent clients (64 by default) for S seconds (60),
R rounds (3), of mixed small work, each client on its own kept-alive connection:

  render   POST /v1/render of a small scene (32x24)
  region   POST /v1/render?region=x,y,16,16 of a 64x48 image
  job      POST /v1/jobs, GET /v1/jobs/ID until it ends, GET /v1/jobs/ID/image
  cancel   POST /v1/jobs of a longer render, then DELETE /v1/jobs/ID

Every answer must be the one expected, or 503 with Retry-After under overload (counted; the
client then waits as told, at most 1 s). Reports throughput and p50/p99 latency per kind, and
the server's resident memory, threads (/proc/PID/task) and file descriptors (/proc/PID/fd)
before, after each round, and after the clients have gone. Exits 1 on any other answer or on
a leak of threads or descriptors (compared once the clients' connections are closed).

    python3 bench/load_bench.py --server build/release/server/tessera-server
    python3 bench/load_bench.py --server ... --clients 4 --seconds 2 --rounds 1   # CI: it runs

The client is Python (one thread per client), so on a small machine it takes CPU from the
server: the figures are for this pair, not the server alone.
"""
import argparse
import collections
import http.client
import json
import os
import random
import sys
import threading
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests",
                                "server"))
from raw_http import Server  # noqa: E402


def scene(width, height, samples=1):
    return json.dumps({
        "image": {"width": width, "height": height},
        "camera": {"position": [0, 1, -5], "look_at": [0, 0.5, 0], "fov": 50},
        "render": {"samples": samples, "background": [0.2, 0.3, 0.4], "max_depth": 4},
        "materials": {"mirror": {"diffuse": 0.2, "reflectivity": 0.7}},
        "lights": [{"type": "point", "position": [-3, 4, -5]}],
        "objects": [{"type": "plane", "normal": [0, 1, 0]},
                    {"type": "sphere", "center": [0, 1, 0], "radius": 1, "material": "mirror"}],
    }).encode()


SMALL = scene(32, 24)
REGION_IMAGE = scene(64, 48)
LONGER = scene(64, 48, 64)
JSON = {"Content-Type": "application/json"}
KINDS = [("render", 4), ("region", 2), ("job", 3), ("cancel", 1)]


class Tally:
    def __init__(self):
        self.lock = threading.Lock()
        self.latency = collections.defaultdict(list)  # kind -> seconds of each whole operation
        self.statuses = collections.Counter()
        self.busy = 0          # 503 with Retry-After
        self.errors = []       # anything else

    def error(self, what):
        with self.lock:
            if len(self.errors) < 20:
                self.errors.append(what)
            else:
                self.errors.append(None)


class Overloaded(Exception):
    pass


class Client:
    def __init__(self, port, seed, tally):
        self.port, self.tally = port, tally
        self.random = random.Random(seed)
        self.conn = None

    def request(self, method, path, body=None, expect=(200,)):
        for attempt in range(2):
            if self.conn is None:
                self.conn = http.client.HTTPConnection("127.0.0.1", self.port, timeout=60)
            try:
                self.conn.request(method, path, body=body, headers=JSON if body else {})
                r = self.conn.getresponse()
                data = r.read()
                break
            except (ConnectionError, http.client.RemoteDisconnected, http.client.BadStatusLine):
                # A kept-alive connection the server closed (its 5 s idle limit, or its 100
                # requests): reconnect once, as any HTTP client does.
                self.conn.close()
                self.conn = None
                if attempt == 1:
                    raise
        if r.getheader("Connection", "").lower() == "close":
            self.conn.close()
            self.conn = None
        with self.tally.lock:
            self.tally.statuses[r.status] += 1
        if r.status == 503:
            retry = r.getheader("Retry-After")
            if not retry:
                self.tally.error(f"{method} {path}: 503 without Retry-After")
                raise Overloaded(0)
            with self.tally.lock:
                self.tally.busy += 1
            raise Overloaded(min(float(retry), 1.0))
        if r.status not in expect:
            self.tally.error(f"{method} {path}: {r.status} {data[:200]!r}")
            raise Overloaded(0)
        return r, data

    def render(self):
        r, data = self.request("POST", "/v1/render", SMALL)
        if data[:4] != b"\x89PNG":
            self.tally.error("render: not a PNG")

    def region(self):
        x, y = self.random.randrange(0, 48, 16), self.random.randrange(0, 32, 16)
        r, data = self.request("POST", f"/v1/render?format=pfm&region={x},{y},16,16",
                               REGION_IMAGE)
        if not data.startswith(b"PF\n16 16\n"):
            self.tally.error(f"region: not a 16x16 PFM: {data[:16]!r}")

    def job(self):
        _, data = self.request("POST", "/v1/jobs", SMALL, expect=(202,))
        job = json.loads(data)["id"]
        deadline = time.monotonic() + 60
        while True:
            _, data = self.request("GET", f"/v1/jobs/{job}")
            state = json.loads(data)["state"]
            if state == "done":
                break
            if state != "queued" and state != "running" or time.monotonic() > deadline:
                self.tally.error(f"job {job}: {state}")
                return
            time.sleep(0.01)
        _, data = self.request("GET", f"/v1/jobs/{job}/image")
        if data[:4] != b"\x89PNG":
            self.tally.error("job image: not a PNG")

    def cancel(self):
        _, data = self.request("POST", "/v1/jobs", LONGER, expect=(202,))
        job = json.loads(data)["id"]
        _, data = self.request("DELETE", f"/v1/jobs/{job}", expect=(200, 202))
        state = json.loads(data)["state"]
        if state not in ("cancelled", "done", "running"):
            self.tally.error(f"DELETE {job}: state {state}")

    def run(self, until):
        names = [k for k, w in KINDS for _ in range(w)]
        while time.monotonic() < until:
            kind = self.random.choice(names)
            started = time.monotonic()
            try:
                getattr(self, kind)()
            except Overloaded as wait:
                time.sleep(wait.args[0])
                continue
            except (OSError, http.client.HTTPException, ValueError, KeyError) as e:
                self.tally.error(f"{kind}: {type(e).__name__}: {e}")
                self.conn = None
                continue
            with self.tally.lock:
                self.tally.latency[kind].append(time.monotonic() - started)

    def close(self):
        if self.conn:
            self.conn.close()
            self.conn = None


def percentile(values, p):
    if not values:
        return float("nan")
    values = sorted(values)
    return values[min(len(values) - 1, int(p / 100 * len(values)))]


def settle(server, fds, seconds=15):
    """Waits until the server's descriptors are back to `fds` (the kept-alive connections
    closed), up to `seconds`; returns the count then."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and server.fds() > fds:
        time.sleep(0.1)
    return server.fds()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--server", required=True, help="the tessera-server binary")
    parser.add_argument("--clients", type=int, default=64)
    parser.add_argument("--seconds", type=float, default=60)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--threads", type=int, default=1, help="--threads of the server")
    parser.add_argument("--max-queue", type=int,
                        help="--max-queue of the server (default its own, 64): a small one "
                             "overloads it, to count the 503s")
    parser.add_argument("--json", help="also write the results here")
    args = parser.parse_args()

    flags = ["--threads", str(args.threads)]
    if args.max_queue is not None:
        flags += ["--max-queue", str(args.max_queue)]
    server = Server(args.server, *flags)
    # One of each first, so that what is loaded once (the page, the pool) is in "before".
    warm = Client(server.port, 0, Tally())
    for kind, _ in KINDS:
        getattr(warm, kind)()
    warm.close()
    time.sleep(0.5)
    before = {"rss_mb": server.rss_mb(), "threads": server.threads(), "fds": server.fds()}
    before["fds"] = settle(server, 0, 6)  # the warm-up's connection closed
    print(f"server pid {server.pid}, {os.cpu_count()} cores; before: RSS {before['rss_mb']:.1f} MB, "
          f"{before['threads']} threads, {before['fds']} fds", flush=True)

    rounds = []
    failed = False
    for n in range(args.rounds):
        tally = Tally()
        clients = [Client(server.port, 1000 * n + i, tally) for i in range(args.clients)]
        started = time.monotonic()
        until = started + args.seconds
        threads = [threading.Thread(target=c.run, args=(until,)) for c in clients]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        wall = time.monotonic() - started
        for c in clients:
            c.close()
        fds = settle(server, before["fds"])
        result = {"round": n + 1, "seconds": round(wall, 1), "clients": args.clients,
                  "operations": sum(len(v) for v in tally.latency.values()),
                  "requests": sum(tally.statuses.values()),
                  "statuses": dict(sorted(tally.statuses.items())), "busy_503": tally.busy,
                  "errors": len(tally.errors), "rss_mb": round(server.rss_mb(), 1),
                  "threads": server.threads(), "fds": fds, "kinds": {}}
        for kind, _ in KINDS:
            lat = tally.latency[kind]
            result["kinds"][kind] = {"count": len(lat), "per_s": round(len(lat) / wall, 1),
                                     "p50_ms": round(percentile(lat, 50) * 1000, 1),
                                     "p99_ms": round(percentile(lat, 99) * 1000, 1)}
        rounds.append(result)
        print(f"round {n + 1}: {result['operations']} operations ({result['requests']} requests) "
              f"in {wall:.1f} s = {result['operations'] / wall:.1f} ops/s, "
              f"{result['requests'] / wall:.1f} requests/s; 503 busy {tally.busy}; "
              f"errors {len(tally.errors)}; RSS {result['rss_mb']} MB, "
              f"{result['threads']} threads, {fds} fds", flush=True)
        for kind, k in result["kinds"].items():
            print(f"  {kind:7} {k['count']:6d}  {k['per_s']:7.1f}/s  p50 {k['p50_ms']:8.1f} ms  "
                  f"p99 {k['p99_ms']:8.1f} ms")
        for e in tally.errors:
            if e:
                print(f"  error: {e}", file=sys.stderr)
        if tally.errors:
            failed = True

    after = {"rss_mb": server.rss_mb(), "threads": server.threads(),
             "fds": settle(server, before["fds"])}
    print(f"after: RSS {after['rss_mb']:.1f} MB, {after['threads']} threads, {after['fds']} fds "
          f"(before: {before['threads']} threads, {before['fds']} fds)")
    if after["threads"] > before["threads"] or after["fds"] > before["fds"]:
        print("FAIL: threads or file descriptors leaked", file=sys.stderr)
        failed = True
    code = server.stop()
    if code != 0:
        print(f"FAIL: exit status {code} after SIGTERM", file=sys.stderr)
        failed = True
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"before": before, "rounds": rounds, "after": after}, f, indent=1)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
