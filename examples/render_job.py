#!/usr/bin/env python3
"""Renders a scene on a Tessera server as a job: submits it, prints progress as tiles finish,
and saves the image. Only the Python standard library is used.

    python3 examples/render_job.py scenes/whitted.json whitted.png
    python3 examples/render_job.py scene.nff out.pfm --server http://127.0.0.1:8080 --format pfm
    python3 examples/render_job.py model/scene.json model.png     # a scene that names files

A JSON scene that names files (a mesh's "file", a material's "texture", and what those OBJ
files name: their mtllib files and those files' map_Kd images) is sent as multipart/form-data
with a part per file, read from disk beside the scene and named by its path relative to the
scene (docs/http-api.md "Files"). A file the OBJ or MTL names that is not on disk is left out
with a warning (the server renders without it and says so); one the scene itself names is left
to the server to refuse, naming it. The server's warnings are printed.

Exit status: 0 saved, 1 the server failed or could not be reached, 2 the server refused the
scene or the request (the message says why, with the place in the scene where there is one).
"""
import argparse
import json
import os
import re
import sys
import urllib.error
import urllib.parse
import urllib.request
import uuid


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


# ---- A scene's files (as renderer/src/scene/relative_path.cpp and mesh_file.cpp read them) ----

def resolve_reference(folder, reference):
    """A reference from a file in `folder` ("" or "a/b/"), as a path relative to the scene; None
    where the renderer does not read it (absolute, or out of the scene's folder). "\\" is "/"."""
    if not reference or reference.startswith(("/", "\\")) or re.match(r"[A-Za-z]:", reference):
        return None
    out = [p for p in folder.split("/") if p not in ("", ".")]
    for part in re.split(r"[/\\]", reference):
        if part in ("", "."):
            continue
        if part != "..":
            out.append(part)
        elif not out:
            return None
        else:
            out.pop()
    return "/".join(out) or None


def split_word(text):
    """(first word, the rest after its spaces) of a stripped text."""
    keyword, rest = re.match(r"(\S*)\s*(.*)", text, re.S).groups()
    return keyword, rest


def statements(text):
    """(keyword, rest of the line) of an OBJ or MTL text, comments dropped."""
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            yield split_word(line)


def mtllibs(obj_text):
    names = []
    for keyword, rest in statements(obj_text):
        if keyword == "mtllib":
            names += [n for n in rest.split() if n not in names]
    return names


def map_kd_files(mtl_text):
    """The images of map_Kd statements, their options (-s 1 1 1, -clamp on) skipped."""
    files = []
    for keyword, rest in statements(mtl_text):
        if keyword != "map_Kd":
            continue
        while rest.startswith("-"):
            option, rest = split_word(rest)
            takes = 3 if option in ("-o", "-s", "-t", "-mm") else 1
            for _ in range(takes):
                word, after = split_word(rest)
                if takes == 3 and not re.fullmatch(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?", word):
                    break
                rest = after
        if rest and rest not in files:
            files.append(rest)
    return files


def scene_files(scene_path, scene):
    """{relative path: bytes} of every file `scene` (parsed JSON) needs, read beside it."""
    base = os.path.dirname(os.path.abspath(scene_path))
    files = {}

    def read(path):
        try:
            with open(os.path.join(base, *path.split("/")), "rb") as f:
                return f.read()
        except OSError:
            return None

    def obj_references(text, folder, by):
        for lib in mtllibs(text):
            path = resolve_reference(folder, lib)
            if path is None:
                print(f"render_job: warning: {by}: mtllib {lib} is outside the scene's folder",
                      file=sys.stderr)
                continue
            if path in files:
                continue
            mtl = read(path)
            if mtl is None:
                print(f"render_job: warning: {by} names {path}, not found: not sent", file=sys.stderr)
                continue
            files[path] = mtl
            for image in map_kd_files(mtl.decode("utf-8", "replace")):
                image_path = resolve_reference(path[: path.rfind("/") + 1], image)
                if image_path is None or image_path in files:
                    continue
                data = read(image_path)
                if data is None:
                    print(f"render_job: warning: {path} names {image_path}, not found: not sent",
                          file=sys.stderr)
                else:
                    files[image_path] = data

    def own(path):  # a path the scene itself names: the server refuses it when missing
        path = "/".join(p for p in path.split("/") if p not in ("", "."))
        if path in files:
            return
        data = read(path)
        if data is None:
            return
        files[path] = data
        if path.lower().endswith(".obj"):
            obj_references(data.decode("utf-8", "replace"), path[: path.rfind("/") + 1], path)

    if not isinstance(scene, dict):
        return files
    materials = scene.get("materials")
    for m in (materials.values() if isinstance(materials, dict) else []):
        if isinstance(m, dict) and isinstance(m.get("texture"), str):
            own(m["texture"])
    objects = scene.get("objects")
    for i, o in enumerate(objects if isinstance(objects, list) else []):
        if not isinstance(o, dict):
            continue
        if o.get("type") == "mesh" and isinstance(o.get("file"), str):
            own(o["file"])
        if o.get("type") == "mesh" and isinstance(o.get("obj"), str):
            obj_references(o["obj"], "", f"/objects/{i}/obj")
        material = o.get("material")
        if isinstance(material, dict) and isinstance(material.get("texture"), str):
            own(material["texture"])
    return files


def multipart(scene, kind, files):
    """A multipart/form-data body: the scene, then a part per file named by its path."""
    boundary = uuid.uuid4().hex
    while any(boundary.encode() in data for data in [scene, *files.values()]):
        boundary = uuid.uuid4().hex

    def part(name, filename, media, data):
        name, filename = name.replace('"', "%22"), filename.replace('"', "%22")
        return (f"--{boundary}\r\nContent-Disposition: form-data; name=\"{name}\"; "
                f"filename=\"{filename}\"\r\nContent-Type: {media}\r\n\r\n").encode() + data + b"\r\n"

    body = part("scene", "scene.json", kind, scene)
    for name in sorted(files):
        body += part(name, name.rsplit("/", 1)[-1], "application/octet-stream", files[name])
    return body + f"--{boundary}--\r\n".encode(), f"multipart/form-data; boundary={boundary}"


def warnings_of(headers, body):
    """The server's warnings of an answer: its JSON "warnings" or its X-Tessera-Warnings."""
    found = []
    for w in (body.get("warnings") or []) if isinstance(body, dict) else []:
        found.append(w if isinstance(w, str) else
                     (f"{w.get('path')}: " if w.get("path") else "") + str(w.get("message")))
    header = headers.get("X-Tessera-Warnings") if headers is not None else None
    if header and not found:
        try:
            value = json.loads(header)
        except ValueError:
            value = header
        found += [str(v) for v in value] if isinstance(value, list) else [str(value)]
    return found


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
    body = scene
    files = {}
    if kind == "application/json":
        try:
            files = scene_files(args.scene, json.loads(scene))
        except ValueError:
            files = {}  # not JSON: the server says where
    if files:
        body, kind = multipart(scene, kind, files)
        print(f"sending {len(files)} file(s) with the scene: {', '.join(sorted(files))}",
              file=sys.stderr)

    # Submit: 202 and the job's links.
    query = urllib.parse.urlencode({"format": fmt})
    request = urllib.request.Request(f"{server}/v1/jobs?{query}", data=body, method="POST",
                                     headers={"Content-Type": kind})
    warned = []
    try:
        with urllib.request.urlopen(request) as response:
            job = json.load(response)
            warned = warnings_of(response.headers, job)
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
    for w in warned + [w for w in warnings_of(None, status) if w not in warned]:
        print(f"render_job: server warning: {w}", file=sys.stderr)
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
