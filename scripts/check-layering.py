#!/usr/bin/env python3
"""Checks the renderer's include layering (docs/architecture.md, "Layout").

renderer/src has one folder per stage of the data flow, core -> scene -> world -> trace ->
image. A file may include a file of its own stage or of an earlier one, never a later one;
private includes name their stage ("world/bvh.h"); the public headers (tessera/) include only
public headers; and no include runs in a circle. Exits 1 with one line per problem.

Usage: check-layering.py [RENDERER_DIR]   (default: renderer/ beside this script's folder)
"""
import os
import re
import sys

STAGES = ["core", "scene", "world", "trace", "image"]  # in the order of the data flow
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.MULTILINE)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    renderer = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "renderer")
    roots = {"src": os.path.join(renderer, "src"), "include": os.path.join(renderer, "include")}
    files = {}  # include path ("world/bvh.h", "tessera/scene.h") -> its file on disk
    for kind, root in roots.items():
        for folder, _, names in os.walk(root):
            for name in names:
                if name.endswith((".h", ".cpp")):
                    path = os.path.join(folder, name)
                    files[os.path.relpath(path, root).replace(os.sep, "/")] = path

    problems = []
    graph = {}
    for key, path in sorted(files.items()):
        public = key.startswith("tessera/")
        stage = None if public else key.split("/")[0]
        if not public and (stage not in STAGES or key.count("/") != 1):
            problems.append(f"{path}: not in a stage folder ({', '.join(STAGES)})")
            continue
        with open(path, encoding="utf-8") as f:
            text = f.read()
        graph[key] = []
        for target in INCLUDE.findall(text):
            where = f"{path}: #include \"{target}\""
            if target not in files:
                problems.append(f"{where}: no such renderer header (stage/file.h or tessera/file.h)")
                continue
            graph[key].append(target)
            if target.startswith("tessera/"):
                continue  # the public API: not a stage, usable from every stage
            if public:
                problems.append(f"{where}: a public header includes a private one")
                continue
            to = target.split("/")[0]
            if STAGES.index(to) > STAGES.index(stage):
                problems.append(f"{where}: {stage} includes the later stage {to}")

    # Include cycles: a depth-first walk that meets a header still on its path.
    state = {}  # key -> "open" while on the path, "done" after
    def walk(key, path):
        state[key] = "open"
        for target in graph.get(key, []):
            if state.get(target) == "open":
                cycle = path[path.index(target):] + [target]
                problems.append("include cycle: " + " -> ".join(cycle))
            elif target not in state:
                walk(target, path + [target])
        state[key] = "done"
    for key in sorted(graph):
        if key not in state:
            walk(key, [key])

    for p in problems:
        print(p)
    if problems:
        return 1
    print(f"layering: {len(graph)} files, includes only to their own or earlier stages, no cycle")
    return 0


if __name__ == "__main__":
    sys.exit(main())
