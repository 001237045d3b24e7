"""Helpers for tests that drive the real tessera-server process over raw sockets: start it on a
free port, send bytes exactly as given (nothing fixed up, as an attacker would send them), read
what comes back, and look at the process in /proc. Standard library only."""
import json
import os
import signal
import socket
import subprocess
import tempfile
import threading
import time

# Seconds: longer than anything here should take, short enough to fail a hung run; scaled
# for the sanitizer builds, which run several times slower (tests/CMakeLists.txt).
HANG = 30 * int(os.environ.get("TESSERA_TEST_SLOWDOWN", "1"))


class Failure(Exception):
    pass


JSON = ["Content-Type: application/json"]


def check(what):
    """Names the check that follows, as the test's output."""
    print(f"check: {what}", flush=True)


def fail(why):
    raise Failure(why)


def wait_until(condition, what, seconds=None):
    """Polls `condition` until it holds; Failure after `seconds` (default HANG)."""
    seconds = HANG if seconds is None else seconds
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if condition():
            return
        time.sleep(0.02)
    raise Failure(f"timed out after {seconds} s waiting until {what}")


def clean_env(**extra):
    env = {k: v for k, v in os.environ.items() if not k.startswith("TESSERA_")}
    env.update(extra)
    return env


class Server:
    """A running tessera-server on a free port; its stderr (the access log) goes to a file."""

    def __init__(self, binary, *flags, env=None):
        self.log = tempfile.TemporaryFile(mode="w+")
        self.process = subprocess.Popen([binary, "--port", "0", *flags], stdout=subprocess.PIPE,
                                        stderr=self.log, text=True, env=env or clean_env())
        result = []
        reader = threading.Thread(target=lambda: result.append(self.process.stdout.readline()))
        reader.start()
        reader.join(HANG)
        line = result[0] if result else ""
        prefix = "tessera-server: listening on http://"
        if not line.startswith(prefix):
            self.process.kill()
            raise Failure(f"the server printed {line!r}, not its URL")
        self.host, port = line[len(prefix):].rstrip("/\n").rsplit(":", 1)
        self.port = int(port)
        self.pid = self.process.pid

    def alive(self):
        return self.process.poll() is None

    def status_field(self, name):
        """A field of /proc/PID/status in kB (VmRSS, VmHWM) or as a number (Threads)."""
        with open(f"/proc/{self.pid}/status") as f:
            for line in f:
                if line.startswith(name + ":"):
                    return int(line.split()[1])
        raise Failure(f"no {name} in /proc/{self.pid}/status")

    def rss_mb(self):
        return self.status_field("VmRSS") / 1024

    def peak_rss_mb(self):
        return self.status_field("VmHWM") / 1024

    def threads(self):
        return len(os.listdir(f"/proc/{self.pid}/task"))

    def fds(self):
        return len(os.listdir(f"/proc/{self.pid}/fd"))

    def stderr(self):
        self.log.seek(0)
        return self.log.read()

    def stop(self, sig=signal.SIGTERM):
        if self.alive():
            self.process.send_signal(sig)
            try:
                return self.process.wait(HANG)
            except subprocess.TimeoutExpired:
                self.process.kill()
                raise Failure("the server did not exit after its signal")
        return self.process.returncode


def build(method, target, body=b"", headers=(), length=True, close=True):
    """Request bytes: the request line, Host, Connection: close (so that the answer ends with
    the connection), the given header lines, Content-Length unless length=False, the body."""
    lines = [f"{method} {target} HTTP/1.1", "Host: 127.0.0.1"]
    if close:
        lines.append("Connection: close")
    lines += list(headers)
    if length and body is not None:
        lines.append(f"Content-Length: {len(body)}")
    head = "\r\n".join(lines).encode("latin-1", "surrogateescape") + b"\r\n\r\n"
    return head + (body or b"")


class Answer:
    def __init__(self, status, reason, headers, body):
        self.status, self.reason, self.headers, self.body = status, reason, headers, body

    def header(self, name):
        return self.headers.get(name.lower())

    def json(self):
        return json.loads(self.body)


def parse_answer(data):
    """The first answer in `data`; None when there is none (the connection closed first)."""
    end = data.find(b"\r\n\r\n")
    if end < 0:
        return None
    lines = data[:end].decode("latin-1").split("\r\n")
    parts = lines[0].split(" ", 2)
    if len(parts) < 2 or not parts[0].startswith("HTTP/"):
        raise Failure(f"not an HTTP status line: {lines[0]!r}")
    headers = {}
    for line in lines[1:]:
        name, _, value = line.partition(":")
        headers[name.strip().lower()] = value.strip()
    rest = data[end + 4:]
    if headers.get("transfer-encoding", "").lower() == "chunked":
        body, rest_of = b"", rest
        while True:
            line_end = rest_of.find(b"\r\n")
            if line_end < 0:
                break
            size = int(rest_of[:line_end].split(b";")[0], 16)
            body += rest_of[line_end + 2:line_end + 2 + size]
            rest_of = rest_of[line_end + 2 + size + 2:]
            if size == 0:
                break
    elif "content-length" in headers:
        body = rest[:int(headers["content-length"])]
    else:
        body = rest
    return Answer(int(parts[1]), parts[2] if len(parts) > 2 else "", headers, body)


def answer_complete(received, head):
    end = received.find(b"\r\n\r\n")
    if end < 0:
        return False
    if head or received.startswith(b"HTTP/1.1 204") or received.startswith(b"HTTP/1.1 304"):
        return True
    headers = received[:end].lower()
    rest = len(received) - end - 4
    for line in headers.split(b"\r\n"):
        if line.startswith(b"content-length:"):
            return rest >= int(line.split(b":", 1)[1])
        if line.startswith(b"transfer-encoding:") and b"chunked" in line:
            return received.endswith(b"0\r\n\r\n")
    return False


def exchange(port, data, bound=HANG, host="127.0.0.1", pace=None):
    """Sends `data` (in the background, so that an answer that comes before the whole body
    is read still is), reads until the server closes, and returns (answer or None, seconds).
    `pace`: (fast, bytes, seconds): the first `fast` bytes at once, then that many bytes at
    a time with that pause between."""
    started = time.monotonic()
    s = socket.create_connection((host, port), timeout=bound)
    received = bytearray()

    def send():
        try:
            if pace:
                step, pause, fast = pace
                s.sendall(data[:fast])
                for i in range(fast, len(data), step):
                    s.sendall(data[i:i + step])
                    time.sleep(pause)
            else:
                s.sendall(data)
        except OSError:
            pass  # the server answered and closed before taking everything: allowed

    sender = threading.Thread(target=send, daemon=True)
    sender.start()
    try:
        while True:
            chunk = s.recv(1 << 16)
            if not chunk:
                break
            received += chunk
            if answer_complete(received, data.startswith(b"HEAD ")):
                break  # the server may linger for our close (a refused body): not waiting
            if time.monotonic() - started > bound:
                break
    except socket.timeout:
        pass
    except ConnectionResetError:
        pass
    finally:
        s.close()
    elapsed = time.monotonic() - started
    return parse_answer(bytes(received)), elapsed


def get(port, target, headers=()):
    answer, _ = exchange(port, build("GET", target, None, headers, length=False))
    if answer is None:
        raise Failure(f"GET {target}: no answer")
    return answer


def post(port, target, body, headers=()):
    answer, _ = exchange(port, build("POST", target, body, headers))
    if answer is None:
        raise Failure(f"POST {target}: no answer")
    return answer
