#!/usr/bin/env python3
"""Tessera against its peers, side by side on this machine: one command, one table.

    bench/compare.py [--quick] [--out DIR] [--threads 1,2] [--size WxH]

- POV-Ray 3.7 on the Whitted and soft-shadow scenes (bench/peers/povray), at the same size,
  samples and depth: Tessera's trace time against POV-Ray's own "Trace Time", in all and per
  ray, with both programs' wall time beside it. Each side's best of three rounds that
  alternate the two programs.
- POV-Ray on the 1M-triangle terrain of mesh.pov (gen_mesh.py), for reference.
- Intel Embree 3 on the same rays over terrains of 1k to 4M triangles (bench/embree_bench).
- The SPD scenes (scenes/spd) under the SPD procedure: times, and ray counts against the
  published ones.
- PNG encoding against the trace time of the Whitted scene (the CLI's --stats), and whether
  its bytes are the same on every thread count.
- The 4M-triangle terrain's render: its peak resident memory.
- HTTP: a 32x32 render's time beyond the server's own X-Render-Ms + X-Encode-Ms (http_bench).
- Issue 22's targets, each with its worst measured value and whether it is met (TARGETS).

Peers missing from the machine are installed from Debian (povray, libembree-dev) when this
runs as root; otherwise their rows are skipped with a note. Results go to DIR (default
build/bench-results): results.csv, results.json and the table as table.txt. --quick runs
everything at a tiny size, only to prove that it works (as CI does). --write-docs (a full run
only) also writes the tables into docs/performance.md between its compare.py markers, stamped
with the date, the machine and the commit.
"""
import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = os.path.join(ROOT, "build", "release")
DOCS = os.path.join(ROOT, "docs", "performance.md")
DOCS_BEGIN = "<!-- compare.py:begin -->"
DOCS_END = "<!-- compare.py:end -->"
SPD_PUBLISHED = {  # scenes/spd/README.md: eye rays that hit, reflected, refracted, shadow
    "balls": (263169, 175095, 0, 954368),
    "teapot": (161120, 225248, 0, 407656),
}
# Issue 22's targets: the most each ratio may be (docs/performance.md, "Speed against the peers").
TARGETS = {
    "packets": 1.0,  # Tessera's time / Embree's 16-ray packets, primary and shadow rays
    "build": 1.0,  # Tessera's build / Embree's default (RTC_BUILD_QUALITY_MEDIUM), same threads
    "bytes_per_triangle": 40.0,  # the BVH and the triangle data
    "povray": 0.15,  # Tessera's trace time / POV-Ray's, whitted and soft-shadows
    "png_share": 0.10,  # PNG encoding / the whitted trace, at the most threads of the run
    "http_ms": 0.5,  # 32x32 over HTTP beyond X-Render-Ms + X-Encode-Ms, p50
}


def run(cmd, **kw):
    return subprocess.run(cmd, check=True, capture_output=True, text=True, **kw)


def ensure_peers(notes):
    missing = [p for p, probe in (("povray", "povray"), ("libembree-dev", None))
               if (probe and shutil.which(probe) is None)
               or (probe is None and not os.path.exists("/usr/include/embree3/rtcore.h"))]
    if missing and os.geteuid() == 0:
        print("installing peers from Debian:", " ".join(missing), flush=True)
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        subprocess.run(["apt-get", "install", "-y", "-qq", "--no-install-recommends", *missing],
                       check=False, env=env, capture_output=True)
    for p in missing:
        ok = shutil.which("povray") if p == "povray" else os.path.exists(
            "/usr/include/embree3/rtcore.h")
        if not ok:
            notes.append(f"{p} is not installed (run as root to install it): its rows are skipped")


def build():
    # The release build as users get it: with the renderer's profile (scripts/build-release.sh).
    embree = os.path.exists("/usr/include/embree3/rtcore.h")
    run([os.path.join(ROOT, "scripts", "build-release.sh"), "--", "render_bench", "tessera",
         "http_bench"] + (["embree_bench"] if embree else []), cwd=ROOT)


def peers_dir():
    d = os.path.join(ROOT, "bench", "peers", "povray")
    return d if os.path.exists(os.path.join(d, "whitted.pov")) else None


def pov_fov(size):
    """Our vertical field of view for POV-Ray's 60-degree horizontal one at this size (the
    JSON scenes carry it for 4:3 images; POV-Ray keeps the horizontal angle at any aspect)."""
    w, h = (int(v) for v in size.split("x"))
    return 2 * math.degrees(math.atan(math.tan(math.radians(30)) * h / w))


def render_bench(scenes, size, threads, repeat, samples=None, fov=None):
    """Tessera's best trace time etc., one dict per (scene, threads)."""
    with tempfile.NamedTemporaryFile(suffix=".csv", delete=False) as f:
        out = f.name
    cmd = [os.path.join(BUILD, "bench", "render_bench"), "--size", size, "--threads",
           ",".join(map(str, threads)), "--repeat", str(repeat), "--csv", out]
    if samples:
        cmd += ["--samples", str(samples)]
    if fov:
        cmd += ["--fov", repr(fov)]
    run(cmd + scenes)
    with open(out) as f:
        rows = list(csv.DictReader(f))
    os.unlink(out)
    return rows


def povray_view(scene, size):
    """The JSON scene as the POV-Ray comparison renders it: its size, one sample, and POV-Ray's
    field of view."""
    w, h = size.split("x")
    with open(scene) as f:
        s = json.load(f)
    s["image"] = {"width": int(w), "height": int(h)}
    s.setdefault("render", {})["samples"] = 1
    s.setdefault("camera", {})["fov"] = pov_fov(size)
    return s


def tessera_wall(s, threads):
    """Wall time of `tessera render` for scene `s` (the whole program), and its image."""
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "scene.json")
        with open(path, "w") as f:
            json.dump(s, f)
        start = time.monotonic()
        run([os.path.join(BUILD, "client", "tessera"), "render", path, "-o",
             os.path.join(d, "out.png"), "--threads", str(threads)])
        return time.monotonic() - start, read_png(os.path.join(d, "out.png"))


def per_ray_ratio(row, p):
    """Tessera's time per ray (its stats' rays) over POV-Ray's (its Rays + Shadow Ray Tests):
    the two do not trace the same number of rays."""
    if not p["rays"] or not row["rays"]:
        return None
    return (row["tessera_s"] / row["rays"]) / (p["trace_s"] / p["rays"])


def cli_png(scene_path, size, threads, repeat):
    """`tessera render --stats` of the scene at `size` on each thread count, `repeat` times:
    the best encoding and trace times (its encode_ms and ms) per thread count, and whether
    every PNG written, on any thread count, has the same bytes."""
    w, h = (int(v) for v in size.split("x"))
    with open(scene_path) as f:
        s = json.load(f)
    s["image"] = {"width": w, "height": h}
    best, images = {}, set()
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "scene.json")
        with open(path, "w") as f:
            json.dump(s, f)
        for _ in range(repeat):
            for t in threads:
                out = os.path.join(d, f"out-{t}.png")
                p = run([os.path.join(BUILD, "client", "tessera"), "render", path, "-o", out,
                         "--threads", str(t), "--stats"])
                st = json.loads(p.stderr.strip().splitlines()[-1])
                with open(out, "rb") as f:
                    png = f.read()
                images.add(png)
                b = best.setdefault(t, {"encode_ms": math.inf, "ms": math.inf})
                b["encode_ms"] = min(b["encode_ms"], st["encode_ms"])
                b["ms"] = min(b["ms"], st["ms"])
                b["png_bytes"] = len(png)
    return best, len(images) == 1


def http_overhead(repeat):
    """http_bench's overhead measure alone: a 32x32 render through POST /v1/render, the time
    beyond the server's own X-Render-Ms + X-Encode-Ms (p50, p90) and the library's time."""
    p = run([os.path.join(BUILD, "bench", "http_bench"), "--overhead-only", "--repeat",
             str(repeat)])
    m = re.search(r"overhead\s+(\d+)x(\d+), \d+ renders each way: library median ([\d.]+) ms, "
                  r"HTTP median ([\d.]+) ms.*beyond its X-Render-Ms \+ X-Encode-Ms: p50 ([\d.]+) "
                  r"ms, p90 ([\d.]+) ms", p.stdout)
    if not m:
        raise RuntimeError(f"http_bench printed no overhead line: {p.stdout[-400:]}")
    return {"size": f"{m.group(1)}x{m.group(2)}", "library_ms": float(m.group(3)),
            "http_ms": float(m.group(4)), "beyond_p50_ms": float(m.group(5)),
            "beyond_p90_ms": float(m.group(6))}


def targets(rows):
    """Issue 22's targets: per target, the worst value of this run against its limit (None
    where the run has no such rows, its peer missing)."""
    emb = [r for r in rows if r["comparison"] == "embree"]
    pov = [r for r in rows if r["comparison"] == "povray" and "ratio" in r
           and not r["scene"].startswith("terrain")]
    per_ray = [r for r in pov if r.get("per_ray_ratio") is not None]
    png = [r for r in rows if r["comparison"] == "png"]
    png_top = [r for r in png if r["threads"] == max(q["threads"] for q in png)]
    http = [r for r in rows if r["comparison"] == "http"]
    mem = [r for r in rows if r["comparison"] == "memory"]
    worst = lambda xs: max(xs) if xs else None
    big = _triangles(mem[0]["triangles"]).replace(" ", "") if mem else "4M"
    out = [
        ("1", "primary rays / Embree 16-ray packets", worst([r["ratio16_primary"] for r in emb]),
         TARGETS["packets"], "x"),
        ("1", "shadow rays / Embree 16-ray packets", worst([r["ratio16_shadow"] for r in emb]),
         TARGETS["packets"], "x"),
        ("1", "both / Embree 16-ray packets", worst([r["ratio16"] for r in emb]),
         TARGETS["packets"], "x"),
        ("2", "build / Embree default, same threads",
         worst([r["build_default_ratio"] for r in emb]), TARGETS["build"], "x"),
        ("3", "BVH + triangles, bytes per triangle",
         worst([r["bytes_per_triangle"] for r in emb]), TARGETS["bytes_per_triangle"], "B"),
        ("3", "the rest of the World, bytes per triangle",
         worst([r["world_bytes_per_triangle"] - r["bytes_per_triangle"] for r in emb]), None, "B"),
        ("3", f"peak RSS of the {big}-triangle render", worst([r["peak_rss_mb"] for r in mem]),
         None, "MB"),
        ("4", "trace time / POV-Ray's", worst([r["ratio"] for r in pov]), TARGETS["povray"], "x"),
        ("4", "time per ray / POV-Ray's", worst([r["per_ray_ratio"] for r in per_ray]),
         TARGETS["povray"], "x"),
        ("5", "PNG encoding / whitted trace" + (f", {png_top[0]['threads']} threads" if png_top
                                                else "") + ", CLI",
         worst([r["share"] for r in png_top]), TARGETS["png_share"], "%"),
        ("5", "the same in one process, warm (render_bench)",
         worst([r["warm_share"] for r in png_top]), TARGETS["png_share"], "%"),
        ("5", "PNG bytes the same on every thread count",
         (0.0 if all(r["identical"] for r in png) else 1.0) if png else None, 0.0, "same"),
        ("6", "32x32 over HTTP beyond X-Render-Ms + X-Encode-Ms, p50",
         worst([r["beyond_p50_ms"] for r in http]), TARGETS["http_ms"], "ms"),
    ]
    return [{"target": t, "what": what, "worst": v, "limit": limit, "unit": unit,
             "met": None if v is None or limit is None else v <= limit}
            for t, what, v, limit, unit in out]


def _target_value(v, unit):
    if v is None:
        return "-"
    if unit == "%":
        return f"{100 * v:.1f}%"
    if unit == "same":
        return "yes" if v == 0 else "no"
    if unit == "x":
        return f"{v:.2f}"
    return f"{_sig(v)} {unit}"


def povray(pov_dir, pov, size, threads, extra=(), lib=None):
    """POV-Ray's own trace time and ray count, and the wall time of the process."""
    w, h = size.split("x")
    with tempfile.TemporaryDirectory() as d:
        cmd = ["povray", "-D", f"+I{pov}", f"+O{os.path.join(d, 'out.png')}", f"+W{w}", f"+H{h}",
               "-A", f"+WT{threads}", *extra]
        if lib:
            cmd.append(f"+L{lib}")
        start = time.monotonic()
        p = subprocess.run(cmd, cwd=pov_dir, capture_output=True, text=True)
        wall = time.monotonic() - start
        text = p.stdout + p.stderr
        trace = re.search(r"Trace Time:.*\(([\d.]+) seconds\)", text)
        rays = re.search(r"Rays:\s+(\d+)", text)
        shadows = re.search(r"Shadow Ray Tests:\s+(\d+)", text)
        if p.returncode != 0 or not trace:
            raise RuntimeError(f"povray failed on {pov}: {text[-400:]}")
        image = read_png(os.path.join(d, "out.png"))
        return {"trace_s": float(trace.group(1)), "wall_s": wall,
                "rays": int(rays.group(1)) + int(shadows.group(1)) if rays and shadows else None,
                "image": image}


def read_png(path):
    """8-bit RGB(A) PNG -> (width, height, rows of RGB bytes); the standard library only."""
    with open(path, "rb") as f:
        data = f.read()
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        length = int.from_bytes(data[pos:pos + 4], "big")
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height = int.from_bytes(body[0:4], "big"), int.from_bytes(body[4:8], "big")
            depth, color = body[8], body[9]
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    if depth != 8 or color not in (2, 6):
        return None
    bpp = 3 if color == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * bpp
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        prev = line
        rows.append(bytes(line[j] for j in range(stride) if bpp == 3 or j % 4 != 3))
    return width, height, rows


def alternating(repeat, threads, run_tessera, run_pov):
    """Tessera's and POV-Ray's best times of `repeat` rounds that alternate the two (this
    machine's speed drifts by tens of percent over minutes: best-of-N taken at different
    moments would compare different machines). run_tessera() gives {threads: render_bench
    row}; run_pov(t) a povray() result, or None without POV-Ray."""
    best_t, best_p = {}, {}
    for _ in range(repeat):
        for t, r in run_tessera().items():
            if t not in best_t or float(r["trace_ms"]) < float(best_t[t]["trace_ms"]):
                best_t[t] = r
        for t in threads:
            p = run_pov(t)
            if p is not None and (t not in best_p or p["trace_s"] < best_p[t]["trace_s"]):
                best_p[t] = p
    return best_t, best_p


def sky_agreement(tessera_image, pov_image, sky):
    """Fraction of pixels that both images call sky, or both call something else: the same
    hits. POV-Ray is left-handed, so its image is mirrored left for right before comparing."""
    a, b = tessera_image, pov_image
    if not a or not b or a[:2] != b[:2]:
        return None
    w, h = a[0], a[1]
    agree = 0
    for y in range(h):
        ra, rb = a[2][y], b[2][y]
        for x in range(w):
            pa = ra[3 * x:3 * x + 3]
            xb = w - 1 - x
            pb = rb[3 * xb:3 * xb + 3]
            sa = all(abs(pa[k] - sky[k]) <= 3 for k in range(3))
            sb = all(abs(pb[k] - sky[k]) <= 3 for k in range(3))
            agree += sa == sb
    return agree / (w * h)


def machine_stamp(build_note):
    """Date, machine, system, compiler and commit of this run, as the docs' tables name them."""
    model, family, avx512 = "unknown CPU", None, False
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                key, _, value = line.partition(":")
                key, value = key.strip(), value.strip()
                if key == "model name" and model == "unknown CPU":
                    model = value
                elif key == "cpu family" and family is None:
                    family = value
                elif key == "flags":
                    avx512 = avx512 or "avx512f" in value.split()
    except OSError:
        pass
    traits = ", ".join(t for t in (f"family {family}" if family else "",
                                   "AVX-512" if avx512 else "") if t)
    machine = f"{model} ({traits}), {os.cpu_count()} cores" if traits else \
        f"{model}, {os.cpu_count()} cores"
    system = ""
    try:
        with open("/etc/os-release") as f:
            release = dict(l.rstrip("\n").split("=", 1) for l in f if "=" in l)
        system = " ".join(release.get(k, "").strip('"') for k in ("NAME", "VERSION_ID")).strip()
    except OSError:
        pass
    compiler = ""
    for found in sorted(__import__("glob").glob(os.path.join(BUILD, "CMakeFiles", "*",
                                                             "CMakeCXXCompiler.cmake"))):
        with open(found) as f:
            text = f.read()
        cid = re.search(r'set\(CMAKE_CXX_COMPILER_ID "([^"]*)"\)', text)
        ver = re.search(r'set\(CMAKE_CXX_COMPILER_VERSION "([^"]*)"\)', text)
        if cid and ver:
            compiler = f"{'GCC' if cid.group(1) == 'GNU' else cid.group(1)} " \
                       f"{ver.group(1).split('.')[0]}"
    commit = "unknown commit"
    try:
        head = run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"]).stdout.strip()
        # The figures belong to the code: the docs file this run writes does not make it dirty.
        dirty = run(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no", "--",
                     ".", ":(exclude)docs/performance.md"]).stdout.strip()
        commit = head + ("-dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        pass
    return {"date": time.strftime("%Y-%m-%d"), "machine": machine, "system": system,
            "compiler": compiler, "commit": commit, "build": build_note}


def _sig(x):
    """Three significant digits, as the docs print times and counts (0.516, 29.8, 163)."""
    if x >= 100:
        return f"{x:.0f}"
    return f"{x:#.3g}".rstrip(".")


def _mega(x):
    return f"{_sig(x / 1e6)} M"


def _triangles(n):
    """968 -> "1 k", 100352 -> "100 k", 999698 -> "1 M", 3998792 -> "4 M"."""
    thousands = round(n / 1000)
    return f"{max(thousands, 1)} k" if thousands < 1000 else f"{round(n / 1e6, 1):g} M"


def docs_block(rows, notes, stamp):
    """The tables of one run as markdown, for docs/performance.md between its markers."""
    out = [f"Run of `python3 bench/compare.py --write-docs` on {stamp['date']}: "
           f"{stamp['machine']}, {', '.join(t for t in (stamp['system'], stamp['compiler']) if t)}"
           f", {stamp['build']}, commit `{stamp['commit']}`.", ""]
    goals = [t for t in targets(rows) if t["worst"] is not None]
    if goals:
        out += ["**Issue 22's targets** (the worst value of the run, 1 and 2 threads, every size; "
                "the tables below give each):", "",
                "| target | what | worst | at most | met |", "| --- | --- | --- | --- | --- |"]
        for t in goals:
            met = "" if t["met"] is None else "**yes**" if t["met"] else "no"
            limit = "" if t["limit"] is None else _target_value(t["limit"], t["unit"])
            out.append(f"| {t['target']} | {t['what']} | {_target_value(t['worst'], t['unit'])} "
                       f"| {limit} | {met} |")
        out.append("")
    pov = [r for r in rows if r["comparison"] == "povray"]
    if pov:
        out += [f"**Against POV-Ray 3.7** (its own \"Trace Time\"; {pov[0]['size']}, one sample, "
                "max depth 8):", "",
                "| scene | threads | Tessera | POV-Ray | ratio | Tessera rays | POV-Ray rays "
                "| ratio per ray | Tessera rays/s |",
                "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for r in pov:
            terrain = r["scene"].startswith("terrain")
            name = (f"terrain of {_triangles(int(r['scene'].split()[1])).replace(' ', '')} "
                    "triangles (mesh.pov)") if terrain else f"{r['scene']}.json"
            mark = lambda v: (f"**{v:.2f}**" if not terrain and v <= TARGETS["povray"]
                              else f"{v:.2f}")
            if "ratio" in r:
                ratio = mark(r["ratio"])
                peer = f"{_sig(r['peer_s'])} s"
            else:
                ratio = peer = "-"
            peer_rays = _mega(r["peer_rays"]) if r.get("peer_rays") else "-"
            per_ray = mark(r["per_ray_ratio"]) if r.get("per_ray_ratio") is not None else "-"
            out.append(f"| {name} | {r['threads']} | {_sig(r['tessera_s'])} s | {peer} | {ratio} "
                       f"| {_mega(r['rays'])} | {peer_rays} | {per_ray} | "
                       f"{_mega(r['rays_per_s'])} |")
        out.append("")
        sky = [r["sky_agreement"] for r in pov if r.get("sky_agreement") is not None]
        if sky:
            out.append(f"Sky pixels that agree with POV-Ray's image (the lower of the scenes): "
                       f"{100 * min(sky):.1f}%.")
        walls = [r for r in pov if r["scene"] == "whitted" and "peer_wall_s" in r]
        if walls:
            w = max(walls, key=lambda r: r["threads"])
            out.append(f"Wall time of the whole program, whitted, {w['threads']} threads: "
                       f"`tessera render` {_sig(w['tessera_wall_s'])} s, `povray` "
                       f"{_sig(w['peer_wall_s'])} s.")
        out.append("")
    emb = [r for r in rows if r["comparison"] == "embree"]
    if emb:
        bold = lambda v, limit: f"**{v:.2f}**" if v <= limit else f"{v:.2f}"
        out += ["**Against Embree 3** (the same rays over the terrain; ratio = Tessera time / "
                "Embree time; bold: at most 1.0, target 1):", "",
                "| triangles | threads | Tessera primary / shadow | Embree 16-ray primary / shadow "
                "| ratio primary | ratio shadow | ratio both | Embree 1-ray both | ratio |",
                "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        for r in emb:
            n = int(r["scene"].split()[1])
            out.append(f"| {_triangles(n)} | {r['threads']} | {r['tessera_primary_s']:.3f} / "
                       f"{r['tessera_shadow_s']:.3f} s | {r['peer16_primary_s']:.3f} / "
                       f"{r['peer16_shadow_s']:.3f} s | "
                       f"{bold(r['ratio16_primary'], TARGETS['packets'])} | "
                       f"{bold(r['ratio16_shadow'], TARGETS['packets'])} | "
                       f"{bold(r['ratio16'], TARGETS['packets'])} | {r['peer_s']:.3f} s | "
                       f"{r['ratio']:.2f} |")
        out += ["", "**Build and memory** (build: the whole World against Embree's default "
                "quality, `RTC_BUILD_QUALITY_MEDIUM`, each on the row's threads, bold at most "
                "1.0, target 2; against Embree HQ on all threads beside it. Bytes per triangle: "
                f"the BVH and the triangle data, bold at most {TARGETS['bytes_per_triangle']:.0f}"
                ", target 3; the rest of the World apart):", "",
                "| triangles | threads | Tessera build | Embree default | ratio | ratio vs Embree "
                "HQ, all threads | BVH + triangles B/tri | rest of the World B/tri | Embree HQ "
                "B/tri |", "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
        seen = set()
        for r in emb:
            n = int(r["scene"].split()[1])
            first = n not in seen  # the bytes and the all-threads build: one per size
            seen.add(n)
            hq = f"{_sig(r['build_s'])} s ({r['build_ratio']:.2f}x)" if first else ""
            bvh = (f"**{r['bytes_per_triangle']:.1f}**"
                   if r["bytes_per_triangle"] <= TARGETS["bytes_per_triangle"]
                   else f"{r['bytes_per_triangle']:.1f}") if first else ""
            rest = f"{r['world_bytes_per_triangle'] - r['bytes_per_triangle']:.1f}" if first else ""
            peer = f"{r['peer_bytes_per_triangle']:.1f}" if first else ""
            out.append(f"| {_triangles(n)} | {r['threads']} | {_sig(r['build_threads_s'])} s | "
                       f"{_sig(r['peer_default_build_threads_s'])} s | "
                       f"{bold(r['build_default_ratio'], TARGETS['build'])} | {hq} | {bvh} | "
                       f"{rest} | {peer} |")
        out.append("")
        w, h = (int(v) for v in emb[0]["size"].split("x"))
        shadow = max(r["rays"] - w * h for r in emb)
        hits = [r["hit_mismatch"] for r in emb]
        occl = [r["occlusion_mismatch"] for r in emb]
        out.append(f"Answers compared first: hit or miss differs on at most {max(hits)} of "
                   f"{w * h:,} primary rays; shadow answers on {min(occl)} to {max(occl)} of "
                   f"about {_mega(shadow)}.")
        growth = [r for r in rows if r["comparison"] == "growth"]
        per_ray = [r for r in growth if r["scene"].startswith("time per ray")]
        builds = [r["ratio"] for r in growth if r["scene"].startswith("build")
                  and int(r["scene"].split()[-1]) >= 100000]
        if per_ray:
            g = per_ray[0]
            small, large = (int(v) for v in g["scene"].split()[3::2])
            out.append(f"Time per ray from {_triangles(small).replace(' ', '')} to "
                       f"{_triangles(large).replace(' ', '')} triangles: {g['ratio']:.2f}x "
                       f"({g['note'].replace('embree', 'Embree')}x).")
        if builds:
            out.append(f"Build: {min(builds):.1f} to {max(builds):.1f} ns per n log2 n triangles "
                       "from 100k up.")
        out.append("")
    png = [r for r in rows if r["comparison"] == "png"]
    if png:
        out += [f"**PNG encoding** of whitted at {png[0]['size']}, against its trace (`tessera "
                f"render --stats`: `encode_ms` and `ms`, one encoding in a fresh process; beside "
                f"it `render_bench`'s, warm, in one process; target 5, at most "
                f"{100 * TARGETS['png_share']:.0f}%):", "",
                "| threads | encoding | trace | share | warm encoding | warm trace | warm share "
                "| file |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
        out += [f"| {r['threads']} | {_sig(1000 * r['tessera_s'])} ms | {_sig(r['trace_s'])} s | "
                f"{100 * r['share']:.1f}% | {_sig(1000 * r['warm_encode_s'])} ms | "
                f"{_sig(r['warm_trace_s'])} s | {100 * r['warm_share']:.1f}% | "
                f"{r['png_bytes']:,} bytes |" for r in png]
        out += ["", "The files of every thread count: " +
                ("the same bytes." if all(r["identical"] for r in png) else "**not** the same "
                 "bytes."), ""]
    mem = [r for r in rows if r["comparison"] == "memory"]
    for r in mem:
        out += [f"**The {_triangles(r['triangles']).replace(' ', '')}-triangle terrain's render** "
                f"(`render_bench`, {r['size']}, {r['threads']} threads: the scene as given, its "
                f"World and the image in one process): peak RSS {r['peak_rss_mb']:.0f} MB; "
                f"build {_sig(r['build_s'])} s, trace {_sig(r['tessera_s'])} s.", ""]
    http = [r for r in rows if r["comparison"] == "http"]
    for r in http:
        out += [f"**HTTP** (`http_bench --overhead-only`, {r['size']} renders through POST "
                f"/v1/render on a server in the process): beyond the server's own X-Render-Ms + "
                f"X-Encode-Ms, p50 {_sig(r['beyond_p50_ms'])} ms (target 6: at most "
                f"{TARGETS['http_ms']} ms), p90 {_sig(r['beyond_p90_ms'])} ms; the request "
                f"{_sig(r['http_ms'])} ms median against {_sig(r['library_ms'])} ms through the "
                "library.", ""]
    spd = [r for r in rows if r["comparison"] == "spd"]
    if spd:
        out += ["**The SPD scenes** under `--spd`:", "",
                "| scene | threads | time | rays | ray counts within |", "| --- | --- | --- | --- | --- |"]
        out += [f"| {r['scene']} | {r['threads']} | {_sig(r['tessera_s'])} s | {_mega(r['rays'])} "
                f"| {100 * r['count_error']:.1f}% |" for r in spd]
        out += ["", "| scene | | eye rays that hit | reflected | refracted | shadow |",
                "| --- | --- | --- | --- | --- | --- |"]
        done = set()
        for r in spd:
            if r["scene"] in done:
                continue  # the counts do not depend on the threads
            done.add(r["scene"])
            out.append(f"| {r['scene']} | published | " + " | ".join(f"{c:,}" for c in r["published"])
                       + " |")
            out.append("| | Tessera | " + " | ".join(f"{c:,}" for c in r["counts"]) + " |")
        out.append("")
    out += [f"Note: {n}." for n in notes]
    while out and out[-1] == "":
        out.pop()
    return "\n".join(out) + "\n"


def write_docs(path, block):
    """Replaces what lies between the markers in `path` by `block`; the rest is untouched."""
    with open(path) as f:
        text = f.read()
    begin, end = text.find(DOCS_BEGIN), text.find(DOCS_END)
    if begin < 0 or end < begin:
        raise SystemExit(f"{path}: no {DOCS_BEGIN} ... {DOCS_END} to write the tables between")
    text = text[:begin + len(DOCS_BEGIN)] + "\n" + block + text[end:]
    with open(path, "w") as f:
        f.write(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="tiny sizes, to prove it runs")
    ap.add_argument("--out", default=os.path.join(ROOT, "build", "bench-results"))
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--size", default=None, help="image size for the scene comparisons")
    ap.add_argument("--no-build", action="store_true",
                    help="use the programs already built (for ctest)")
    ap.add_argument("--build-dir", default=BUILD, help="the build to use (default build/release)")
    ap.add_argument("--write-docs", action="store_true",
                    help="write the tables into docs/performance.md (full runs only)")
    args = ap.parse_args()
    if args.write_docs and args.quick:
        ap.error("--write-docs records a full run; --quick's tiny sizes would replace its figures")
    globals()["BUILD"] = os.path.abspath(args.build_dir)
    threads = [int(t) for t in args.threads.split(",")]
    size = args.size or ("64x36" if args.quick else "1920x1080")
    repeat = 1 if args.quick else 3
    notes, rows = [], []
    if not args.no_build:
        ensure_peers(notes)
        build()
    os.makedirs(args.out, exist_ok=True)
    pov_dir = peers_dir()
    have_pov = shutil.which("povray") is not None and pov_dir is not None

    # 1. The scenes against POV-Ray (samples as the .pov files: one per pixel).
    scenes = [("whitted", os.path.join(ROOT, "scenes", "whitted.json"), "whitted.pov"),
              ("soft-shadows", os.path.join(ROOT, "scenes", "soft-shadows.json"), "soft.pov")]
    for name, path, pov in scenes:
        view = povray_view(path, size)
        tess, pov_runs = alternating(
            repeat, threads,
            lambda: {int(r["threads"]): r for r in render_bench(
                [path], size, threads, 1, samples=1, fov=view["camera"]["fov"])},
            lambda t: povray(pov_dir, pov, size, t) if have_pov else None)
        for t in threads:
            r = tess[t]
            wall, image = tessera_wall(view, t)
            row = {"comparison": "povray", "scene": name, "size": size, "threads": t,
                   "tessera_s": float(r["trace_ms"]) / 1000, "rays": int(r["rays"]),
                   "rays_per_s": float(r["mrays_per_s"]) * 1e6, "tessera_wall_s": wall}
            if have_pov:
                p = pov_runs[t]
                row.update(peer="POV-Ray 3.7", peer_s=p["trace_s"], peer_wall_s=p["wall_s"],
                           peer_rays=p["rays"], ratio=row["tessera_s"] / p["trace_s"],
                           per_ray_ratio=per_ray_ratio(row, p))
                if t == threads[0]:  # the images do not depend on the threads
                    sky = tuple(round(255 * (1.055 * c ** (1 / 2.4) - 0.055))
                                for c in view["render"]["background"])
                    row["sky_agreement"] = sky_agreement(image, p["image"], sky)
            rows.append(row)

    # 2. The terrain of mesh.pov (1M triangles) against POV-Ray, for reference.
    tri = 2000 if args.quick else 1000000
    mesh_dir = None
    if have_pov:
        mesh_dir = tempfile.mkdtemp()
        n = 708 if not args.quick else 33
        run([sys.executable, os.path.join(pov_dir, "gen_mesh.py"), str(n),
             os.path.join(mesh_dir, "terrain_mesh.inc")])
    tess, pov_runs = alternating(
        repeat, threads,
        lambda: {int(r["threads"]): r for r in render_bench([f"terrain:{tri}"], size, threads, 1)},
        lambda t: povray(pov_dir, "mesh.pov", size, t, lib=mesh_dir) if mesh_dir else None)
    for t in threads:
        r = tess[t]
        row = {"comparison": "povray", "scene": f"terrain {int(r['triangles'])} triangles",
               "size": size, "threads": t, "tessera_s": float(r["trace_ms"]) / 1000,
               "rays": int(r["rays"]), "rays_per_s": float(r["mrays_per_s"]) * 1e6,
               "build_s": float(r["build_ms"]) / 1000, "peak_rss_mb": float(r["peak_rss_mb"])}
        if mesh_dir:
            p = pov_runs[t]
            row.update(peer="POV-Ray 3.7", peer_s=p["trace_s"], peer_wall_s=p["wall_s"],
                       peer_rays=p["rays"], ratio=row["tessera_s"] / p["trace_s"],
                       per_ray_ratio=per_ray_ratio(row, p))
        rows.append(row)
    if mesh_dir:
        shutil.rmtree(mesh_dir)

    # 3. Embree on the very same rays.
    embree = os.path.join(BUILD, "bench", "embree_bench")
    if os.path.exists(embree):
        sizes = [1000, 10000] if args.quick else [1000, 10000, 100000, 1000000, 4000000]
        for n in sizes:
            with tempfile.NamedTemporaryFile(suffix=".csv", delete=False) as f:
                out = f.name
            p = run([embree, "--triangles", str(n), "--size", size, "--threads", args.threads,
                     "--repeat", str(repeat), "--csv", out])
            print(p.stdout, flush=True)
            with open(out) as f:
                for r in csv.DictReader(f):
                    rows.append({"comparison": "embree", "scene": f"terrain {r['triangles']} triangles",
                                 "size": size, "threads": int(r["threads"]),
                                 "tessera_s": float(r["tessera_s"]), "peer": "Embree 3 (1 ray)",
                                 "peer_s": float(r["embree1_s"]), "ratio": float(r["ratio1"]),
                                 "peer16_s": float(r["embree16_s"]), "ratio16": float(r["ratio16"]),
                                 "rays": int(float(r["rays"])),
                                 "rays_per_s": float(r["rays"]) / float(r["tessera_s"]),
                                 "build_s": float(r["tessera_build_s"]),
                                 "peer_build_s": float(r["embree_build_s"]),
                                 "build_ratio": float(r["build_ratio"]),
                                 "bytes_per_triangle": float(r["tessera_bytes_per_tri"]),
                                 "peer_bytes_per_triangle": float(r["embree_bytes_per_tri"]),
                                 "peak_rss_mb": float(r["peak_rss_mb"]),
                                 "hit_mismatch": int(r["hit_mismatch"]),
                                 "occlusion_mismatch": int(r["occlusion_mismatch"]),
                                 "tessera_primary_s": float(r["tessera_primary_s"]),
                                 "tessera_shadow_s": float(r["tessera_shadow_s"]),
                                 "peer1_primary_s": float(r["embree1_primary_s"]),
                                 "peer1_shadow_s": float(r["embree1_shadow_s"]),
                                 "peer16_primary_s": float(r["embree16_primary_s"]),
                                 "peer16_shadow_s": float(r["embree16_shadow_s"]),
                                 "ratio16_primary": float(r["tessera_primary_s"])
                                 / float(r["embree16_primary_s"]),
                                 "ratio16_shadow": float(r["tessera_shadow_s"])
                                 / float(r["embree16_shadow_s"]),
                                 "peer_default_build_s": float(r["embree_default_build_s"]),
                                 # On this row's thread count, each side.
                                 "build_threads_s": float(r["tessera_build_threads_s"]),
                                 "peer_default_build_threads_s":
                                     float(r["embree_default_build_threads_s"]),
                                 "build_default_ratio": float(r["tessera_build_threads_s"])
                                 / float(r["embree_default_build_threads_s"]),
                                 "world_bytes_per_triangle":
                                     float(r["tessera_world_bytes_per_tri"])})
            os.unlink(out)
    else:
        notes.append("embree_bench was not built (libembree-dev missing): Embree rows skipped")

    # 4. SPD scenes under the SPD procedure.
    for name in ("balls", "teapot"):
        path = os.path.join(ROOT, "scenes", "spd", f"{name}.nff")
        for t in threads:
            with tempfile.TemporaryDirectory() as d:
                start = time.monotonic()
                p = run([os.path.join(BUILD, "client", "tessera"), "render", path, "--spd",
                         "--stats", "--threads", str(t), "-o", os.path.join(d, "o.png")])
                wall = time.monotonic() - start
            st = json.loads(p.stderr.strip().splitlines()[-1])
            counts = (st["camera_hits"], st["reflection_rays"], st["refraction_rays"],
                      st["shadow_rays"])
            pub = SPD_PUBLISHED[name]
            rows.append({"comparison": "spd", "scene": name, "size": f"{st['width']}x{st['height']}",
                         "threads": t, "tessera_s": st["ms"] / 1000, "tessera_wall_s": wall,
                         "rays": st["rays"], "rays_per_s": st["rays_per_second"],
                         "counts": counts, "published": pub,
                         "count_error": max(abs(c - q) / q for c, q in zip(counts, pub) if q)})

    # 5. PNG encoding against the Whitted trace time, as the CLI's --stats gives both, and
    # the files of every thread count compared byte for byte.
    # The CLI encodes once in a fresh process (its memory touched for the first time);
    # render_bench's encodings, after a warm-up in one process, are beside them.
    whitted_json = os.path.join(ROOT, "scenes", "whitted.json")
    best, identical = cli_png(whitted_json, size, threads, repeat)
    warm = {int(r["threads"]): r for r in render_bench([whitted_json], size, threads, repeat)}
    for t in threads:
        b = best[t]
        rows.append({"comparison": "png", "scene": "whitted", "size": size, "threads": t,
                     "tessera_s": b["encode_ms"] / 1000, "trace_s": b["ms"] / 1000,
                     "share": b["encode_ms"] / b["ms"], "png_bytes": b["png_bytes"],
                     "identical": identical,
                     "warm_encode_s": float(warm[t]["png_ms"]) / 1000,
                     "warm_trace_s": float(warm[t]["trace_ms"]) / 1000,
                     "warm_share": float(warm[t]["png_share"])})

    # 6. The 4M-triangle terrain's render (render_bench: scene, World and image in one
    # process) on the most threads: its peak resident memory.
    big = 2000 if args.quick else 4000000
    for r in render_bench([f"terrain:{big}"], size, [max(threads)], 1):
        rows.append({"comparison": "memory", "scene": f"terrain {int(r['triangles'])} triangles",
                     "size": size, "threads": int(r["threads"]), "triangles": int(r["triangles"]),
                     "tessera_s": float(r["trace_ms"]) / 1000, "rays": int(r["rays"]),
                     "build_s": float(r["build_ms"]) / 1000,
                     "peak_rss_mb": float(r["peak_rss_mb"])})

    # 7. A 32x32 render over HTTP beyond the server's own render and encode times.
    h = http_overhead(20 if args.quick else 300)
    rows.append({"comparison": "http", "scene": "POST /v1/render", "size": h["size"],
                 "threads": 0, "tessera_s": h["beyond_p50_ms"] / 1000, **h})

    # Growth with the number of triangles: time per ray (should at most double from 1k to 1M)
    # and build time against n log n.
    emb = [r for r in rows if r["comparison"] == "embree" and r["threads"] == threads[0]]
    if len(emb) >= 2:
        by_n = {int(r["scene"].split()[1]): r for r in emb}
        small, large = min(by_n), max(n for n in by_n if n <= 1100000)
        per_ray = {n: r["tessera_s"] / r["rays"] for n, r in by_n.items()}
        rows.append({"comparison": "growth", "scene": f"time per ray {small} -> {large}",
                     "size": size, "threads": threads[0], "tessera_s": per_ray[large],
                     "ratio": per_ray[large] / per_ray[small],
                     "peer_s": by_n[large]["peer_s"] / by_n[large]["rays"],
                     "note": "embree's own growth "
                             f"{(by_n[large]['peer_s'] / by_n[large]['rays']) / (by_n[small]['peer_s'] / by_n[small]['rays']):.2f}"})
        for n, r in sorted(by_n.items()):
            rows.append({"comparison": "growth", "scene": f"build / (n log2 n) at {n}",
                         "size": size, "threads": threads[0], "tessera_s": r["build_s"],
                         "ratio": r["build_s"] / (n * math.log2(n)) * 1e9,
                         "note": "ns per n log2 n"})

    # Table, CSV, JSON.
    lines = [f"Tessera against its peers, {time.strftime('%Y-%m-%d')}, "
             f"{os.uname().machine}, {os.cpu_count()} cores"]
    lines.append(f"{'what':<10} {'scene':<28} {'size':>9} {'thr':>3} {'tessera s':>10} "
                 f"{'peer s':>9} {'ratio':>6} {'rays':>11} {'Mrays/s':>8} {'build s':>8} "
                 f"{'B/tri':>6} {'RSS MB':>7}  notes")
    for r in rows:
        note = ""
        if r["comparison"] == "povray" and "peer_wall_s" in r:
            note = f"wall: tessera {r.get('tessera_wall_s', 0):.2f} s, pov {r['peer_wall_s']:.2f} s"
            if r.get("sky_agreement") is not None:
                note += f"; sky pixels agree {100 * r['sky_agreement']:.2f}%"
            if r.get("per_ray_ratio") is not None:
                note += (f"; per ray {r['per_ray_ratio']:.2f} (pov {r['peer_rays']} rays)")
        if r["comparison"] == "embree":
            note = (f"vs 16-ray packets: primary {r['ratio16_primary']:.2f} "
                    f"({r['tessera_primary_s']:.4f} / {r['peer16_primary_s']:.4f} s), shadow "
                    f"{r['ratio16_shadow']:.2f} ({r['tessera_shadow_s']:.4f} / "
                    f"{r['peer16_shadow_s']:.4f} s), both {r['ratio16']:.2f}; build on "
                    f"{r['threads']} threads {r['build_threads_s']:.4f} s vs embree default "
                    f"{r['peer_default_build_threads_s']:.4f} s: {r['build_default_ratio']:.2f} "
                    f"(all threads: vs HQ {r['build_ratio']:.2f}, vs default "
                    f"{r['build_s'] / r['peer_default_build_s']:.2f}); world "
                    f"{r['world_bytes_per_triangle']:.0f} B/tri, embree "
                    f"{r['peer_bytes_per_triangle']:.0f} B/tri; mismatches "
                    f"{r['hit_mismatch']} hits, {r['occlusion_mismatch']} shadows")
        if r["comparison"] == "spd":
            note = (f"counts {r['counts']} vs published {r['published']}: "
                    f"within {100 * r['count_error']:.1f}%")
        if r["comparison"] == "png":
            note = (f"of trace time {r['trace_s']:.3f} s: {100 * r['share']:.1f}% (warm, "
                    f"render_bench: {1000 * r['warm_encode_s']:.1f} ms of "
                    f"{r['warm_trace_s']:.3f} s, {100 * r['warm_share']:.1f}%); "
                    f"{r['png_bytes']} bytes, "
                    f"{'the same' if r['identical'] else 'NOT the same'} on every thread count")
        if r["comparison"] == "memory":
            note = "peak RSS of render_bench: the scene, its World and the image"
        if r["comparison"] == "http":
            note = (f"beyond X-Render-Ms + X-Encode-Ms: p50 {r['beyond_p50_ms']:.3f} ms, p90 "
                    f"{r['beyond_p90_ms']:.3f} ms; HTTP median {r['http_ms']:.3f} ms, library "
                    f"{r['library_ms']:.3f} ms")
        if r["comparison"] == "growth":
            note = r["note"]
        lines.append(
            f"{r['comparison']:<10} {r['scene']:<28} {r['size']:>9} {r['threads']:>3} "
            f"{r['tessera_s']:>10.4f} {r.get('peer_s', float('nan')):>9.4f} "
            f"{r.get('ratio', float('nan')):>6.2f} {r.get('rays', 0):>11} "
            f"{r.get('rays_per_s', 0) / 1e6:>8.2f} {r.get('build_s', float('nan')):>8.3f} "
            f"{r.get('bytes_per_triangle', float('nan')):>6.1f} "
            f"{r.get('peak_rss_mb', float('nan')):>7.0f}  {note}")
    lines.append("issue 22's targets (worst of this run; limit; met):")
    for t in targets(rows):
        met = "-" if t["met"] is None else "met" if t["met"] else "NOT met"
        limit = "" if t["limit"] is None else _target_value(t["limit"], t["unit"])
        lines.append(f"  target {t['target']}  {t['what']:<58} "
                     f"{_target_value(t['worst'], t['unit']):>9}  {limit:>8}  {met}")
    lines += [f"note: {n}" for n in notes]
    table = "\n".join(lines)
    print(table)
    with open(os.path.join(args.out, "table.txt"), "w") as f:
        f.write(table + "\n")
    with open(os.path.join(args.out, "results.json"), "w") as f:
        json.dump({"date": time.strftime("%Y-%m-%d"), "rows": rows, "targets": targets(rows),
                   "notes": notes}, f, indent=1, default=str)
    keys = sorted({k for r in rows for k in r})
    with open(os.path.join(args.out, "results.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    if args.write_docs:
        build_note = ("the profile-guided release build of scripts/build-release.sh"
                      if not args.no_build else f"the build in {os.path.relpath(BUILD, ROOT)}")
        write_docs(DOCS, docs_block(rows, notes, machine_stamp(build_note)))
        print(f"wrote the tables into {os.path.relpath(DOCS, ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
