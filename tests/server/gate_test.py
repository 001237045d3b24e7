#!/usr/bin/env python3
"""The request gate of the real tessera-server process, over raw HTTP (issue 18):

- a Range of more than one range is refused 416 before routing, on GET and HEAD, with a small
  body and no growth of memory (cpp-httplib built a 206 of ~100 MB from an 8 KB header);
  a single range is still served;
- a state-changing request that a browser marks as another site's (an Origin that is not the
  server's own, "null", Sec-Fetch-Site cross-site or same-site) is refused 403 cross_origin,
  whatever its Content-Type (forms, text/plain); curl's request (a form Content-Type and no
  Origin) and this server's own page are not;
- on a loopback bind, a Host that does not name the loopback (DNS rebinding) is refused 400
  bad_host; --allowed-host and TESSERA_ALLOWED_HOSTS allow others; on another bind the Host is
  not checked;
- a missing chart's 404 names no path of the server's machine.

Run by ctest as:  python3 gate_test.py TESSERA_SERVER SOURCE_DIR
"""
import json
import os
import re
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from raw_http import HANG, Failure, Server, build, check, clean_env, exchange, fail  # noqa: E402

SERVER = sys.argv[1]
SOURCE = sys.argv[2]
CHARTS = os.path.join(SOURCE, "docs", "charts")
CHART = "/v1/charts/speed-accuracy"

SCENE = json.dumps({
    "image": {"width": 4, "height": 4},
    "lights": [{"type": "point", "position": [-3, 4, -5]}],
    "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1}],
}).encode()


def ask(server, method, target, headers=(), body=None, host=None):
    """The answer to one request; `host` replaces the Host: 127.0.0.1 that build() sends."""
    data = build(method, target, body, headers, length=body is not None)
    if host is not None:
        data = data.replace(b"Host: 127.0.0.1\r\n", f"Host: {host}\r\n".encode(), 1)
    answer, seconds = exchange(server.port, data)
    if answer is None:
        fail(f"{method} {target}: no answer")
    return answer, seconds


def expect_error(answer, status, code, what):
    if answer.status != status:
        fail(f"{what}: {answer.status}, not {status}: {answer.body[:200]!r}")
    try:
        got = answer.json()["error"]["code"]
    except (ValueError, KeyError, TypeError):
        fail(f"{what}: not the error body: {answer.body[:200]!r}")
    if got != code:
        fail(f"{what}: code {got}, not {code}")


def ranges():
    check("an 8 KB Range of many ranges: 416 at once on GET and HEAD, small, memory flat")
    server = Server(SERVER, "--threads", "1", "--charts-dir", CHARTS)
    try:
        whole, _ = ask(server, "GET", CHART)
        if whole.status != 200 or len(whole.body) < 10000:
            fail(f"the chart: {whole.status}, {len(whole.body)} bytes")
        header = "Range: bytes=" + ",".join(["0-"] * 2700)  # 8 KB: under the line limit of 8192
        before = server.rss_mb()
        for round_ in range(10):
            for method in ["GET", "HEAD"]:
                answer, seconds = ask(server, method, CHART, [header])
                if answer.status != 416:
                    fail(f"{method}: {answer.status} ({len(answer.body)} bytes), not 416")
                if method == "GET":
                    expect_error(answer, 416, "bad_range", method)
                length = int(answer.header("content-length") or 0)
                if length > 1024 or len(answer.body) > 1024:
                    fail(f"{method}: an answer of {length} bytes")
                if seconds > 5:
                    fail(f"{method}: answered after {seconds:.1f} s")
        grown = server.rss_mb() - before
        print(f"  20 refusals: {length} bytes each, RSS {before:.1f} -> {server.rss_mb():.1f} MB,"
              f" peak {server.peak_rss_mb():.1f} MB")
        # One such answer was ~160 MB before the fix. Under a sanitizer freed memory waits in
        # its quarantine and stack frames are larger, so RSS says nothing there; the answers'
        # sizes above still do.
        if os.environ.get("TESSERA_SANITIZER"):
            print(f"  (RSS not bounded under {os.environ['TESSERA_SANITIZER']} sanitizers)")
        elif grown > 32:
            fail(f"RSS grew {grown:.1f} MB over 20 refused requests")
        check("a single range is still served")
        part, _ = ask(server, "GET", CHART, ["Range: bytes=0-99"])
        if part.status != 206 or part.body != whole.body[:100]:
            fail(f"bytes=0-99: {part.status}, {len(part.body)} bytes")
        if not server.alive():
            fail("the server died")
    finally:
        server.stop()


def origins():
    check("cross-site state changes are refused 403; curl and the page's own origin are not")
    server = Server(SERVER, "--threads", "1")
    own = f"127.0.0.1:{server.port}"
    try:
        evil = "Origin: http://evil.example"
        refused = [
            ("a form", ["Content-Type: application/x-www-form-urlencoded", evil]),
            ("text/plain", ["Content-Type: text/plain", evil]),
            ("multipart", ["Content-Type: multipart/form-data; boundary=x", evil]),
            ("Origin: null", ["Content-Type: text/plain", "Origin: null"]),
            ("another port of localhost", [f"Origin: http://127.0.0.1:{server.port + 1}"]),
            ("Sec-Fetch-Site: cross-site", ["Content-Type: text/plain",
                                            "Sec-Fetch-Site: cross-site"]),
            ("Sec-Fetch-Site: same-site", ["Sec-Fetch-Site: same-site"]),
        ]
        for what, headers in refused:
            for target in ["/v1/render", "/v1/jobs"]:
                answer, _ = ask(server, "POST", target, headers, SCENE, host=own)
                expect_error(answer, 403, "cross_origin", f"{what} to {target}")
        answer, _ = ask(server, "DELETE", "/v1/jobs/abc", [evil], host=own)
        expect_error(answer, 403, "cross_origin", "DELETE from another origin")
        allowed = [
            ("curl --data-binary", ["Content-Type: application/x-www-form-urlencoded",
                                    "User-Agent: curl/7.88.1", "Accept: */*"]),
            ("the page's own origin", ["Content-Type: application/json",
                                       f"Origin: http://{own}", "Sec-Fetch-Site: same-origin"]),
            ("Sec-Fetch-Site: none", ["Content-Type: application/json", "Sec-Fetch-Site: none"]),
        ]
        for what, headers in allowed:
            answer, _ = ask(server, "POST", "/v1/render", headers, SCENE, host=own)
            if answer.status != 200:
                fail(f"{what}: {answer.status}: {answer.body[:200]!r}")
        # Reading is not refused: a browser does not let another origin read the answer.
        answer, _ = ask(server, "GET", "/healthz", [evil, "Sec-Fetch-Site: cross-site"], host=own)
        if answer.status != 200:
            fail(f"GET from another origin: {answer.status}")
    finally:
        server.stop()


def hosts():
    check("a loopback bind answers only loopback Host names, and those allowed")
    server = Server(SERVER, "--threads", "1")
    try:
        for host in ["evil.example", f"evil.example:{server.port}", "127.0.0.1.evil.example",
                     "localhost.evil.example", "10.1.2.3"]:
            answer, _ = ask(server, "GET", "/healthz", host=host)
            expect_error(answer, 400, "bad_host", f"Host: {host}")
            if host.encode() in answer.body:
                fail("the refusal quotes the Host")
            answer, _ = ask(server, "POST", "/v1/render", ["Content-Type: application/json"],
                            SCENE, host=host)
            expect_error(answer, 400, "bad_host", f"POST with Host: {host}")
        for host in ["127.0.0.1", f"127.0.0.1:{server.port}", f"localhost:{server.port}",
                     "LocalHost", "[::1]:9", "127.9.8.7"]:
            answer, _ = ask(server, "GET", "/healthz", host=host)
            if answer.status != 200:
                fail(f"Host: {host}: {answer.status}")
    finally:
        server.stop()
    server = Server(SERVER, "--threads", "1", "--allowed-host", "render.test",
                    "--allowed-host", "tiles.test")
    try:
        for host in ["render.test", "render.test:8080", "TILES.test", "localhost"]:
            answer, _ = ask(server, "GET", "/healthz", host=host)
            if answer.status != 200:
                fail(f"--allowed-host: Host: {host}: {answer.status}")
        answer, _ = ask(server, "GET", "/healthz", host="other.test")
        expect_error(answer, 400, "bad_host", "a Host not allowed")
    finally:
        server.stop()
    server = Server(SERVER, "--threads", "1",
                    env=clean_env(TESSERA_ALLOWED_HOSTS="a.test, b.test"))
    try:
        for host in ["a.test", "b.test:1"]:
            answer, _ = ask(server, "GET", "/healthz", host=host)
            if answer.status != 200:
                fail(f"TESSERA_ALLOWED_HOSTS: Host: {host}: {answer.status}")
    finally:
        server.stop()
    check("on a bind that is not the loopback, any Host is answered (and a warning printed)")
    server = Server(SERVER, "--threads", "1", "--host", "0.0.0.0")
    try:
        answer, _ = ask(server, "GET", "/healthz", host="render.example")
        if answer.status != 200:
            fail(f"--host 0.0.0.0, Host: render.example: {answer.status}")
        if "warning" not in server.stderr() or "--token-file" not in server.stderr():
            fail(f"no warning without tokens: {server.stderr()!r}")
    finally:
        server.stop()


def no_paths():
    check("a missing chart's 404 names no path of the server")
    with tempfile.TemporaryDirectory() as empty:
        server = Server(SERVER, "--threads", "1", "--charts-dir", empty)
        try:
            answer, _ = ask(server, "GET", CHART)
            expect_error(answer, 404, "not_found", "no chart")
            message = answer.json()["error"]["message"]
            if empty in message or re.search(r"(^|\s)/[A-Za-z]", message):
                fail(f"the 404 names a path: {message}")
            print(f"  {message}")
        finally:
            server.stop()


if __name__ == "__main__":
    started = time.monotonic()
    try:
        ranges()
        origins()
        hosts()
        no_paths()
    except Failure as e:
        print(f"FAIL: {e}", file=sys.stderr)
        sys.exit(1)
    print(f"all gate checks passed in {time.monotonic() - started:.1f} s (bound {HANG} s each)")
