#!/usr/bin/env python3
"""Security properties of the real tessera-server process:

- without --host it listens on 127.0.0.1 only (its listening socket in /proc/net/tcp, none in
  tcp6, and no answer on this machine's other addresses);
- a scene cannot make it read a file: file names in every string field of a scene (material
  names and references, types, sampler, transfer, OBJ text and its mtllib, NFF text) change
  nothing but what the string itself means: no answer quotes a file, and a valid scene renders
  the same bytes as with a harmless string in the same place;
- the headers of an API: a Content-Type on every answer with a body, X-Content-Type-Options:
  nosniff on every answer, Cache-Control: no-store on rendered images, job status, job images,
  errors and metrics;
- the page's Content-Security-Policy is strict: every source is 'self', 'none', blob: or data:
  (no 'unsafe-inline', no 'unsafe-eval', no other origin, no wildcard), object-src and
  frame-ancestors are 'none'; and the page has no inline script, style or event handler, and
  loads nothing from elsewhere.

Run by ctest as:  python3 security_test.py TESSERA_SERVER
"""
import json
import os
import re
import socket
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from raw_http import JSON, Failure, Server, build, check, exchange, fail, get, post  # noqa: E402

SERVER = sys.argv[1]


def listening_sockets(pid):
    """(family, local address hex, port) of the process's listening TCP sockets."""
    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    found = []
    for family in ["tcp", "tcp6"]:
        with open(f"/proc/net/{family}") as f:
            next(f)
            for line in f:
                fields = line.split()
                local, state, inode = fields[1], fields[3], fields[9]
                if state == "0A" and inode in inodes:  # LISTEN
                    address, port = local.split(":")
                    found.append((family, address, int(port, 16)))
    return found


def other_addresses():
    """This machine's IPv4 addresses other than loopback (from /proc/net/fib_trie)."""
    found = set()
    try:
        with open("/proc/net/fib_trie") as f:
            lines = f.read().splitlines()
    except OSError:
        return found
    for i, line in enumerate(lines):
        if "/32 host LOCAL" in line and i > 0:
            address = lines[i - 1].split()[-1]
            if not address.startswith("127."):
                found.add(address)
    return found


def loopback_by_default():
    check("without --host: listening on 127.0.0.1 only")
    server = Server(SERVER)
    try:
        if server.host != "127.0.0.1":
            fail(f"listening line names {server.host}")
        sockets = listening_sockets(server.pid)
        if sockets != [("tcp", "0100007F", server.port)]:
            fail(f"listening sockets: {sockets} (expected only 127.0.0.1:{server.port})")
        for address in sorted(other_addresses()):
            try:
                socket.create_connection((address, server.port), timeout=2).close()
                fail(f"the server answers on {address}:{server.port}")
            except OSError:
                print(f"  refused on {address}:{server.port}, as it should be")
    finally:
        server.stop()


PATHS = ["/etc/passwd", "/proc/self/environ", "file:///etc/passwd", "../../../../etc/passwd",
         "/etc/hostname"]
SECRETS = [b"root:", b"PATH=", socket.gethostname().encode()]


def base():
    return {"image": {"width": 8, "height": 6},
            "render": {"sampler": "stratified", "transfer": "srgb"},
            "materials": {"m": {"pattern": {"type": "checker"}}},
            "lights": [{"type": "point", "position": [-3, 4, -5]}],
            "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"},
                        {"type": "mesh", "obj": "v 0 0 2\nv 1 0 2\nv 0 1 2\nf 1 2 3\n"}]}


def with_string(place, text):
    """The base scene with `text` in one of its string fields."""
    s = base()
    if place == "material name":
        s["materials"] = {text: s["materials"]["m"]}
        s["objects"][0]["material"] = text
    elif place == "material reference":
        s["objects"][0]["material"] = text
    elif place == "object type":
        s["objects"][0]["type"] = text
    elif place == "light type":
        s["lights"][0]["type"] = text
    elif place == "sampler":
        s["render"]["sampler"] = text
    elif place == "transfer":
        s["render"]["transfer"] = text
    elif place == "pattern type":
        s["materials"]["m"]["pattern"]["type"] = text
    elif place == "obj text":
        s["objects"][1]["obj"] = text
    elif place == "obj mtllib":
        s["objects"][1]["obj"] = f"mtllib {text}\nusemtl x\n" + s["objects"][1]["obj"]
    elif place == "obj face":
        s["objects"][1]["obj"] += f"f {text}\n"
    elif place == "unknown key":
        s[text] = 1
    return json.dumps(s).encode()


PLACES = ["material name", "material reference", "object type", "light type", "sampler",
          "transfer", "pattern type", "obj text", "obj mtllib", "obj face", "unknown key"]


def no_files_from_scenes():
    check("file names in every string field of a scene read nothing")
    server = Server(SERVER, "--threads", "1")
    try:
        tried = 0
        for place in PLACES:
            harmless = post(server.port, "/v1/render", with_string(place, "harmless"), JSON)
            for path in PATHS:
                answer = post(server.port, "/v1/render", with_string(place, path), JSON)
                tried += 1
                if answer.status >= 500:
                    fail(f"{place} = {path}: {answer.status}")
                if any(secret in answer.body for secret in SECRETS):
                    fail(f"{place} = {path}: the answer quotes a file: {answer.body[:200]!r}")
                # The same outcome as a harmless string: the same image, or the same kind of
                # refusal at the same place (the message may quote the string itself).
                if answer.status != harmless.status:
                    fail(f"{place} = {path}: {answer.status}, with 'harmless' {harmless.status}")
                if answer.status == 200 and answer.body != harmless.body:
                    fail(f"{place} = {path}: the image differs from the one with 'harmless'")
                if answer.status >= 400:
                    a, h = answer.json()["error"], harmless.json()["error"]
                    # A pointer names a key by itself (an unknown key, a material's name).
                    escaped = path.replace("~", "~0").replace("/", "~1")
                    a_path = (a.get("path") or "").replace(escaped, "S")
                    h_path = (h.get("path") or "").replace("harmless", "S")
                    if (a["code"], a_path) != (h["code"], h_path):
                        fail(f"{place} = {path}: {a} against {h}")
        nff_type = ["Content-Type: text/x-nff"]
        for form in ["{}\n", "#include {}\n", "v\nfrom {}\n"]:
            harmless = post(server.port, "/v1/render", form.format("harmless").encode(), nff_type)
            for path in PATHS:
                answer = post(server.port, "/v1/render", form.format(path).encode(), nff_type)
                tried += 1
                if any(s in answer.body for s in SECRETS) or answer.status >= 500:
                    fail(f"NFF {form.format(path)!r}: {answer.status} {answer.body[:200]!r}")
                if answer.status != harmless.status or (answer.status == 200 and
                                                        answer.body != harmless.body):
                    fail(f"NFF {form.format(path)!r}: not the answer to 'harmless'")
        print(f"  {tried} scenes with file names: none read a file")
    finally:
        server.stop()


def api_headers():
    check("Content-Type, nosniff and no-store on the answers of every route")
    server = Server(SERVER, "--threads", "1")
    try:
        small = json.dumps(base()).encode()
        job = post(server.port, "/v1/jobs", small, JSON).json()["id"]
        answers = {
            "render": post(server.port, "/v1/render", small, JSON),
            "render pfm": post(server.port, "/v1/render?format=pfm", small, JSON),
            "job status": get(server.port, f"/v1/jobs/{job}"),
            "job image": get(server.port, f"/v1/jobs/{job}/image"),
            "metrics": get(server.port, "/metrics"),
            "422": post(server.port, "/v1/render", b'{"objects": 1}', JSON),
            "400": post(server.port, "/v1/render", b"{", JSON),
            "404": get(server.port, "/nope"),
            "404 job": get(server.port, "/v1/jobs/nope"),
            "405": get(server.port, "/v1/render"),
            "413": post(server.port, "/v1/render", json.dumps(
                {"image": {"width": 100000, "height": 100000}, "objects": []}).encode(), JSON),
            "414": get(server.port, "/" + "a" * 9000),
        }
        no_store = set(answers)
        for name, path in [("healthz", "/healthz"), ("readyz", "/readyz"), ("page", "/"),
                           ("script", "/app.js"), ("style", "/style.css"),
                           ("examples", "/v1/examples")]:
            answers[name] = get(server.port, path)
        answers["job events"], _ = exchange(server.port, build(
            "GET", f"/v1/jobs/{job}/events", None, length=False))
        for name, answer in answers.items():
            if answer.header("X-Content-Type-Options") != "nosniff":
                fail(f"{name}: no X-Content-Type-Options: nosniff")
            if answer.body and not answer.header("Content-Type"):
                fail(f"{name}: a body without Content-Type")
            if name in no_store and answer.header("Cache-Control") != "no-store":
                fail(f"{name}: Cache-Control {answer.header('Cache-Control')!r}, not no-store")
        types = {"render": "image/png", "render pfm": "image/x-portable-floatmap",
                 "job image": "image/png", "job status": "application/json",
                 "422": "application/json", "page": "text/html", "script": "text/javascript",
                 "style": "text/css", "job events": "text/event-stream",
                 "metrics": "text/plain"}
        for name, prefix in types.items():
            if not answers[name].header("Content-Type").startswith(prefix):
                fail(f"{name}: Content-Type {answers[name].header('Content-Type')}")
        print(f"  {len(answers)} kinds of answer checked")
    finally:
        server.stop()


def strict_page_policy():
    check("the page's Content-Security-Policy is strict, and the page keeps to it")
    server = Server(SERVER, "--threads", "1")
    try:
        page = get(server.port, "/")
        policy = page.header("Content-Security-Policy") or ""
        directives = {}
        for part in policy.split(";"):
            words = part.split()
            if words:
                directives[words[0]] = words[1:]
        for needed in ["default-src", "script-src", "style-src", "object-src", "base-uri",
                       "frame-ancestors", "form-action", "connect-src"]:
            if needed not in directives:
                fail(f"the policy has no {needed}: {policy}")
        allowed = {"'self'", "'none'", "blob:", "data:"}
        for name, sources in directives.items():
            for source in sources:
                if source not in allowed:
                    fail(f"{name} allows {source}: {policy}")
            if name in ("script-src", "default-src", "style-src") and (
                    "data:" in sources or "blob:" in sources):
                fail(f"{name} allows data: or blob: (a way to inline script or style)")
        for name in ["object-src", "frame-ancestors"]:
            if directives[name] != ["'none'"]:
                fail(f"{name} is {directives[name]}, not 'none'")
        html = page.body.decode()
        if re.search(r"<script(?![^>]*\bsrc=)[^>]*>", html, re.I):
            fail("the page has an inline script")
        if re.search(r"<style", html, re.I) or re.search(r"\sstyle\s*=", html, re.I):
            fail("the page has inline style")
        if re.search(r"\son[a-z]+\s*=", html, re.I):
            fail("the page has an inline event handler")
        for url in re.findall(r"""(?:src|href)\s*=\s*["']([^"']+)""", html, re.I):
            if re.match(r"^[a-z][a-z0-9+.-]*:|^//", url, re.I):
                fail(f"the page loads {url} from elsewhere")
        if page.header("Referrer-Policy") != "no-referrer":
            fail("no Referrer-Policy: no-referrer")
        print(f"  policy: {policy}")
    finally:
        server.stop()


if __name__ == "__main__":
    try:
        loopback_by_default()
        no_files_from_scenes()
        api_headers()
        strict_page_policy()
    except Failure as e:
        print(f"FAIL: {e}", file=sys.stderr)
        sys.exit(1)
    print("all security checks passed")
