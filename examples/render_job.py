#!/usr/bin/env python3
"""Renders a scene on a Tessera server as a job: submits it, prints progress as tiles finish,
and saves the image. Only the Python standard library is used.

    python3 examples/render_job.py scenes/whitted.json whitted.png
    python3 examples/render_job.py scene.nff out.pfm --server http://127.0.0.1:8080 --format pfm

Exit status: 0 saved, 1 the server failed or could not be reached, 2 the server refused the
scene or the request (the message says why, with the place in the scene where there is one).
"""
import argparse
import json
import sys
import urllib.error
import urllib.parse
import urllib.request


def fail(status, message):
    print(f"render_job: {message}", file=sys.stderr)
    sys.exit(status)


def explain(error):
    """The server's error body ({"error": {...}}) as one line."""
    try:
        e = json.loads(error.read())["error"]
    except (ValueError, KeyError, TypeError):
        return f"HTTP {error.code}"
    place = ""
    if e.get("path"):
        place = f" at {e['path']}"
    elif e.get("line"):
        place = f" at line {e['line']}" + (f", column {e['column']}" if e.get("column") else "")
    return f"HTTP {error.code} {e['code']}{place}: {e['message']}"


def events(response):
    """Yields (name, data) for each server-sent event of a streaming response."""
    name, data = "message", []
    for raw in response:
        line = raw.decode("utf-8").rstrip("\r\n")
        if not line:
            if data:
                yield name, json.loads("\n".join(data))
            name, data = "message", []
        elif line.startswith(":"):
            continue  # a comment (keep-alive)
        elif line.startswith("event:"):
            name = line[6:].strip()
        elif line.startswith("data:"):
            data.append(line[5:].strip())


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("scene", help="a JSON or NFF scene file")
    parser.add_argument("output", help="where to save the image")
    parser.add_argument("--server", default="http://127.0.0.1:8080", help="the server's URL")
    parser.add_argument("--format", choices=["png", "pfm"], default=None,
                        help="png or pfm (default: from the output's extension)")
    args = parser.parse_args()
    fmt = args.format or ("pfm" if args.output.lower().endswith(".pfm") else "png")
    server = args.server.rstrip("/")
    with open(args.scene, "rb") as f:
        scene = f.read()
    kind = "text/x-nff" if args.scene.lower().endswith(".nff") else "application/json"

    # Submit: 202 and the job's links.
    query = urllib.parse.urlencode({"format": fmt})
    request = urllib.request.Request(f"{server}/v1/jobs?{query}", data=scene, method="POST",
                                     headers={"Content-Type": kind})
    try:
        with urllib.request.urlopen(request) as response:
            job = json.load(response)
    except urllib.error.HTTPError as e:
        fail(2 if e.code in (400, 413, 422) else 1, explain(e))
    except urllib.error.URLError as e:
        fail(1, f"cannot reach {server}: {e.reason}")
    print(f"job {job['id']} accepted", file=sys.stderr)

    # Follow its events: one per finished tile, then done, failed or cancelled.
    end = None
    with urllib.request.urlopen(server + job["events"]) as stream:
        tiles = 0
        for name, data in events(stream):
            if name == "tile":
                tiles += 1
                print(f"\rtiles done: {tiles}", end="", file=sys.stderr, flush=True)
            else:
                end = name, data
                break
    print(file=sys.stderr)
    if end is None:
        fail(1, "the event stream ended early")
    name, status = end
    if name != "done":
        error = status.get("error", {})
        fail(1, f"job {name}: {error.get('message', 'no reason given')}")

    # The final image.
    with urllib.request.urlopen(server + job["image"]) as response:
        image = response.read()
    with open(args.output, "wb") as f:
        f.write(image)
    print(f"saved {args.output}: {status['width']}x{status['height']}, "
          f"{status['render_ms']:.0f} ms tracing, {status['rays']} rays", file=sys.stderr)


if __name__ == "__main__":
    main()
