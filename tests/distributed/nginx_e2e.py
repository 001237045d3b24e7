#!/usr/bin/env python3
"""Tessera behind a real nginx, on loopback: the distributed paths end to end.

Starts 3 tessera-server processes (one render thread each) and nginx with a configuration
generated from docker/nginx.conf, then checks, byte for byte against the local render of the
same scene:
  1. the client through nginx;
  2. the same while one server is killed (SIGKILL) in the middle, under the load of 4 other
     clients: nginx retries its tiles (and theirs) on the others, its error log says so,
     and the other clients get every answer;
  3. the client given the servers themselves while one is killed: the client retries, and
     reports each retry on stderr;
  4. the batch path: separate `--tiles N --index I` processes (one of them through nginx)
     and a stitch.

Usage: nginx_e2e.py TESSERA TESSERA_SERVER SOURCE_DIR   (nginx from PATH or $NGINX)
"""

import grp
import json
import os
import pwd
import re
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import urllib.error
import urllib.request

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "server"))
import raw_http  # noqa: E402  (tests/server/raw_http.py: the server as a process)
from raw_http import wait_until  # noqa: E402

TESSERA, SERVER, SOURCE = sys.argv[1], sys.argv[2], sys.argv[3]
SCENE = os.path.join(SOURCE, "scenes", "soft-shadows.json")
# Sanitizer builds trace several times slower: there the image is a quarter of the size.
SLOWDOWN = int(os.environ.get("TESSERA_TEST_SLOWDOWN", "1"))
TEMPLATE = os.path.join(SOURCE, "docker", "nginx.conf")
TILE = "16"  # 1200 tiles of the 640 x 480 scene (300 at 320 x 240): plenty left to kill
BATCH = 4


def fail(message):
    print(f"FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server(raw_http.Server):
    """tests/server/raw_http.py's server, one render thread, with what this test asks of it."""

    def __init__(self, name):
        super().__init__(SERVER, "--threads", "1")
        self.name = name
        self.url = f"http://127.0.0.1:{self.port}"

    def renders_answered(self):
        return self.stderr().count("POST /v1/render")

    def kill(self):
        self.process.send_signal(signal.SIGKILL)
        self.process.wait()


def nginx_config(workdir, servers, port):
    """docker/nginx.conf with this test's replicas, port, user and folders."""
    # As root, nginx switches its workers to this user: the one who owns the folder.
    user = "user {} {};".format(pwd.getpwuid(os.geteuid()).pw_name, grp.getgrgid(os.getegid()).gr_name)
    lines = []
    for line in open(TEMPLATE).read().splitlines():
        if line.rstrip().endswith("# @replica"):
            indent = line[:len(line) - len(line.lstrip())]
            if "server-1:" in line:  # one marked line stands for the whole list
                settings = line.split(":8080", 1)[1].split(";", 1)[0]
                lines += [f"{indent}server 127.0.0.1:{s.port}{settings};" for s in servers]
            continue
        if line.rstrip().endswith("# @listen"):
            line = re.sub(r"listen \d+;", f"listen 127.0.0.1:{port};", line)
        if line.rstrip().endswith("# @user"):
            line = user
        lines.append(line.replace("/var/lib/nginx/", workdir + "/")
                     .replace("/var/log/nginx/", workdir + "/"))
    text = "\n".join(lines) + "\n"
    directives = "\n".join(line.split("#", 1)[0] for line in lines)
    for marker in ("server-1:", "/var/lib/nginx", "/var/log/nginx", "listen 8080"):
        if marker in directives:
            fail(f"docker/nginx.conf changed: {marker!r} left after generating the test's config")
    return text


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


def render_while_killing(args, victim, what):
    """Starts the client, SIGKILLs `victim` once it has answered a few tiles, waits."""
    client = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wait_until(lambda: victim.renders_answered() >= 5 or client.poll() is not None,
               f"{what}: the victim's first tiles", 120)
    if client.poll() is not None:
        fail(f"{what}: the render ended before the victim could be killed")
    victim.kill()
    _, stderr = client.communicate(timeout=300)
    if client.returncode != 0:
        fail(f"{what}: exit {client.returncode}\n{stderr}")
    return stderr


def main():
    nginx = os.environ.get("NGINX") or shutil.which("nginx") or (
        "/usr/sbin/nginx" if os.path.exists("/usr/sbin/nginx") else None)
    if not nginx:
        fail("nginx is not installed (scripts/install-deps.sh installs nginx-light)")
    workdir = tempfile.mkdtemp(prefix="tessera-nginx-")
    os.chmod(workdir, 0o755)
    global SCENE
    if SLOWDOWN > 1:
        with open(SCENE) as f:
            scene = json.load(f)
        scene["image"] = {"width": 320, "height": 240}
        SCENE = os.path.join(workdir, "soft-shadows-320x240.json")
        with open(SCENE, "w") as f:
            json.dump(scene, f)
    servers, nginx_process = [], None
    try:
        local = os.path.join(workdir, "local.png")
        run([TESSERA, "render", SCENE, "-o", local], "local render")
        expected = open(local, "rb").read()

        servers = [Server(f"server-{i + 1}") for i in range(3)]
        port = free_port()
        conf = os.path.join(workdir, "nginx.conf")
        with open(conf, "w") as f:
            f.write(nginx_config(workdir, servers, port))
        error_log = os.path.join(workdir, "error.log")
        nginx_process = subprocess.Popen(
            [nginx, "-p", workdir, "-c", conf, "-e", error_log,
             "-g", f"pid {workdir}/nginx.pid; daemon off;"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        balancer = f"http://127.0.0.1:{port}"

        def ready():
            if nginx_process.poll() is not None:
                fail(f"nginx exited {nginx_process.returncode}: {nginx_process.stderr.read()}")
            try:
                with urllib.request.urlopen(balancer + "/readyz", timeout=1) as r:
                    return r.status == 200
            except OSError:
                return False
        wait_until(ready, "nginx answers /readyz", 30)

        # 1. Through nginx.
        via = os.path.join(workdir, "via-nginx.png")
        run([TESSERA, "render", SCENE, "--server", balancer, "--tile", TILE, "--parallel", "6",
             "-o", via], "render through nginx")
        same_bytes(via, expected, "through nginx")
        if sum(s.renders_answered() > 0 for s in servers) < 3:
            fail("nginx did not spread the tiles over the 3 servers: "
                 f"{[s.renders_answered() for s in servers]}")

        # 2. Through nginx, one server killed in the middle, while other clients keep sending
        # small renders through nginx too: nginx retries the tiles, and the other clients see
        # only answers (a 503 with Retry-After at worst).
        killed = os.path.join(workdir, "nginx-killed.png")
        load = Load(balancer)
        stderr = render_while_killing(
            [TESSERA, "render", SCENE, "--server", balancer, "--tile", TILE, "--parallel", "6",
             "-o", killed], servers[0], "through nginx with a server killed")
        load.stop()
        same_bytes(killed, expected, "through nginx with a server killed")
        print(f"ok: {load.ok} small renders of 4 other clients answered meanwhile, "
              f"{load.busy} of them 503 with Retry-After")
        dead = f"127.0.0.1:{servers[0].port}"
        retried = [line for line in open(error_log) if dead in line and "upstream" in line]
        if not retried:
            fail(f"nginx's error log says nothing of the killed server {dead}")
        print(f"ok: nginx logged {len(retried)} failed attempts on the killed server, e.g.\n"
              f"    {retried[0].strip()}")
        if stderr.strip():
            print(f"    client: {stderr.strip()}")

        # 3. The client given the servers, one killed in the middle: the client retries.
        servers[0].stop()
        servers[0] = Server("server-1b")
        direct = os.path.join(workdir, "direct-killed.png")
        stderr = render_while_killing(
            [TESSERA, "render", SCENE, *sum((["--server", s.url] for s in servers), []),
             "--tile", TILE, "--parallel", "6", "--retries", "3", "-o", direct],
            servers[0], "servers given, one killed")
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
        if nginx_process and nginx_process.poll() is None:
            nginx_process.send_signal(signal.SIGQUIT)
            try:
                nginx_process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                nginx_process.kill()
        for s in servers:
            s.stop()
        shutil.rmtree(workdir, ignore_errors=True)


try:
    main()
except raw_http.Failure as e:
    fail(str(e))
