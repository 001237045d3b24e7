#!/usr/bin/env python3
"""Drives the real tessera-server program as a process, as a user or a container runtime does:
--help and --version, bad usage (exit 2), a port already taken (exit 1), flags and their
TESSERA_* variables, the default examples directory, the stdlib-only example script, and the
drain on SIGTERM / SIGINT (stop taking work, /readyz 503, finish the renders in flight up to
the drain timeout, exit 0).

Run by ctest as:  python3 server_process_test.py TESSERA_SERVER REPO_DIR
Each check prints what it checks; the first failure stops the test with its reason. Waits are
generous and only catch hangs; nothing here asserts a speed.
"""
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import urllib.error
import urllib.request

SERVER, REPO = sys.argv[1], sys.argv[2]
# Seconds: longer than anything here takes, short enough to fail a hung run; scaled for the
# sanitizer builds, which trace several times slower (tests/CMakeLists.txt sets the factor).
HANG = 30 * int(os.environ.get("TESSERA_TEST_SLOWDOWN", "1"))


def check(what):
    print(f"check: {what}", flush=True)


def fail(why):
    print(f"FAIL: {why}", file=sys.stderr, flush=True)
    sys.exit(1)


def sphere_scene(width, height, samples):
    return json.dumps({
        "image": {"width": width, "height": height},
        "camera": {"position": [0, 0, -4], "look_at": [0, 0, 0], "fov": 50},
        "render": {"samples": samples, "background": [0.2, 0.3, 0.4]},
        "lights": [{"type": "point", "position": [-3, 4, -5]}],
        "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1}],
    }).encode()


def clean_env(**extra):
    env = {k: v for k, v in os.environ.items() if not k.startswith("TESSERA_")}
    env.update(extra)
    return env


def run(args, env=None):
    """Runs the server to its end (for flags that make it exit at once)."""
    return subprocess.run([SERVER, *args], capture_output=True, text=True, timeout=HANG,
                          env=env or clean_env())


class Server:
    """A running tessera-server on a free port; its stderr (the access log) goes to a file."""

    def __init__(self, *flags, env=None):
        self.log = tempfile.TemporaryFile(mode="w+")
        self.process = subprocess.Popen([SERVER, "--port", "0", "--threads", "1", *flags],
                                        stdout=subprocess.PIPE, stderr=self.log, text=True,
                                        env=env or clean_env())
        line = self._first_line()
        prefix = "tessera-server: listening on http://127.0.0.1:"
        if not line.startswith(prefix):
            fail(f"first line of stdout is {line!r}, expected '{prefix}PORT/'")
        self.port = int(line[len(prefix):].rstrip("/\n"))
        self.base = f"http://127.0.0.1:{self.port}"

    def _first_line(self):
        result = []
        reader = threading.Thread(target=lambda: result.append(self.process.stdout.readline()))
        reader.start()
        reader.join(HANG)
        if not result:
            self.process.kill()
            fail("the server printed no URL")
        return result[0]

    def stderr(self):
        self.log.seek(0)
        return self.log.read()

    def wait(self):
        try:
            return self.process.wait(HANG)
        except subprocess.TimeoutExpired:
            self.process.kill()
            fail("the server did not exit")

    def stop(self):
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGINT)
            self.wait()


def request(server, path, data=None, method=None, headers=None):
    """(status, headers, body) of one request; HTTP errors are answers, not exceptions."""
    req = urllib.request.Request(server.base + path, data=data, method=method,
                                 headers=headers or {})
    try:
        with urllib.request.urlopen(req, timeout=HANG) as r:
            return r.status, r.headers, r.read()
    except urllib.error.HTTPError as e:
        return e.code, e.headers, e.read()


def wait_until(condition, what):
    deadline = time.time() + HANG
    while time.time() < deadline:
        if condition():
            return
        time.sleep(0.02)
    fail(f"timed out waiting until {what}")


def job_status(server, job_id):
    return json.loads(request(server, f"/v1/jobs/{job_id}")[2])


def read_events(server, job_id, into):
    """Reads a job's event stream to its end; appends the event names to `into`."""
    with urllib.request.urlopen(f"{server.base}/v1/jobs/{job_id}/events", timeout=HANG) as r:
        for line in r:
            if line.startswith(b"event: "):
                into.append(line[7:].strip().decode())


# ---- Flags and exit status ----

check("--help prints every flag with its variable, exit 0")
r = run(["--help"])
if r.returncode != 0 or "--max-body-mb" not in r.stdout or "TESSERA_DRAIN_TIMEOUT_S" not in r.stdout:
    fail(f"--help: exit {r.returncode}, stdout {r.stdout[:300]!r}")

check("--version, exit 0")
r = run(["--version"])
if r.returncode != 0 or not r.stdout.startswith("tessera-server "):
    fail(f"--version: exit {r.returncode}, {r.stdout!r}")

check("a bad flag value is bad usage (exit 2) and names the flag")
r = run(["--port", "abc"])
if r.returncode != 2 or "--port abc" not in r.stderr:
    fail(f"--port abc: exit {r.returncode}, stderr {r.stderr!r}")
r = run(["--serve"])
if r.returncode != 2 or "unknown option --serve" not in r.stderr:
    fail(f"--serve: exit {r.returncode}, stderr {r.stderr!r}")

check("a bad TESSERA_* value is bad usage too, naming the variable and its flag")
r = run([], env=clean_env(TESSERA_MAX_QUEUE="-3"))
if r.returncode != 2 or "TESSERA_MAX_QUEUE=-3 (for --max-queue)" not in r.stderr:
    fail(f"TESSERA_MAX_QUEUE=-3: exit {r.returncode}, stderr {r.stderr!r}")

check("a port already taken: the work failed (exit 1), with the reason")
taken = socket.socket()
taken.bind(("127.0.0.1", 0))
taken.listen()
port = taken.getsockname()[1]
r = run(["--port", str(port)])
taken.close()
if r.returncode != 1 or f"cannot listen on 127.0.0.1:{port}" not in r.stderr:
    fail(f"port taken: exit {r.returncode}, stderr {r.stderr!r}")

check("an --examples-dir that cannot be read: exit 1, naming it")
r = run(["--examples-dir", "/nonexistent/scenes"])
if r.returncode != 1 or "/nonexistent/scenes" not in r.stderr:
    fail(f"bad examples dir: exit {r.returncode}, stderr {r.stderr!r}")

check("a --charts-dir that cannot be read: exit 1, naming it")
r = run(["--charts-dir", "/nonexistent/charts"])
if r.returncode != 1 or "/nonexistent/charts" not in r.stderr:
    fail(f"bad charts dir: exit {r.returncode}, stderr {r.stderr!r}")

# ---- A running server ----

check("without flags the examples come from the repository's scenes/ (found from the binary)")
server = Server()
status, headers, body = request(server, "/v1/examples")
examples = json.loads(body)
if status != 200 or "whitted" not in examples or "glass" not in examples:
    fail(f"/v1/examples: {status} {sorted(examples)[:10]}")

check("the web page comes with the binary: GET / (under its policy) and its script")
status, headers, body = request(server, "/")
if status != 200 or b'src="/app.js"' not in body or "default-src 'self'" not in headers.get(
        "Content-Security-Policy", ""):
    fail(f"GET /: {status} {dict(headers)} {body[:200]!r}")
status, headers, body = request(server, "/app.js")
if status != 200 or not headers.get("Content-Type", "").startswith("text/javascript"):
    fail(f"GET /app.js: {status} {dict(headers)}")

check("the access log has one line per request on stderr")
request(server, "/healthz")
wait_until(lambda: " GET /healthz 200 " in server.stderr(), "the /healthz line is logged")
server.stop()

check("a limit set by its TESSERA_* variable is enforced and named")
server = Server(env=clean_env(TESSERA_MAX_PIXELS="10"))
status, _, body = request(server, "/v1/render", data=sphere_scene(8, 8, 1),
                          headers={"Content-Type": "application/json"})
if status != 413 or "--max-pixels" not in body.decode():
    fail(f"TESSERA_MAX_PIXELS=10: {status} {body[:200]!r}")
server.stop()

check("examples/render_job.py (standard library only) renders a job and saves the PNG")
server = Server()
with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "glass.png")
    r = subprocess.run([sys.executable, os.path.join(REPO, "examples", "render_job.py"),
                        os.path.join(REPO, "scenes", "glass.json"), out, "--server", server.base],
                       capture_output=True, text=True, timeout=120)
    if r.returncode != 0 or not os.path.exists(out):
        fail(f"render_job.py: exit {r.returncode}, stderr {r.stderr[-500:]!r}")
    with open(out, "rb") as f:
        png = f.read()
    if png[:8] != b"\x89PNG\r\n\x1a\n" or int.from_bytes(png[16:20], "big") != 640:
        fail("render_job.py did not save a 640-wide PNG")
    if "tiles done: 300" not in r.stderr:
        fail(f"render_job.py printed no progress: {r.stderr[-300:]!r}")
server.stop()

# ---- Drain ----

check("SIGTERM: /readyz 503, new work 503 with Retry-After, renders in flight finish, exit 0")
server = Server("--drain-timeout-s", "60")
# A job of half a second (in a Release build), followed by its event stream...
status, _, body = request(server, "/v1/jobs", data=sphere_scene(128, 128, 256))
job = json.loads(body)["id"]
events = []
follower = threading.Thread(target=read_events, args=(server, job, events))
follower.start()
# ... and a render at once, in flight when the signal comes.
answer = {}


def render_now():
    answer["result"] = request(server, "/v1/render", data=sphere_scene(96, 96, 512))


renderer = threading.Thread(target=render_now)
renderer.start()
wait_until(lambda: job_status(server, job)["tiles_done"] >= 1, "the job is under way")
server.process.send_signal(signal.SIGTERM)
wait_until(lambda: request(server, "/readyz")[0] == 503, "/readyz answers 503")
status, headers, body = request(server, "/readyz")
if not headers.get("Retry-After"):
    fail("/readyz 503 has no Retry-After")
status, headers, body = request(server, "/v1/render", data=sphere_scene(8, 8, 1))
if status != 503 or not headers.get("Retry-After") or b"draining" not in body:
    fail(f"a render during the drain: {status} {body[:200]!r}")
status, headers, body = request(server, "/v1/jobs", data=sphere_scene(8, 8, 1))
if status != 503 or b"draining" not in body:
    fail(f"a job during the drain: {status} {body[:200]!r}")
if request(server, "/healthz")[0] != 200:
    fail("/healthz during the drain")
follower.join(HANG)
renderer.join(HANG)
if not events or events[-1] != "done" or events.count("tile") != 16:
    fail(f"the job in flight did not finish: events {events[-3:]}, {events.count('tile')} tiles")
status, headers, body = answer.get("result", (0, {}, b""))
if status != 200 or body[:4] != b"\x89PNG":
    fail(f"the render in flight did not finish: {status} {body[:200]!r}")
code = server.wait()
if code != 0:
    fail(f"exit status {code} after SIGTERM, expected 0")
if "draining" not in server.stderr():
    fail("no word of the drain on stderr")

check("the drain timeout: a render that would take long is cancelled, exit 0")
server = Server("--drain-timeout-s", "1")
status, _, body = request(server, "/v1/jobs", data=sphere_scene(256, 256, 4096))
job = json.loads(body)["id"]
events = []
follower = threading.Thread(target=read_events, args=(server, job, events))
follower.start()
wait_until(lambda: job_status(server, job)["state"] == "running", "the long job runs")
server.process.send_signal(signal.SIGTERM)
code = server.wait()
follower.join(HANG)
if code != 0:
    fail(f"exit status {code} after the drain timeout, expected 0")
if not events or events[-1] != "cancelled":
    fail(f"the long job did not end cancelled: {events[-3:]}")

check("SIGINT when idle: exit 0")
server = Server()
server.process.send_signal(signal.SIGINT)
if server.wait() != 0:
    fail("exit status after SIGINT")

print("all server process checks passed")
