#!/usr/bin/env python3
"""Kept scenes (issue 20, docs/http-api.md "Scenes") against the real tessera-server process:

- PUT /v1/scenes/ID checks the hash (422 scene_hash_mismatch naming both), refuses an id that
  is not 64 lowercase hex (400), takes a gzip body by the hash of its decoded bytes;
- PUT answers 201 then 200 with the same JSON; POST /v1/scenes finds the id itself; HEAD, GET
  and DELETE, and 404 scene_not_found after;
- an invalid scene is refused at upload with its JSON Pointer, and nothing is kept;
- a render by id (POST /v1/render and /v1/jobs with ?scene=ID and no body) gives the bytes of
  a render that sends the scene (PNG and PFM, with a region), and is checked against the same
  limits; a body with ?scene= is refused, an unknown id is 404 scene_not_found;
- under a small --scene-cache-mb the older of two scenes is evicted (the metrics count it), a
  scene a running job uses is not, and a scene over the budget is answered kept:false and
  still renders with a body;
- two concurrent uploads of one id build it once (one 201, one 200);
- X-Tessera-Version and X-Tessera-Build on every kind of answer, and /healthz's JSON;
- with --token-file, another token's scene is 404 to it;
- uploads while the server drains are 503 draining.

Run by ctest as:  python3 scenes_test.py TESSERA_SERVER
"""
import gzip
import hashlib
import json
import os
import signal
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "bench"))
import heavy_scene  # noqa: E402  (bench/heavy_scene.py: the terrain mesh as a JSON scene)
from raw_http import JSON, Failure, Server, build, check, exchange, fail, wait_until  # noqa: E402

SERVER = sys.argv[1]


def terrain(n, phase=0.0, samples=1, width=64, height=48):
    """A height-field mesh of 2 n^2 triangles (about 91 bytes of World each) as OBJ text."""
    return heavy_scene.terrain_cells(n, (width, height), phase, samples)


def sha(body):
    return hashlib.sha256(body).hexdigest()


def ask(server, method, target, body=None, headers=(), token=None):
    extra = list(headers)
    if token is not None:
        extra.append(f"Authorization: Bearer {token}")
    answer, _ = exchange(server.port, build(method, target, body, extra,
                                            length=body is not None))
    if answer is None:
        fail(f"{method} {target}: no answer")
    return answer


def expect(answer, status, what, code=None):
    if answer.status != status:
        fail(f"{what}: {answer.status}, not {status}: {answer.body[:300]!r}")
    if code is not None and answer.json()["error"]["code"] != code:
        fail(f"{what}: code {answer.json()['error']['code']}, not {code}")


def metrics(server):
    text = ask(server, "GET", "/metrics").body.decode()
    values = {}
    for line in text.splitlines():
        if line and not line.startswith("#"):
            name, value = line.rsplit(" ", 1)
            values[name] = float(value)
    return values


def put(server, body, token=None, headers=JSON):
    return ask(server, "PUT", f"/v1/scenes/{sha(body)}", body, headers, token)


def render_by_id(server, scene_id, query="", token=None):
    return ask(server, "POST", f"/v1/render?scene={scene_id}{query}", token=token)


SMALL = terrain(20)           # 800 triangles
OTHER = terrain(20, phase=1)  # as small, other bytes


def hash_and_routes():
    server = Server(SERVER, "--threads", "1")
    try:
        check("PUT with the hash of other bytes: 422 scene_hash_mismatch naming both hashes")
        wrong = sha(OTHER)
        answer = ask(server, "PUT", f"/v1/scenes/{wrong}", SMALL, JSON)
        expect(answer, 422, "a wrong hash", "scene_hash_mismatch")
        message = answer.json()["error"]["message"]
        if wrong not in message or sha(SMALL) not in message:
            fail(f"the message does not name both hashes: {message}")
        for scene_id in [wrong, sha(SMALL)]:
            expect(ask(server, "HEAD", f"/v1/scenes/{scene_id}"), 404, "HEAD after a mismatch")

        check("an id that is not 64 lowercase hex digits: 400 bad_scene_id")
        for bad in [sha(SMALL).upper(), sha(SMALL)[:-1], "x" * 64]:
            expect(ask(server, "PUT", f"/v1/scenes/{bad}", SMALL, JSON), 400, bad, "bad_scene_id")
            expect(ask(server, "GET", f"/v1/scenes/{bad}"), 400, f"GET {bad}", "bad_scene_id")

        check("PUT: 201 with the scene's JSON, then 200 with the same; GET and HEAD the same")
        first = put(server, SMALL)
        expect(first, 201, "the first PUT")
        kept = first.json()
        fields = {"id", "width", "height", "triangles", "build_ms", "bytes", "kept", "samples",
                  "lights", "warnings"}
        if set(kept) != fields:
            fail(f"the fields: {sorted(kept)}")
        if kept["warnings"] != []:
            fail(f"warnings of a scene that has none: {kept['warnings']}")
        if (kept["id"], kept["width"], kept["height"], kept["triangles"], kept["kept"],
                kept["samples"], kept["lights"]) != (sha(SMALL), 64, 48, 800, True, 1, 1):
            fail(f"the answer: {kept}")
        if not 800 * 20 < kept["bytes"] < 800 * 1000:
            fail(f"bytes {kept['bytes']} for 800 triangles")
        if first.header("location") != f"/v1/scenes/{sha(SMALL)}":
            fail(f"Location: {first.header('location')}")
        again = put(server, SMALL)
        expect(again, 200, "the second PUT")
        if again.json() != kept:
            fail(f"the second PUT answered {again.json()}, not {kept}")
        got = ask(server, "GET", f"/v1/scenes/{sha(SMALL)}")
        expect(got, 200, "GET")
        if got.json() != kept:
            fail(f"GET answered {got.json()}")
        head = ask(server, "HEAD", f"/v1/scenes/{sha(SMALL)}")
        expect(head, 200, "HEAD")
        if head.body:
            fail("HEAD has a body")
        if metrics(server)["tessera_scene_builds_total"] != 1:
            fail("two PUTs of one scene built it twice")

        check("POST /v1/scenes finds the id itself (Location); a gzip body is hashed decoded")
        posted = ask(server, "POST", "/v1/scenes", OTHER, JSON)
        expect(posted, 201, "POST /v1/scenes")
        if posted.json()["id"] != sha(OTHER) or \
                posted.header("location") != f"/v1/scenes/{sha(OTHER)}":
            fail(f"POST: {posted.json()['id']}, Location {posted.header('location')}")
        third = terrain(20, phase=2)
        zipped = ask(server, "PUT", f"/v1/scenes/{sha(third)}", gzip.compress(third),
                     JSON + ["Content-Encoding: gzip"])
        expect(zipped, 201, "a gzip body under the hash of its decoded bytes")

        check("DELETE forgets it: 200, then HEAD, GET and DELETE 404 scene_not_found")
        expect(ask(server, "DELETE", f"/v1/scenes/{sha(SMALL)}"), 200, "DELETE")
        expect(ask(server, "HEAD", f"/v1/scenes/{sha(SMALL)}"), 404, "HEAD after DELETE")
        gone = ask(server, "GET", f"/v1/scenes/{sha(SMALL)}")
        expect(gone, 404, "GET after DELETE", "scene_not_found")
        if f"PUT /v1/scenes/{sha(SMALL)}" not in gone.json()["error"]["message"]:
            fail(f"the 404 does not say to upload again: {gone.json()}")
        expect(ask(server, "DELETE", f"/v1/scenes/{sha(SMALL)}"), 404, "DELETE again",
               "scene_not_found")

        check("an invalid scene is refused at upload with its pointer, and nothing is kept")
        builds = metrics(server)["tessera_scene_builds_total"]
        invalid = json.dumps({"image": {"width": 8, "height": 8},
                              "objects": [{"type": "sphere", "center": [0, 0, 0],
                                           "radius": -1}]}).encode()
        refused = put(server, invalid)
        expect(refused, 422, "an invalid scene", "invalid_scene")
        if refused.json()["error"].get("path") != "/objects/0/radius":
            fail(f"the pointer: {refused.json()['error']}")
        expect(ask(server, "HEAD", f"/v1/scenes/{sha(invalid)}"), 404, "HEAD of the invalid one")
        expect(put(server, b"{not json"), 400, "malformed JSON", "malformed_json")
        after = metrics(server)
        if after["tessera_scene_builds_total"] != builds or after["tessera_scene_cache_scenes"] != 2:
            fail(f"an invalid scene was built or kept: {after}")
    finally:
        server.stop()


def renders_by_id():
    server = Server(SERVER, "--threads", "1", "--max-pixels", "1000")
    try:
        scene = terrain(20, samples=2)
        expect(put(server, scene), 201, "the upload")
        check("a render by id gives the bytes of a render with the scene (PNG, PFM, a region)")
        for query in ["&format=png&region=3,5,30,20", "&format=pfm&region=10,0,20,30",
                      "&region=0,0,10,10"]:
            by_id = render_by_id(server, sha(scene), query)
            expect(by_id, 200, f"by id {query}")
            sent = ask(server, "POST", "/v1/render?" + query[1:], scene, JSON)
            expect(sent, 200, f"with the body {query}")
            if by_id.body != sent.body or by_id.header("content-type") != \
                    sent.header("content-type"):
                fail(f"{query}: {len(by_id.body)} bytes by id, {len(sent.body)} with the body")
        check("a job by id: the same image")
        job = ask(server, "POST", f"/v1/jobs?scene={sha(scene)}&region=3,5,30,20")
        expect(job, 202, "POST /v1/jobs?scene=")
        job_id = job.json()["id"]
        wait_until(lambda: ask(server, "GET", f"/v1/jobs/{job_id}").json()["state"] == "done",
                   "the job is done")
        image = ask(server, "GET", f"/v1/jobs/{job_id}/image")
        sent = ask(server, "POST", "/v1/render?region=3,5,30,20", scene, JSON)
        if image.body != sent.body:
            fail("the job's image differs from a render with the body")

        check("the kept scene's limits and image: the same refusals as with the body")
        for query, status in [("&region=0,0,40,30", 413), ("&region=60,40,10,10", 400),
                              ("", 413)]:
            by_id = render_by_id(server, sha(scene), query)
            sent = ask(server, "POST", "/v1/render" + ("?" + query[1:] if query else ""), scene,
                       JSON)
            expect(by_id, status, f"by id {query!r}")
            if by_id.json() != sent.json():
                fail(f"{query!r}: {by_id.json()} by id, {sent.json()} with the body")

        check("a body with ?scene=: 400 naming both; an unknown id: 404 scene_not_found")
        for target in ["/v1/render", "/v1/jobs"]:
            both = ask(server, "POST", f"{target}?scene={sha(scene)}&region=0,0,8,8", scene, JSON)
            expect(both, 400, f"{target}: a body and ?scene=")
            message = both.json()["error"]["message"]
            if "scene=" not in message or "body" not in message:
                fail(f"the message does not name both: {message}")
            unknown = ask(server, "POST", f"{target}?scene={sha(b'nothing')}&region=0,0,8,8")
            expect(unknown, 404, f"{target}: an unknown id", "scene_not_found")
            if "PUT /v1/scenes/" not in unknown.json()["error"]["message"]:
                fail(f"the 404 does not say to upload: {unknown.json()}")
        expect(render_by_id(server, "abc"), 400, "a malformed id", "bad_scene_id")
    finally:
        server.stop()


def eviction():
    # 1 MiB: room for one scene of 7200 triangles (about 660 KB of World), not two.
    server = Server(SERVER, "--threads", "1", "--max-concurrent", "2", "--scene-cache-mb", "1")
    try:
        older, newer = terrain(60, samples=4096), terrain(60, phase=1)
        check("a scene a running job uses is not evicted: the newer one is answered kept:false")
        expect(put(server, older), 201, "the older scene")
        job = ask(server, "POST", f"/v1/jobs?scene={sha(older)}")
        expect(job, 202, "a long job of the older scene")
        job_id = job.json()["id"]
        wait_until(lambda: ask(server, "GET", f"/v1/jobs/{job_id}").json()["state"] == "running",
                   "the job runs")
        busy = put(server, newer)
        expect(busy, 201, "the newer scene while the older is in use")
        if busy.json()["kept"] is not False:
            fail(f"kept while the only room is in use: {busy.json()}")
        expect(ask(server, "HEAD", f"/v1/scenes/{sha(older)}"), 200, "the scene in use")
        if metrics(server)["tessera_scene_cache_evictions_total"] != 0:
            fail("a scene in use was evicted")
        ask(server, "DELETE", f"/v1/jobs/{job_id}")
        wait_until(lambda: ask(server, "GET", f"/v1/jobs/{job_id}").json()["state"] ==
                   "cancelled", "the job is cancelled")

        check("two scenes that do not both fit: the older is evicted, the metrics count it")
        before = metrics(server)
        expect(put(server, newer), 201, "the newer scene again")
        after = metrics(server)
        if after["tessera_scene_cache_evictions_total"] != 1:
            fail(f"evictions: {after['tessera_scene_cache_evictions_total']}")
        if after["tessera_scene_cache_scenes"] != 1 or \
                after["tessera_scene_cache_budget_bytes"] != 1 << 20 or \
                not 0 < after["tessera_scene_cache_bytes"] <= 1 << 20:
            fail(f"the gauges: {after}")
        expect(ask(server, "HEAD", f"/v1/scenes/{sha(older)}"), 404, "the evicted scene")
        expect(render_by_id(server, sha(older), "&region=0,0,8,8"), 404, "a render of it",
               "scene_not_found")
        expect(render_by_id(server, sha(newer), "&region=0,0,8,8"), 200, "a render of the newer")
        final = metrics(server)
        if final["tessera_scene_cache_misses_total"] < before["tessera_scene_cache_misses_total"] + 3:
            fail("the misses (an upload that built, HEAD and render of the evicted) not counted")
        if final["tessera_scene_cache_hits_total"] < before["tessera_scene_cache_hits_total"] + 1:
            fail("the hit (the render of the newer) not counted")

        check("a scene over the budget: 201 kept:false, not kept, still rendered with a body")
        huge = terrain(80)  # 12800 triangles: over 1 MiB
        answer = put(server, huge)
        expect(answer, 201, "the scene over the budget")
        if answer.json()["kept"] is not False or answer.json()["bytes"] <= 1 << 20:
            fail(f"the answer: {answer.json()}")
        expect(ask(server, "HEAD", f"/v1/scenes/{sha(huge)}"), 404, "HEAD of it")
        expect(ask(server, "POST", "/v1/render?region=0,0,16,16", huge, JSON), 200,
               "a render of it with the body")
        expect(ask(server, "HEAD", f"/v1/scenes/{sha(newer)}"), 200, "the newer, still kept")
    finally:
        server.stop()


def concurrent_uploads():
    check("two concurrent uploads of one id build it once: one 201, one 200")
    server = Server(SERVER, "--threads", "1", "--max-concurrent", "2")
    try:
        scene = terrain(150)  # 45000 triangles, about 1.4 MB: a parse and build to overlap
        builds = metrics(server)["tessera_scene_builds_total"]
        data = build("PUT", f"/v1/scenes/{sha(scene)}", scene, JSON)
        statuses = []
        # Both bodies arrive at about the same moment: the second finds the first building.
        barrier = threading.Barrier(2)

        def upload():
            barrier.wait()
            answer, _ = exchange(server.port, data)
            statuses.append(answer.status if answer else None)

        threads = [threading.Thread(target=upload) for _ in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        if sorted(statuses, key=str) != [200, 201]:
            fail(f"statuses {statuses}")
        if metrics(server)["tessera_scene_builds_total"] != builds + 1:
            fail(f"built {metrics(server)['tessera_scene_builds_total'] - builds} times")
    finally:
        server.stop()


def versions():
    check("X-Tessera-Version and X-Tessera-Build on every answer; /healthz names them")
    server = Server(SERVER, "--threads", "1")
    try:
        health = ask(server, "GET", "/healthz")
        body = health.json()
        if body.get("status") != "ok" or not body.get("version") or \
                not body.get("build", "").startswith("renderer "):
            fail(f"/healthz: {body}")
        answers = {
            "/healthz": health,
            "a 404 route": ask(server, "GET", "/nope"),
            "a 405": ask(server, "PATCH", "/v1/render"),
            "a 422": ask(server, "PUT", f"/v1/scenes/{sha(b'x')}", SMALL, JSON),
            "a 404 scene": ask(server, "HEAD", f"/v1/scenes/{sha(b'x')}"),
            "an upload": put(server, SMALL),
            "a render by id": render_by_id(server, sha(SMALL), "&region=0,0,4,4"),
            "the metrics": ask(server, "GET", "/metrics"),
        }
        # A request cpp-httplib refuses by itself, before any handler.
        raw, _ = exchange(server.port, b"GET /healthz HTTP/9.9\r\nHost: 127.0.0.1\r\n\r\n")
        answers["a library 400"] = raw
        for what, answer in answers.items():
            if answer is None:
                fail(f"{what}: no answer")
            if answer.header("x-tessera-version") != body["version"] or \
                    answer.header("x-tessera-build") != body["build"]:
                fail(f"{what} ({answer.status}): version {answer.header('x-tessera-version')!r},"
                     f" build {answer.header('x-tessera-build')!r}")
    finally:
        server.stop()


def tokens():
    check("with tokens: another token's scene is 404 to it; each forgets only its own")
    alpha, beta = "alpha-" + "a" * 30, "beta-" + "b" * 30
    with tempfile.TemporaryDirectory() as folder:
        path = os.path.join(folder, "tokens")
        with open(path, "w") as f:
            f.write(f"{alpha}\n{beta}\n")
        server = Server(SERVER, "--threads", "1", "--token-file", path)
        try:
            target = f"/v1/scenes/{sha(SMALL)}"
            expect(put(server, SMALL), 401, "an upload without a token", "unauthorized")
            expect(put(server, SMALL, token=alpha), 201, "alpha's upload")
            expect(ask(server, "HEAD", target, token=alpha), 200, "alpha's HEAD")
            expect(ask(server, "HEAD", target, token=beta), 404, "beta's HEAD")
            expect(ask(server, "GET", target, token=beta), 404, "beta's GET", "scene_not_found")
            expect(render_by_id(server, sha(SMALL), "&region=0,0,4,4", token=beta), 404,
                   "beta's render", "scene_not_found")
            expect(ask(server, "DELETE", target, token=beta), 404, "beta's DELETE")
            expect(render_by_id(server, sha(SMALL), "&region=0,0,4,4", token=alpha), 200,
                   "alpha's render")
            expect(put(server, SMALL, token=beta), 201, "beta's upload: new to beta")
            expect(ask(server, "DELETE", target, token=beta), 200, "beta's DELETE of its own")
            expect(ask(server, "HEAD", target, token=alpha), 200, "alpha's, after beta's DELETE")
        finally:
            server.stop()


def draining():
    check("uploads while draining: 503 draining, like renders")
    server = Server(SERVER, "--threads", "1", "--drain-timeout-s", "60")
    try:
        long = terrain(20, samples=4096)
        expect(put(server, long), 201, "the upload")
        job = ask(server, "POST", f"/v1/jobs?scene={sha(long)}")
        expect(job, 202, "a long job")
        job_id = job.json()["id"]
        wait_until(lambda: ask(server, "GET", f"/v1/jobs/{job_id}").json()["state"] == "running",
                   "the job runs")
        server.process.send_signal(signal.SIGTERM)
        wait_until(lambda: ask(server, "GET", "/readyz").status == 503, "the server drains")
        for method, target in [("PUT", f"/v1/scenes/{sha(OTHER)}"), ("POST", "/v1/scenes")]:
            refused = ask(server, method, target, OTHER, JSON)
            expect(refused, 503, f"{method} {target} while draining", "draining")
        expect(ask(server, "HEAD", f"/v1/scenes/{sha(long)}"), 200, "HEAD while draining")
    finally:
        server.stop()  # the second signal cancels the job


def main():
    started = time.monotonic()
    try:
        hash_and_routes()
        renders_by_id()
        eviction()
        concurrent_uploads()
        versions()
        tokens()
        draining()
    except Failure as e:
        print(f"FAIL: {e}")
        return 1
    print(f"all checks passed in {time.monotonic() - started:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
