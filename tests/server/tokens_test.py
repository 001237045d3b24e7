#!/usr/bin/env python3
"""Who may render, against the real tessera-server process (issue 18, docs/http-api.md):

- without --token-file everything is open, as before, and the access log has no token field;
- a token file that is missing, unreadable or has no token: exit 2, naming the file;
- with one: a missing or wrong token gets 401, WWW-Authenticate: Bearer and the error body;
  the right one passes; /healthz, /readyz and the page's files are open; /metrics is closed
  unless --metrics-public;
- another token's job is a 404 exactly like an unknown id (status, image, events, DELETE);
- SIGHUP re-reads the file: a new token works, a removed one fails, a render in flight
  finishes, and a file that cannot be used keeps the tokens in use;
- no token appears in the access log or anywhere on stderr; the log names a fingerprint.

Run by ctest as:  python3 tokens_test.py TESSERA_SERVER
"""
import hashlib
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from raw_http import (HANG, Failure, Server, build, check, clean_env, exchange, fail,  # noqa: E402
                      wait_until)

SERVER = sys.argv[1]

ALPHA = "alpha-0123456789abcdef"
BETA = "beta-fedcba9876543210"
GAMMA = "gamma-00112233445566"


def scene(size, samples):
    return json.dumps({
        "image": {"width": size, "height": size},
        "render": {"samples": samples, "background": [0.2, 0.3, 0.4]},
        "lights": [{"type": "point", "position": [-3, 4, -5]}],
        "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1}],
    }).encode()


SMALL = scene(4, 1)


def fingerprint(token):
    return hashlib.sha256(token.encode()).hexdigest()[:8]


def ask(server, method, target, token=None, body=None, headers=()):
    extra = list(headers)
    if token is not None:
        extra.append(f"Authorization: Bearer {token}")
    if body is not None:
        extra.append("Content-Type: application/json")
    answer, _ = exchange(server.port, build(method, target, body, extra, length=body is not None))
    if answer is None:
        fail(f"{method} {target}: no answer")
    return answer


def expect(answer, status, what):
    if answer.status != status:
        fail(f"{what}: {answer.status}, not {status}: {answer.body[:200]!r}")


def expect_401(answer, what):
    expect(answer, 401, what)
    if answer.header("www-authenticate") != "Bearer":
        fail(f"{what}: WWW-Authenticate is {answer.header('www-authenticate')!r}")
    if answer.json()["error"]["code"] != "unauthorized":
        fail(f"{what}: code {answer.json()['error']['code']}")


def write(path, text):
    with open(path, "w") as f:
        f.write(text)


def no_tokens():
    check("without --token-file: everything is open, and the log has no token field")
    server = Server(SERVER, "--threads", "1")
    try:
        expect(ask(server, "POST", "/v1/render", body=SMALL), 200, "a render")
        expect(ask(server, "GET", "/metrics"), 200, "/metrics")
        expect(ask(server, "GET", "/v1/examples"), 200, "/v1/examples")
        wait_until(lambda: " GET /v1/examples 200 " in server.stderr(), "the log line")
        if "token=" in server.stderr():
            fail("a token field without tokens")
    finally:
        server.stop()


def bad_files(folder):
    check("a token file that is missing or has no token: exit 2, naming it")
    empty = os.path.join(folder, "empty")
    write(empty, "# only a comment\n\n   \n")
    for path in [os.path.join(folder, "missing"), empty]:
        for args, env in [(["--token-file", path], clean_env()),
                          ([], clean_env(TESSERA_TOKEN_FILE=path))]:
            r = subprocess.run([SERVER, "--port", "0", *args], capture_output=True, text=True,
                               env=env, timeout=HANG)
            if r.returncode != 2 or path not in r.stderr:
                fail(f"{path}: exit {r.returncode}, stderr {r.stderr!r}")


def with_tokens(folder):
    path = os.path.join(folder, "tokens")
    write(path, f"# who may render\n\n  {ALPHA}  \n{BETA}\n")
    check("with --token-file: 401 without or with a wrong token, 200 with the right one")
    server = Server(SERVER, "--threads", "1", "--max-concurrent", "2", "--token-file", path)
    try:
        for target, method, body in [("/v1/render", "POST", SMALL), ("/v1/jobs", "POST", SMALL),
                                     ("/v1/examples", "GET", None),
                                     ("/v1/charts/speed-accuracy", "GET", None),
                                     ("/v1/jobs/0123", "GET", None), ("/metrics", "GET", None),
                                     ("/nowhere", "GET", None)]:
            expect_401(ask(server, method, target, body=body), f"{method} {target} without a token")
            expect_401(ask(server, method, target, token="wrong", body=body),
                       f"{method} {target} with a wrong token")
            expect_401(ask(server, method, target, token=ALPHA[:-1], body=body),
                       f"{method} {target} with a prefix of a token")
        expect_401(ask(server, "POST", "/v1/render", body=SMALL,
                       headers=[f"Authorization: Basic {ALPHA}"]), "Basic instead of Bearer")
        answer = ask(server, "POST", "/v1/render", token=ALPHA, body=SMALL)
        expect(answer, 200, "a render with the right token")
        expect(ask(server, "GET", "/v1/examples", token=BETA), 200, "the second token")
        expect(ask(server, "GET", "/v1/examples",
                   headers=[f"Authorization: bearer {BETA}"]), 200, "the scheme in lower case")
        check("probes and the page's files need no token")
        for target in ["/healthz", "/readyz", "/", "/app.js", "/style.css"]:
            expect(ask(server, "GET", target), 200, target)
        check("another token's job is 404, exactly like an unknown id")
        submitted = ask(server, "POST", "/v1/jobs", token=ALPHA, body=scene(16, 4))
        expect(submitted, 202, "a job")
        job = submitted.json()["id"]
        wait_until(lambda: ask(server, "GET", f"/v1/jobs/{job}", token=ALPHA).json()["state"]
                   == "done", "the job is done")
        unknown = "0" * len(job)
        for method, tail in [("GET", ""), ("HEAD", ""), ("GET", "/image"), ("HEAD", "/image"),
                             ("GET", "/events"), ("DELETE", "")]:
            theirs = ask(server, method, f"/v1/jobs/{job}{tail}", token=BETA)
            nobodys = ask(server, method, f"/v1/jobs/{unknown}{tail}", token=BETA)
            expect(theirs, 404, f"{method} another token's job{tail}")
            if method != "HEAD":
                if theirs.json()["error"]["code"] != nobodys.json()["error"]["code"] or \
                        theirs.body.replace(job.encode(), b"") != \
                        nobodys.body.replace(unknown.encode(), b""):
                    fail(f"{method} {tail}: {theirs.body!r} differs from {nobodys.body!r}")
        for method, tail, status in [("GET", "", 200), ("GET", "/image", 200),
                                     ("GET", "/events", 200), ("DELETE", "", 200)]:
            expect(ask(server, method, f"/v1/jobs/{job}{tail}", token=ALPHA), status,
                   f"{method} its own job{tail}")
        log = server.stderr()
        if f"token={fingerprint(ALPHA)}" not in log or "token=-" not in log:
            fail("the access log does not name the fingerprint, or - for no token")
        for secret in [ALPHA, BETA, "wrong"]:
            if secret in log:
                fail(f"a token is in the log: {secret}")
    finally:
        server.stop()
    check("/metrics is open with --metrics-public")
    server = Server(SERVER, "--threads", "1", "--metrics-public",
                    env=clean_env(TESSERA_TOKEN_FILE=path))
    try:
        expect(ask(server, "GET", "/metrics"), 200, "/metrics with --metrics-public")
        expect_401(ask(server, "GET", "/v1/examples"), "/v1/examples with --metrics-public")
    finally:
        server.stop()


def reload(folder):
    path = os.path.join(folder, "reloaded")
    write(path, f"{ALPHA}\n{BETA}\n")
    check("SIGHUP: a new token works, a removed one fails, a render in flight finishes")
    server = Server(SERVER, "--threads", "1", "--max-concurrent", "2", "--token-file", path)
    try:
        expect(ask(server, "GET", "/v1/examples", token=BETA), 200, "beta before")
        expect_401(ask(server, "GET", "/v1/examples", token=GAMMA), "gamma before")
        result = []
        long_render = threading.Thread(target=lambda: result.append(
            ask(server, "POST", "/v1/render", token=BETA, body=scene(96, 1024))))
        long_render.start()
        wait_until(lambda: "tessera_renders_in_flight 1" in
                   ask(server, "GET", "/metrics", token=ALPHA).body.decode(),
                   "the render is running")
        write(path, f"# beta left\n{ALPHA}\n{GAMMA}\n")
        server.process.send_signal(signal.SIGHUP)
        wait_until(lambda: "SIGHUP: 2 token(s)" in server.stderr(), "the reload is logged")
        running = not result  # the render is still tracing after the reload
        expect(ask(server, "GET", "/v1/examples", token=GAMMA), 200, "gamma after")
        expect_401(ask(server, "GET", "/v1/examples", token=BETA), "beta after")
        expect(ask(server, "GET", "/v1/examples", token=ALPHA), 200, "alpha after")
        long_render.join(HANG)
        if not result or result[0].status != 200:
            fail(f"the render in flight: {result[0].status if result else 'no answer'}")
        if not running:
            fail("the render ended before the reload: make it longer")
        print(f"  the render in flight outlived the reload and answered {result[0].status}"
              f" ({len(result[0].body)} bytes)")
        check("a reload that fails keeps the tokens in use, and says why")
        write(path, "# everyone left\n")
        server.process.send_signal(signal.SIGHUP)
        wait_until(lambda: "the tokens in use stay" in server.stderr(), "the failed reload")
        expect(ask(server, "GET", "/v1/examples", token=GAMMA), 200, "gamma after a failed reload")
        os.remove(path)
        server.process.send_signal(signal.SIGHUP)
        wait_until(lambda: server.stderr().count("the tokens in use stay") == 2,
                   "the second failed reload")
        expect(ask(server, "GET", "/v1/examples", token=ALPHA), 200, "alpha after a missing file")
        if not server.alive():
            fail("the server died on SIGHUP")
        for secret in [ALPHA, BETA, GAMMA]:
            if secret in server.stderr():
                fail("a token is on stderr")
    finally:
        code = server.stop()
        if code != 0:
            fail(f"exit {code} after SIGTERM")


if __name__ == "__main__":
    try:
        with tempfile.TemporaryDirectory() as folder:
            no_tokens()
            bad_files(folder)
            with_tokens(folder)
            reload(folder)
    except Failure as e:
        print(f"FAIL: {e}", file=sys.stderr)
        sys.exit(1)
    print("all token checks passed")
