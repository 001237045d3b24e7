#!/usr/bin/env python3
"""Faults, against the real tessera-server process:

- a client that disconnects mid-render: the render is cancelled (tessera_renders_total
  {outcome="cancelled"}), its slot is free again (a render that was refused 503 for want of
  that slot is now served), and the access log says 499;
- a job cancelled at every state: queued, running, done, failed, and cancelled again; DELETE
  never changes a finished job, and leaves no slot or queue place taken;
- SIGTERM with many renders and jobs in flight: every answer in flight completes (whole PNGs,
  their IEND chunk last), the jobs end done, new work gets 503 draining, exit 0;
- the image of an unfinished job: one encoded snapshot shared by every GET and HEAD (at most
  one encode a second while tiles come in, one in all for a queued or cancelled-in-queue
  job), a slow reader cut off after the answer's write time (--request-timeout-s), and image
  answers beyond the cap in flight refused 503 with Retry-After;
- bodies in flight bounded by memory: many large (and gzip) bodies held open at once take
  their bytes from one budget; those beyond it get 503 with Retry-After, and the server's
  memory stays within the budget and a bounded overhead;
- the time limit: a render stopped by --render-timeout-s answers 413 render_timeout, and a
  DELETE ends a running job within a second;
- a tiny scene whose one pixel branches into 2^31 rays (38 parallel planes that reflect and
  transmit at full weight, max_depth 30, min_weight 0): the time limit, DELETE, a client gone
  and SIGTERM's drain each stop it within a second of being asked (before, it traced for
  minutes whatever asked it to stop, and its time limit answered 200).

Run by ctest as:  python3 faults_test.py TESSERA_SERVER
Waits are generous and only catch hangs; nothing here asserts a speed.
"""
import json
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time
import zlib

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
# One pixel, one sample, a ray tree of 2^31 rays: 3 KB that used to trace for days.
EXPONENTIAL = json.dumps({
    "image": {"width": 1, "height": 1},
    "camera": {"position": [0, 0, 0], "look_at": [0, 0, 1], "fov": 10},
    "render": {"max_depth": 30, "min_weight": 0},
    "materials": {"ghost": {"diffuse": 0, "reflectivity": 1, "transparency": 1, "ior": 1}},
    "lights": [{"type": "point", "position": [0, 5, 0]}],
    "objects": [{"type": "plane", "point": [0, 0, z - 18.5], "normal": [0, 0, 1],
                 "material": "ghost"} for z in range(38)],
}).encode()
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


SLOWDOWN = int(os.environ.get("TESSERA_TEST_SLOWDOWN", "1"))
BIG = scene(2000, 2000, 1)  # 2000x2000: a 48 MB PFM, more than any socket buffer holds
ENCODES = "tessera_job_image_encodes_total"


def server_cpu_s(server):
    with open(f"/proc/{server.pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def encodes(server):
    value = metric(server, ENCODES)
    if value < 0:
        fail(f"no {ENCODES} in /metrics")
    return value


def image_snapshot_shared():
    check("an unfinished job's image: one snapshot shared by every GET and HEAD")
    server = Server(SERVER, "--threads", "1", "--max-concurrent", "1", "--max-queue", "4")
    try:
        running = submit(server, LONG)
        wait_until(lambda: job_state(server, running)["state"] == "running", "the first runs")
        queued = post(server.port, "/v1/jobs?format=pfm", BIG, JSON).json()["id"]
        dropped = post(server.port, "/v1/jobs?format=pfm", BIG, JSON).json()["id"]
        if job_state(server, queued)["state"] != "queued":
            fail("the second job is not queued")
        # A queued job's image never changes: the first GET encodes it, no GET or HEAD after.
        before = encodes(server)
        first = get(server.port, f"/v1/jobs/{queued}/image")
        if first.status != 200 or len(first.body) < 2000 * 2000 * 12:
            fail(f"GET the queued job's image: {first.status}, {len(first.body)} bytes")
        for _ in range(4):
            if get(server.port, f"/v1/jobs/{queued}/image").body != first.body:
                fail("a queued job's image changed")
            exchange(server.port, build("HEAD", f"/v1/jobs/{queued}/image", None, length=False))
        if encodes(server) - before != 1:
            fail(f"5 GETs and 4 HEADs of a queued job encoded {encodes(server) - before} times")
        # A running job: at most one encode a second while its tiles come in.
        start, before = time.monotonic(), encodes(server)
        for _ in range(20):
            get(server.port, f"/v1/jobs/{running}/image")
        seconds = time.monotonic() - start
        made = encodes(server) - before
        if made > 2 + seconds:
            fail(f"20 GETs of a running job in {seconds:.1f} s encoded {made} times")
        # Cancelled in the queue (before any GET): its image is encoded once, then stored.
        delete(server, dropped)
        delete(server, queued)
        delete(server, running)
        before, cpu, hwm = encodes(server), server_cpu_s(server), server.peak_rss_mb()
        one = get(server.port, f"/v1/jobs/{dropped}/image")
        one_cpu, one_hwm = server_cpu_s(server) - cpu, server.peak_rss_mb() - hwm
        cpu, hwm = server_cpu_s(server), server.peak_rss_mb()
        for _ in range(9):
            answer = get(server.port, f"/v1/jobs/{dropped}/image")
            if answer.status != 200 or answer.header("X-Job-State") != "cancelled":
                fail(f"a cancelled job's image: {answer.status} {answer.header('X-Job-State')}")
            if answer.body != one.body:
                fail("a cancelled job's image changed")
        print(f"  2000x2000 PFM of a job cancelled in the queue, idle server: first GET "
              f"{one_cpu:.2f} s CPU, peak +{one_hwm:.0f} MB; 9 more GETs "
              f"{server_cpu_s(server) - cpu:.2f} s CPU, peak +{server.peak_rss_mb() - hwm:.0f} MB")
        if encodes(server) - before != 1:
            fail(f"10 GETs of a job cancelled in the queue encoded {encodes(server) - before}"
                 " times")
    finally:
        server.stop()


def slow_readers():
    check("a slow reader is cut off after the write time; image answers in flight are capped")
    server = Server(SERVER, "--threads", "1", "--max-concurrent", "1", "--max-queue", "4",
                    "--request-timeout-s", "2")
    try:
        running = submit(server, LONG)
        queued = post(server.port, "/v1/jobs?format=pfm", BIG, JSON).json()["id"]
        request = build("GET", f"/v1/jobs/{queued}/image", None, length=False)
        get(server.port, f"/v1/jobs/{queued}/image")  # the snapshot: no encode below

        def reader():
            s = socket.socket()
            s.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
            s.connect(("127.0.0.1", server.port))
            s.sendall(request)
            return s

        # Eight readers that read nothing hold the eight image answers; a ninth is refused.
        holders = [reader() for _ in range(8)]
        time.sleep(0.3)
        refused = get(server.port, f"/v1/jobs/{queued}/image")
        if refused.status != 503 or not refused.header("Retry-After"):
            fail(f"a ninth image answer in flight: {refused.status}, not 503 with Retry-After")
        # One byte a second: cut off after the answer's 2 s of write time, long before its
        # 48 MB are out. Then whatever is buffered is read at once, and the connection ends.
        slow = holders[0]
        for _ in range(4 * SLOWDOWN):
            slow.recv(1)
            time.sleep(1)
        slow.settimeout(HANG)
        received, started = 0, time.monotonic()
        try:
            while True:
                chunk = slow.recv(1 << 16)
                if not chunk:
                    break
                received += len(chunk)
        except (ConnectionResetError, socket.timeout):
            pass
        if received >= 2000 * 2000 * 12 or time.monotonic() - started > HANG / 2:
            fail(f"a reader of 1 byte/s got {received} bytes: not cut off")
        for s in holders:
            s.close()
        # The cap is free again once the held answers are gone.
        wait_until(lambda: get(server.port, f"/v1/jobs/{queued}/image").status == 200,
                   "image answers are served again")
        delete(server, running)
    finally:
        server.stop()


def bodies_in_flight_bounded():
    check("bodies in flight: bounded by one budget, those beyond it refused 503")
    budget_mb, clients = 8, 12
    server = Server(SERVER, "--max-body-mb", str(budget_mb), "--request-timeout-s", "4")
    try:
        size = 7 << 20
        plain = build("POST", "/v1/render", b" " * (size - 1), JSON, close=True)
        plain = plain.replace(f"Content-Length: {size - 1}".encode(), f"Content-Length: {size}".encode())
        # A gzip body that inflates to 7 MiB, flushed so that it all inflates, its end held.
        packer = zlib.compressobj(9, zlib.DEFLATED, 31)
        packed = packer.compress(b" " * size) + packer.flush(zlib.Z_SYNC_FLUSH)
        gzipped = build("POST", "/v1/render", packed, JSON + ["Content-Encoding: gzip"])
        gzipped = gzipped.replace(f"Content-Length: {len(packed)}".encode(),
                                  f"Content-Length: {len(packed) + 64}".encode())
        base = server.rss_mb()
        answers = [None] * clients

        def client(i):
            answers[i], _ = exchange(server.port, plain if i % 2 else gzipped)

        threads = [threading.Thread(target=client, args=(i,)) for i in range(clients)]
        for t in threads:
            t.start()
        time.sleep(1)
        # A whole body sent now finds the budget taken: it is read to its end, dropped, and
        # answered 503 (not a reset connection while its client still sends).
        whole, _ = exchange(server.port, build("POST", "/v1/render", b" " * size, JSON))
        if whole is None or whole.status != 503 or not whole.header("Retry-After"):
            fail(f"a whole body while the budget is taken: "
                 f"{whole.status if whole else 'no answer'}, not 503 with Retry-After")
        time.sleep(1)  # every held body has sent what it will; none has ended
        grown = server.rss_mb() - base
        for t in threads:
            t.join(HANG)
        statuses = sorted(a.status if a else 0 for a in answers)
        print(f"  {clients} bodies of 7 MiB held open, budget {budget_mb} MiB: RSS +{grown:.0f} MB,"
              f" answers {statuses}")
        for a in answers:
            if a is None or a.status not in (408, 503):
                fail(f"a held body was answered {a.status if a else 'nothing'}, not 408 or 503")
            if a.status == 503 and not a.header("Retry-After"):
                fail("a 503 without Retry-After")
        # Under a sanitizer RSS counts its shadow memory and quarantine too: the whole body's
        # 503 above still shows the budget at work.
        if os.environ.get("TESSERA_SANITIZER"):
            print(f"  (RSS not bounded under {os.environ['TESSERA_SANITIZER']} sanitizers)")
        elif grown > budget_mb + 32:
            fail(f"RSS grew {grown:.0f} MB with {clients} large bodies held: beyond the budget")
    finally:
        server.stop()


def expect_render_timeout(server, body, within_s):
    """POST /v1/render of `body` answers 413 render_timeout, within `within_s` seconds."""
    started = time.monotonic()
    answer = post(server.port, "/v1/render", body, JSON)
    seconds = time.monotonic() - started
    code = answer.json().get("error", {}).get("code") if answer.status != 200 else None
    if answer.status != 413 or code != "render_timeout":
        fail(f"a render over its time limit: {answer.status} {answer.body[:200]!r}")
    if seconds > within_s:
        fail(f"the 413 came after {seconds:.1f} s")


def timeout_answers_413():
    check("a render stopped by its time limit answers 413 render_timeout; DELETE ends a job")
    server = Server(SERVER, "--threads", "1", "--render-timeout-s", "1")
    try:
        expect_render_timeout(server, LONG, 5 * SLOWDOWN)
        job = submit(server, LONG)
        wait_until(lambda: job_state(server, job)["state"] == "running", "the job runs")
        started = time.monotonic()
        ended = delete(server, job)
        if ended["state"] != "cancelled" or time.monotonic() - started > 1 * SLOWDOWN:
            fail(f"DELETE of a running job: {ended['state']} after "
                 f"{time.monotonic() - started:.1f} s")
    finally:
        server.stop()


def exponential_tree_stops():
    check("a 1x1 scene of 2^31 rays: its time limit, DELETE, a client gone and SIGTERM stop it")
    bound = 1.0 * SLOWDOWN  # the promise is 100 ms; this only catches a render not stopping
    server = Server(SERVER, "--threads", "1", "--max-concurrent", "1", "--render-timeout-s", "1",
                    "--drain-timeout-s", "1")
    try:
        expect_render_timeout(server, EXPONENTIAL, 1 + bound)
    finally:
        server.stop()
    server = Server(SERVER, "--threads", "2", "--max-concurrent", "1")
    try:
        job = submit(server, EXPONENTIAL)
        wait_until(lambda: job_state(server, job)["state"] == "running", "the job runs")
        started = time.monotonic()
        ended = delete(server, job)
        if ended["state"] != "cancelled" or time.monotonic() - started > bound:
            fail(f"DELETE: {ended['state']} after {time.monotonic() - started:.1f} s")
        s = socket.create_connection(("127.0.0.1", server.port))
        s.sendall(build("POST", "/v1/render", EXPONENTIAL, JSON, close=False))
        wait_until(lambda: metric(server, "tessera_renders_in_flight") == 1, "the render runs")
        s.close()
        wait_until(lambda: metric(server, "tessera_renders_in_flight") == 0,
                   "the render stops after its client left", seconds=1 + bound)
    finally:
        server.stop()
    server = Server(SERVER, "--threads", "2", "--drain-timeout-s", "1")
    try:
        job = submit(server, EXPONENTIAL)
        wait_until(lambda: job_state(server, job)["state"] == "running", "the job runs")
        started = time.monotonic()
        server.process.send_signal(signal.SIGTERM)
        try:
            code = server.process.wait(30)
        except subprocess.TimeoutExpired:
            fail("SIGTERM: the server still runs after 30 s")
        # The drain waits its second for the render, cancels it, then grants the answers a
        # moment (kResultGrace): the render itself must stop at once.
        seconds = time.monotonic() - started
        if code != 0 or seconds > 1 + 1 + 2 * bound:
            fail(f"SIGTERM: exit {code} after {seconds:.1f} s")
    finally:
        server.stop()


if __name__ == "__main__":
    try:
        disconnect_frees_the_slot()
        cancel_at_every_state()
        sigterm_under_load()
        image_snapshot_shared()
        slow_readers()
        bodies_in_flight_bounded()
        timeout_answers_413()
        exponential_tree_stops()
    except Failure as e:
        print(f"FAIL: {e}", file=sys.stderr)
        sys.exit(1)
    print("all fault checks passed")
