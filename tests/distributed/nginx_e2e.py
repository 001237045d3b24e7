#!/usr/bin/env python3
"""Tessera behind a real nginx, on loopback: the distributed paths end to end.

Starts 3 tessera-server processes (one render thread each) and nginx with a configuration
generated from docker/nginx.conf, then checks, byte for byte against the local render of the
same scene:
  1. the client through nginx: the scene is uploaded once, and its tiles all go to the
     replica its id hashes to;
  2. a heavy scene (a mesh of bench/heavy_scene.py) through nginx while the replica that
     keeps it is killed (SIGKILL) in the middle, under the load of 4 other clients: nginx
     sends its tiles to the next replica, which answers 404 scene_not_found, the client
     uploads the scene there, nginx's error log names the dead one, and the other clients get
     every answer;
  3. the client given the servers themselves while one is killed: the client retries, and
     reports each retry on stderr;
  4. the batch path: separate `--tiles N --index I` processes (one of them through nginx)
     and a stitch.

Usage: nginx_e2e.py TESSERA TESSERA_SERVER SOURCE_DIR   (nginx from PATH or $NGINX)
"""

import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import urllib.error
import urllib.request

import balancer as nginx_balancer  # tests/distributed/balancer.py: docker/nginx.conf on loopback

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "server"))
import raw_http  # noqa: E402  (tests/server/raw_http.py: the server as a process)
from raw_http import wait_until  # noqa: E402

TESSERA, SERVER, SOURCE = sys.argv[1], sys.argv[2], sys.argv[3]
SCENE = os.path.join(SOURCE, "scenes", "soft-shadows.json")
# Sanitizer builds trace several times slower: there the image is a quarter of the size.
SLOWDOWN = int(os.environ.get("TESSERA_TEST_SLOWDOWN", "1"))
TILE = "16"  # 1200 tiles of the 640 x 480 scene (300 at 320 x 240): plenty left to kill
BATCH = 4
# The heavy scene: 200k triangles (a sixth of that under sanitizers), 7.4 MB of JSON.
HEAVY_TRIANGLES = 200_000 // (6 if SLOWDOWN > 1 else 1)


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr)
    sys.exit(1)


class Server(raw_http.Server):
    """tests/server/raw_http.py's server, one render thread, with what this test asks of it."""

    def __init__(self, name):
        super().__init__(SERVER, "--threads", "1")
        self.name = name
        self.url = f"http://127.0.0.1:{self.port}"

    def renders_answered(self):
        return self.stderr().count("POST /v1/render")

    def uploads(self):
        return self.stderr().count("PUT /v1/scenes/")

    def kept_tiles(self):
        """Tiles rendered from a kept scene (the other clients' renders send their scene)."""
        return sum("POST /v1/render" in line and "scene=" in line
                   for line in self.stderr().splitlines())

    def kill(self):
        self.process.send_signal(signal.SIGKILL)
        self.process.wait()


def run(args, what, timeout=300):
    r = subprocess.run(args, capture_output=True, text=True, timeout=timeout)
    if r.returncode != 0:
        fail(f"{what}: exit {r.returncode}\n{r.stderr}")
    return r


def same_bytes(path, expected, what):
    with open(path, "rb") as f:
        got = f.read()
    if got != expected:
        fail(f"{what}: {len(got)} bytes differ from the local render's {len(expected)}")
    print(f"ok: {what}: identical to the local render ({len(got)} bytes)")


class Load:
    """4 clients sending small renders through `url` until stopped; any answer but 200, or 503
    with Retry-After, fails the test."""

    BODY = json.dumps({"image": {"width": 16, "height": 12},
                       "objects": [{"type": "sphere", "center": [0, 0, 3], "radius": 1}]}).encode()

    def __init__(self, url):
        self.url, self.ok, self.busy, self.errors = url, 0, 0, []
        self.stopping = threading.Event()
        self.threads = [threading.Thread(target=self.client) for _ in range(4)]
        for t in self.threads:
            t.start()

    def client(self):
        while not self.stopping.is_set():
            request = urllib.request.Request(self.url + "/v1/render", data=self.BODY)
            try:
                with urllib.request.urlopen(request, timeout=60) as r:
                    if r.read()[:8] == b"\x89PNG\r\n\x1a\n":
                        self.ok += 1
                    else:
                        self.errors.append("an answer that is not a PNG")
            except urllib.error.HTTPError as e:
                if e.code == 503 and e.headers.get("Retry-After"):
                    self.busy += 1
                else:
                    self.errors.append(f"{e.code} {e.read()[:200]!r}")
            except OSError as e:
                self.errors.append(repr(e))

    def stop(self):
        self.stopping.set()
        for t in self.threads:
            t.join()
        if self.errors:
            fail(f"the other clients got {len(self.errors)} errors, e.g. {self.errors[0]}")
        if self.ok == 0:
            fail("the other clients got no render through")


def render_while_killing(args, pick_victim, what):
    """Starts the client, SIGKILLs the server pick_victim() names (None: not known yet) once
    it has answered a few tiles, waits; returns the client's stderr and the victim."""
    client = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    victim = None

    def ready():
        nonlocal victim
        victim = victim or pick_victim()
        return (victim is not None and victim.kept_tiles() >= 5) or client.poll() is not None
    wait_until(ready, f"{what}: the victim's first tiles", 120)
    if client.poll() is not None:
        fail(f"{what}: the render ended before the victim could be killed")
    victim.kill()
    _, stderr = client.communicate(timeout=300)
    if client.returncode != 0:
        fail(f"{what}: exit {client.returncode}\n{stderr}")
    return stderr, victim


def main():
    workdir = tempfile.mkdtemp(prefix="tessera-nginx-test-")
    global SCENE
    if SLOWDOWN > 1:
        with open(SCENE) as f:
            scene = json.load(f)
        scene["image"] = {"width": 320, "height": 240}
        SCENE = os.path.join(workdir, "soft-shadows-320x240.json")
        with open(SCENE, "w") as f:
            json.dump(scene, f)
    servers, nginx = [], None
    try:
        local = os.path.join(workdir, "local.png")
        run([TESSERA, "render", SCENE, "-o", local], "local render")
        expected = open(local, "rb").read()

        servers = [Server(f"server-{i + 1}") for i in range(3)]
        try:
            nginx = nginx_balancer.Balancer([s.port for s in servers])
        except nginx_balancer.ConfigError as e:
            fail(str(e))
        balancer, error_log = nginx.url, nginx.error_log

        # 1. Through nginx.
        via = os.path.join(workdir, "via-nginx.png")
        run([TESSERA, "render", SCENE, "--server", balancer, "--tile", TILE, "--parallel", "6",
             "-o", via], "render through nginx")
        same_bytes(via, expected, "through nginx")
        uploads = [s.uploads() for s in servers]
        renders = [s.renders_answered() for s in servers]
        if sorted(uploads) != [0, 0, 1] or renders != [r if u else 0 for u, r in zip(uploads, renders)]:
            fail(f"the scene's upload and tiles did not meet on one replica: uploads {uploads}, "
                 f"tiles {renders}")
        print(f"ok: one upload, and all {max(renders)} tiles on the scene's replica")

        # 2. Through nginx, one server killed in the middle, while other clients keep sending
        # small renders through nginx too: nginx retries the tiles, and the other clients see
        # only answers (a 503 with Retry-After at worst).
        heavy = os.path.join(workdir, "heavy.json")
        run([sys.executable, os.path.join(SOURCE, "bench", "heavy_scene.py"), "--triangles",
             str(HEAVY_TRIANGLES), "--size", "640x360", heavy], "the heavy scene")
        heavy_local = os.path.join(workdir, "heavy-local.png")
        run([TESSERA, "render", heavy, "-o", heavy_local], "local render of the heavy scene")
        heavy_expected = open(heavy_local, "rb").read()
        before = [s.uploads() for s in servers]

        def uploaded_to():
            for s, n in zip(servers, before):
                if s.uploads() > n:
                    return s
            return None
        killed = os.path.join(workdir, "nginx-killed.png")
        load = Load(balancer)
        stderr, victim = render_while_killing(
            [TESSERA, "render", heavy, "--server", balancer, "--tile", TILE, "--parallel", "6",
             "-o", killed], uploaded_to, "through nginx with the scene's replica killed")
        load.stop()
        same_bytes(killed, heavy_expected, "the heavy scene through nginx, its replica killed")
        print(f"ok: {load.ok} small renders of 4 other clients answered meanwhile, "
              f"{load.busy} of them 503 with Retry-After")
        again = [s.name for s, n in zip(servers, before) if s is not victim and s.uploads() > n]
        if len(again) != 1:
            fail(f"the heavy scene was not uploaded again to exactly one other replica: {again}")
        print(f"ok: the client uploaded the scene again to {again[0]} after {victim.name} died")
        dead = f"127.0.0.1:{victim.port}"
        retried = [line for line in open(error_log) if dead in line and "upstream" in line]
        if not retried:
            fail(f"nginx's error log says nothing of the killed server {dead}")
        print(f"ok: nginx logged {len(retried)} failed attempts on the killed server, e.g.\n"
              f"    {retried[0].strip()}")
        if stderr.strip():
            print(f"    client: {stderr.strip()}")

        # 3. The client given the servers, one killed in the middle: the client retries.
        index = servers.index(victim)
        victim.stop()
        servers[index] = Server(victim.name + "b")
        direct = os.path.join(workdir, "direct-killed.png")
        stderr, _ = render_while_killing(
            [TESSERA, "render", SCENE, *sum((["--server", s.url] for s in servers), []),
             "--tile", TILE, "--parallel", "6", "--retries", "3", "-o", direct],
            lambda: servers[0], "servers given, one killed")
        same_bytes(direct, expected, "servers given, one killed")
        retries = [line for line in stderr.splitlines() if "(retrying)" in line]
        if not retries:
            fail(f"the client did not report its retries; stderr: {stderr!r}")
        print(f"ok: the client reported {len(retries)} retries, e.g.\n    {retries[0]}")

        # 4. Batch tiles: one process a tile (tile 1 through nginx), then stitch.
        tiles = []
        for i in range(BATCH):
            tile = os.path.join(workdir, f"tile-{i}.png")
            via_server = ["--server", balancer] if i == 1 else []
            run([TESSERA, "render", SCENE, "--tiles", str(BATCH), "--index", str(i), *via_server,
                 "-o", tile], f"batch tile {i}")
            tiles.append(tile)
        stitched = os.path.join(workdir, "stitched.png")
        run([TESSERA, "stitch", SCENE, "-o", stitched, *reversed(tiles)], "stitch")
        same_bytes(stitched, expected, f"{BATCH} batch tiles stitched")
        r = subprocess.run([TESSERA, "stitch", SCENE, "-o", stitched, *tiles[1:]],
                           capture_output=True, text=True)
        if r.returncode == 0 or "missing" not in r.stderr:
            fail(f"stitch with tile 0 missing: exit {r.returncode}, {r.stderr!r}")
        print("ok: stitch refuses a missing tile")
    finally:
        if nginx:
            nginx.stop()
        for s in servers:
            s.stop()
        shutil.rmtree(workdir, ignore_errors=True)


try:
    main()
except raw_http.Failure as e:
    fail(str(e))
