#!/usr/bin/env python3
"""Faults, against the real tessera-server process:

- a client that disconnects mid-render: the render is cancelled (tessera_renders_total
  {outcome="cancelled"}), its slot is free again (a render that was refused 503 for want of
  that slot is now served), and the access log says 499;
- a job cancelled at every state: queued, running, done, failed, and cancelled again; DELETE
  never changes a finished job, and leaves no slot or queue place taken;
- SIGTERM with many renders and jobs in flight: every answer in flight completes (whole PNGs,
  their IEND chunk last), the jobs end done, new work gets 503 draining, exit 0.

Run by ctest as:  python3 faults_test.py TESSERA_SERVER
Waits are generous and only catch hangs; nothing here asserts a speed.
"""
import json
import os
import re
import signal
import socket
import sys
import threading

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from raw_http import (HANG, JSON, Failure, Server, build, check, exchange, fail, get,  # noqa: E402
                      post, wait_until)

SERVER = sys.argv[1]


def scene(width, height, samples):
    return json.dumps({
        "image": {"width": width, "height": height},
        "camera": {"position": [0, 0, -4], "look_at": [0, 0, 0], "fov": 50},
        "render": {"samples": samples, "background": [0.2, 0.3, 0.4]},
        "lights": [{"type": "point", "position": [-3, 4, -5]}],
        "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1}],
    }).encode()


LONG = scene(256, 256, 4096)  # minutes of tracing; its tile rows are short
SMALL = scene(8, 8, 1)


def metrics(server):
    """One /metrics snapshot: sample name -> value (sums over one read cannot tear)."""
    text = get(server.port, "/metrics").body.decode()
    return {m.group(1): float(m.group(2)) for m in re.finditer(r"^(\S+) (\S+)$", text, re.M)}


def metric(server, sample):
    return metrics(server).get(sample, -1)


def job_state(server, job):
    return get(server.port, f"/v1/jobs/{job}").json()


def submit(server, body):
    answer = post(server.port, "/v1/jobs", body, JSON)
    if answer.status != 202:
        fail(f"POST /v1/jobs: {answer.status} {answer.body[:200]!r}")
    return answer.json()["id"]


def delete(server, job):
    answer, _ = exchange(server.port, build("DELETE", f"/v1/jobs/{job}", None, length=False))
    if answer is None or answer.status != 200:
        fail(f"DELETE {job}: {answer.status if answer else 'no answer'}")
    return answer.json()


def png_whole(data):
    return data[:8] == b"\x89PNG\r\n\x1a\n" and data[-12:-4] == b"\x00\x00\x00\x00IEND"


def disconnect_frees_the_slot():
    check("a client that disconnects mid-render: cancelled, its slot free, logged 499")
    server = Server(SERVER, "--threads", "1", "--max-concurrent", "1", "--max-queue", "0")
    try:
        s = socket.create_connection(("127.0.0.1", server.port))
        s.sendall(build("POST", "/v1/render", LONG, JSON, close=False))
        wait_until(lambda: metric(server, "tessera_renders_in_flight") == 1, "the render runs")
        # The one slot is taken: another render is refused now...
        answer = post(server.port, "/v1/render", SMALL, JSON)
        if answer.status != 503 or not answer.header("Retry-After"):
            fail(f"a second render while the slot is taken: {answer.status}")
        s.close()
        wait_until(lambda: metric(server, "tessera_renders_in_flight") == 0,
                   "the render stops after its client left")
        cancelled = metric(server, 'tessera_renders_total{outcome="cancelled"}')
        if cancelled != 1:
            fail(f"renders cancelled: {cancelled}, expected 1")
        # ... and served once the client that held it has gone.
        answer = post(server.port, "/v1/render", SMALL, JSON)
        if answer.status != 200 or not png_whole(answer.body):
            fail(f"a render after the slot was freed: {answer.status}")
        if metric(server, "tessera_render_queue_length") != 0:
            fail("a queue place is still taken")
        wait_until(lambda: " POST /v1/render 499 " in server.stderr(), "the 499 is logged")
    finally:
        server.stop()


def cancel_at_every_state():
    check("a job cancelled at every state: queued, running, done, failed, cancelled")
    server = Server(SERVER, "--threads", "1", "--max-concurrent", "1", "--max-queue", "4")
    try:
        running = submit(server, LONG)
        queued = submit(server, LONG)
        wait_until(lambda: job_state(server, running)["state"] == "running", "the first runs")
        if job_state(server, queued)["state"] != "queued":
            fail("the second job is not queued behind the first")
        status = delete(server, queued)
        if status["state"] != "cancelled" or status["tiles_done"] != 0:
            fail(f"DELETE of a queued job: {status}")
        status = delete(server, running)
        if status["state"] != "cancelled" or status.get("error"):
            fail(f"DELETE of a running job: {status}")
        status = delete(server, running)
        if status["state"] != "cancelled":
            fail(f"DELETE of a cancelled job: {status}")
        done = submit(server, SMALL)
        wait_until(lambda: job_state(server, done)["state"] == "done", "the small job is done")
        status = delete(server, done)
        if status["state"] != "done" or status["progress"] != 1.0:
            fail(f"DELETE of a done job changed it: {status}")
        image = get(server.port, f"/v1/jobs/{done}/image")
        if image.status != 200 or not png_whole(image.body):
            fail("the done job's image is gone after DELETE")
        # Nothing is left holding a slot or a queue place: a render is served at once.
        wait_until(lambda: metric(server, "tessera_renders_in_flight") == 0, "nothing runs")
        if metric(server, "tessera_render_queue_length") != 0:
            fail("a queue place is still taken")
        if post(server.port, "/v1/render", SMALL, JSON).status != 200:
            fail("a render after the cancels")
    finally:
        server.stop()
    server = Server(SERVER, "--threads", "1", "--render-timeout-s", "1")
    try:
        failed = submit(server, LONG)
        wait_until(lambda: job_state(server, failed)["state"] == "failed", "the job fails")
        status = delete(server, failed)
        if status["state"] != "failed" or status["error"]["code"] != "render_timeout":
            fail(f"DELETE of a failed job changed it: {status}")
    finally:
        server.stop()


def sigterm_under_load():
    check("SIGTERM with 6 renders and 6 jobs in flight: every answer whole, exit 0")
    server = Server(SERVER, "--threads", "1", "--max-concurrent", "2", "--drain-timeout-s", "60")
    renders = {}
    body = scene(96, 96, 64)

    def render(i):
        renders[i] = exchange(server.port, build("POST", "/v1/render", body, JSON), bound=HANG * 2)

    threads = [threading.Thread(target=render, args=(i,)) for i in range(6)]
    for t in threads:
        t.start()
    jobs = [submit(server, body) for _ in range(6)]

    def accepted():
        """Renders and jobs the server has taken: tracing, waiting, or ended. One counter:
        a sum of the gauges and the outcomes, read at different moments, counts a render
        that moves between them twice (it let this wait end with one render not yet in)."""
        return metric(server, "tessera_renders_accepted_total")

    # Every request in before the signal (a render thread may not have sent its request yet,
    # and one sent after the signal is rightly refused).
    wait_until(lambda: accepted() == 12, "the 6 renders and 6 jobs are taken")
    server.process.send_signal(signal.SIGTERM)
    wait_until(lambda: get(server.port, "/readyz").status == 503, "/readyz says draining")
    refused = post(server.port, "/v1/render", SMALL, JSON)
    if refused.status != 503 or refused.json()["error"]["code"] != "draining":
        fail(f"new work during the drain: {refused.status}")
    for job in jobs:
        # One status read per try: two reads could see "queued" then "running" and pass.
        wait_until(lambda: job_state(server, job)["state"] not in ("queued", "running"),
                   f"job {job} ends")
        if job_state(server, job)["state"] != "done":
            fail(f"job {job} did not finish: {job_state(server, job)}")
        if not png_whole(get(server.port, f"/v1/jobs/{job}/image").body):
            fail(f"job {job}: its image is not a whole PNG")
    for t in threads:
        t.join()
    for i, (answer, _) in sorted(renders.items()):
        if answer is None or answer.status != 200 or not png_whole(answer.body):
            fail(f"render {i} in flight: {answer.status if answer else 'no answer'}")
    code = server.process.wait(HANG)
    if code != 0:
        fail(f"exit status {code} after SIGTERM")


if __name__ == "__main__":
    try:
        disconnect_frees_the_slot()
        cancel_at_every_state()
        sigterm_under_load()
    except Failure as e:
        print(f"FAIL: {e}", file=sys.stderr)
        sys.exit(1)
    print("all fault checks passed")
