#!/usr/bin/env python3
"""Speed against accuracy: one command that measures every method that trades time for error.

    bench/accuracy.py [--size WxH] [--ref-samples N] [--max-spp N] [--point-budget S]
                      [--threads N] [--out DIR] [--json FILE] [--charts DIR] [--no-plot] [--tiny]

For each scene (scenes/soft-shadows.json, scenes/glass.json, scenes/whitted.json) at its own
size (or --size):
1. A converged reference: the scene rendered twice with `--ref-samples` Sobol' samples per pixel
   and two different seeds, its area lights cut to 4 shadow rays a sample (a pixel's shadow
   rays are one Sobol' sequence, so that is 4 x --ref-samples of them, stratified), and, for
   glass, max_depth 40 and min_weight 1e-7, so that the reference has the bounces the sweeps
   leave out. The RMSE between the two renders is the reference's own noise; their mean is
   the reference (its noise about half that).
2. The sweeps, each point timed (best of a few runs, the library's own clock) and measured
   (RMSE, relative MSE, 99th-percentile pixel error) against the reference; a sweep stops
   after its first point that takes longer than --point-budget seconds (the rest would only
   cost more):
   pixel samplers random / stratified / sobol at 1, 2, 4 ... --max-spp samples per pixel;
   area-light samplers at 1 ... 256 shadow rays (4 pixel samples); stratified pixel samples
   with 4 and with 1 shadow rays a sample; adaptive sampling over a range of thresholds (with
   the scene's shadow rays, and with 4 and 1); adaptive area lights (levels 0 to 2, then
   together with adaptive sampling); min_weight and max_depth on glass.
3. POV-Ray 3.7 (if installed) on the scenes it has a version of (bench/peers/povray): no
   anti-aliasing, then its adaptive anti-aliasing at falling thresholds (and, on the soft
   shadows, its adaptive area light), measured against its own converged render (+AM1 +R8),
   since its shading differs from ours in details (Blinn highlights, a left-handed image).

Writes DIR (default build/release/accuracy): <scene>.csv (every point), time-to-rmse.md (the
time each method needs to reach RMSE 0.01 and 0.002, and the adaptive speed-up); into
--charts (default docs/charts) the chart PNGs and each scene's CSV beside them; and the JSON
the web page reads (--json, default docs/charts/speed-accuracy.json). Plots need matplotlib (Debian python3-matplotlib);
--no-plot skips them. --tiny runs everything at a toy size, only to show that it works (CTest
bench_accuracy_runs); it writes nothing outside --out.
"""
import argparse
import array
import csv
import datetime
import json
import math
import os
import platform
import re
import resource
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TARGETS = (0.01, 0.002)  # the RMSE levels of the time-to-accuracy table
GLASS_REF_MIN_WEIGHT = 1e-7
REF_LIGHT_SAMPLES = 4  # shadow rays per camera sample in the references
THRESHOLDS = [0.032, 0.016, 0.008, 0.004, 0.002, 0.001, 0.0005, 0.00025]
DEFAULT_SCENES = "soft-shadows,glass,whitted"


def log(*args):
    print(*args, flush=True)


# --- PFM, linear float images (the standard library only) --------------------------------

def read_pfm(path):
    with open(path, "rb") as f:
        data = f.read()
    # Header: "PF\n<w> <h>\n<scale>\n", then rows bottom to top, little-endian when scale < 0.
    parts = data.split(b"\n", 3)
    w, h = (int(v) for v in parts[1].split())
    scale = float(parts[2])
    pixels = array.array("f")
    pixels.frombytes(parts[3][: 12 * w * h])
    if (scale < 0) != (sys.byteorder == "little"):
        pixels.byteswap()
    return w, h, pixels


def write_pfm(path, w, h, pixels):
    with open(path, "wb") as f:
        f.write(b"PF\n%d %d\n%s\n" % (w, h, b"-1.0" if sys.byteorder == "little" else b"1.0"))
        f.write(array.array("f", pixels).tobytes())


def rmse(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)) / len(a))


# --- Tessera through accuracy_bench -------------------------------------------------------

class Bench:
    def __init__(self, binary, threads, work, repeat):
        self.binary, self.threads, self.work, self.repeat = binary, threads, work, repeat
        self.count = 0

    def render(self, scenes, reference=None, write=None, repeat=None, budget=1.0):
        """Renders each scene dict; returns one CSV row (dict) per scene, in order."""
        paths = []
        for s in scenes:
            self.count += 1
            path = os.path.join(self.work, f"scene{self.count}.json")
            with open(path, "w") as f:
                json.dump(s, f)
            paths.append(path)
        out = os.path.join(self.work, "rows.csv")
        repeat = self.repeat if repeat is None else repeat
        cmd = [self.binary, "render", "--threads", str(self.threads), "--repeat", str(repeat),
               "--budget", str(budget), "--csv", out]
        if reference:
            cmd += ["--reference", reference]
        if write:
            cmd += ["--write", write]
        subprocess.run(cmd + paths, check=True)
        with open(out) as f:
            return list(csv.DictReader(f))

    def compare(self, image, reference, mirror=False):
        cmd = [self.binary, "compare", *(["--mirror"] if mirror else []), image, reference]
        text = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        rows = list(csv.DictReader(text.splitlines()))
        return {k: float(v) for k, v in rows[0].items()}


def variant(base, size, **render):
    """The scene at `size` with the render settings changed (None removes a key); light
    changes come as light_samples / light_adaptive."""
    s = json.loads(json.dumps(base))
    s["image"] = {"width": size[0], "height": size[1]}
    r = s.setdefault("render", {})
    for key in ("light_samples", "light_adaptive"):
        value = render.pop(key, None)
        if value is None:
            continue
        for light in s.get("lights", []):
            if light.get("type") == "rect":
                light["samples" if key == "light_samples" else "adaptive"] = value
    for k, v in render.items():
        if v is None:
            r.pop(k, None)
        else:
            r[k] = v
    return s


def powers(upto):
    n, out = 1, []
    while n <= upto:
        out.append(n)
        n *= 2
    return out


# --- POV-Ray ------------------------------------------------------------------------------

def povray(pov_dir, pov, size, threads, out_png, extra=()):
    """POV-Ray's CPU time over its threads (parsing included, a few ms for these scenes), as
    for Tessera, and its own wall-clock trace time; writes a 16-bit linear PNG."""
    cmd = ["povray", "-D", f"+I{pov}", f"+O{out_png}", f"+W{size[0]}", f"+H{size[1]}",
           f"+WT{threads}", "+FN16", "File_Gamma=1.0", *extra]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.run(cmd, cwd=pov_dir, capture_output=True, text=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    text = p.stdout + p.stderr
    trace = re.search(r"Trace Time:.*\(([\d.]+) seconds\)", text)
    if p.returncode != 0 or not trace:
        raise RuntimeError(f"povray failed on {pov}: {text[-400:]}")
    return cpu / threads, float(trace.group(1))


POV_SETTINGS = [  # (label, options): no AA, then adaptive AA at falling thresholds
    ("-A", ["-A"]),
    ("+AM2 +A0.3 +R2", ["+AM2", "+A0.3", "+R2", "+J"]),
    ("+AM2 +A0.1 +R3", ["+AM2", "+A0.1", "+R3", "+J"]),
    ("+AM2 +A0.03 +R3", ["+AM2", "+A0.03", "+R3", "+J"]),
    ("+AM2 +A0.01 +R4", ["+AM2", "+A0.01", "+R4", "+J"]),
]
POV_REFERENCE = ["+AM1", "+A0.0", "+R8", "+J"]  # 8 x 8 jittered samples in every pixel


# --- The sweeps ---------------------------------------------------------------------------

CURVE_TEXT = {
    "random": ("random pixel samples",
               "Independent random camera samples (the light's samples random too): the error "
               "falls as one over the square root of the time, the slowest of the three."),
    "stratified": ("stratified pixel samples",
                   "Correlated multi-jittered samples, one per cell of a grid, for camera and "
                   "light: at equal time far less error than random."),
    "sobol": ("Sobol' pixel samples",
              "Owen-scrambled Sobol' points for camera and light: fastest on smooth integrands "
              "(the closed-form test), about even with stratified where edges dominate."),
}


def point(row, setting):
    # time_s: CPU time over the threads, what the wall time is on idle cores; on a machine
    # shared with other work the wall time of the same render varied twofold between runs.
    threads = int(row["threads"])
    return {"setting": setting, "time_s": round(float(row["cpu_s"]) / threads, 5),
            "wall_s": float(row["time_s"]), "rmse": float(row["rmse"]),
            "relmse": float(row["relmse"]), "p99": float(row["p99"]),
            "samples": int(row["samples"]), "rays": int(row["rays"])}


def sweep_scene(name, base, args, bench, out_dir, pov_dir):
    size = args.size or (base["image"]["width"], base["image"]["height"])
    ref_overrides = {"sampler": "sobol", "samples": args.ref_samples, "adaptive": None,
                     "light_samples": REF_LIGHT_SAMPLES}
    if name == "glass":
        # Not min_weight 0: the glass box's rays split at every face, and without a cut-off
        # their tree grows as 2^depth. 1e-7 is far below what an 8-bit or float image shows.
        ref_overrides.update(max_depth=40, min_weight=GLASS_REF_MIN_WEIGHT)
    log(f"[{name}] reference: 2 x {args.ref_samples} spp at {size[0]}x{size[1]}")
    refs = []
    for seed in (1001, 2002):
        path = os.path.join(out_dir, f"{name}-ref-seed{seed}.pfm")
        if args.reuse_references and os.path.exists(path):
            refs.append((path, 0.0))
            continue
        row = bench.render([variant(base, size, seed=seed, **ref_overrides)], write=path,
                           repeat=1)[0]
        refs.append((path, float(row["time_s"])))
    w, h, a = read_pfm(refs[0][0])
    _, _, b = read_pfm(refs[1][0])
    seeds_rmse = rmse(a, b)
    reference = os.path.join(out_dir, f"{name}-reference.pfm")
    write_pfm(reference, w, h, [(x + y) / 2 for x, y in zip(a, b)])
    log(f"[{name}] RMSE between the two reference seeds {seeds_rmse:.3g} "
        f"(the mean's own error about {seeds_rmse / 2:.2g}); "
        + (f"{refs[0][1]:.1f} s each" if refs[0][1] else "reused from an earlier run"))

    curves = []

    def curve(method, label, description, settings, scenes):
        pts = []
        for setting, scene in zip(settings, scenes):
            pts.append(point(bench.render([scene], reference=reference)[0], setting))
            if pts[-1]["time_s"] > args.point_budget:
                break  # the sweep's later points only cost more
        curves.append({"method": method, "label": label, "description": description,
                       "points": pts})
        best = min(pts, key=lambda p: p["rmse"])
        log(f"[{name}] {method}: {len(pts)} points, best RMSE {best['rmse']:.3g} "
            f"at {best['time_s']:.2f} s ({best['setting']})")

    spps = powers(args.max_spp)
    base_samples = base.get("render", {}).get("samples", 1)
    for sampler in ("random", "stratified", "sobol"):
        label, text = CURVE_TEXT[sampler]
        curve(sampler, label, text, [f"{n} spp" for n in spps],
              [variant(base, size, sampler=sampler, samples=n, adaptive=None) for n in spps])

    thresholds = THRESHOLDS[: args.thresholds]
    adaptive_base = dict(sampler="sobol", samples=4 if args.max_spp >= 4 else 1)
    most = 4 * args.max_spp  # the adaptive pixels' max_samples
    curve("adaptive", "adaptive (Sobol', threshold t)",
          f"render.adaptive: {adaptive_base['samples']} Sobol' samples per pixel, then more, up "
          f"to {most}, only while the error a pixel's next batch is expected to remove (from "
          "its own spread pooled with its neighbours') is above t.",
          [f"t={t}" for t in thresholds],
          [variant(base, size, adaptive={"threshold": t, "max_samples": most},
                   **adaptive_base) for t in thresholds])

    has_rect = any(l.get("type") == "rect" for l in base.get("lights", []))
    if has_rect:
        lights = powers(args.max_light)
        spp = 4 if args.max_spp >= 4 else 1
        for sampler in ("random", "stratified", "sobol"):
            curve(f"light-{sampler}", f"area-light samples, {sampler}",
                  f"{spp} {sampler} pixel samples, the area light's shadow rays per shading "
                  f"point swept from 1 to {lights[-1]} ({sampler} placement).",
                  [f"{n} shadow rays" for n in lights],
                  [variant(base, size, sampler=sampler, samples=spp, adaptive=None,
                           light_samples=n) for n in lights])
        # The budget split the other way: few shadow rays for each of many pixel samples
        # (a pixel's shadow rays are stratified over all its camera samples together).
        for few in (4, 1):
            rays = f"{few} shadow ray{'s' if few > 1 else ''}"
            curve(f"stratified-{few}-shadow-rays", f"stratified, {rays} a sample",
                  f"Stratified pixel samples at 1 ... {spps[-1]} with the light's samples cut "
                  f"to {few}: the pixel samples average the light's noise along with the "
                  "edges'.",
                  [f"{n} spp" for n in spps],
                  [variant(base, size, sampler="stratified", samples=n, adaptive=None,
                           light_samples=few) for n in spps])
            curve(f"adaptive-{few}-shadow-rays", f"adaptive, {rays} a sample",
                  f"render.adaptive (as above) with the light's samples cut to {few}.",
                  [f"t={t}" for t in thresholds],
                  [variant(base, size, adaptive={"threshold": t, "max_samples": most},
                           light_samples=few, **adaptive_base) for t in thresholds])
        for level in (0, 1, 2):
            side = 2 ** level + 1
            curve(f"adaptive-light-{level}", f"adaptive area light, level {level}",
                  f"The light's adaptive {level}: {side} x {side} probe rays first, its 64 "
                  "samples only where the probes disagree (a penumbra); Sobol' pixel samples "
                  "at 1 ... as many as the fixed curves.",
                  [f"{n} spp" for n in spps],
                  [variant(base, size, sampler="sobol", samples=n, adaptive=None,
                           light_adaptive=level) for n in spps])
        curve("adaptive+light", "adaptive sampling and adaptive area light",
              "render.adaptive (as above) with the light's adaptive 1: both savings together.",
              [f"t={t}" for t in thresholds],
              [variant(base, size, adaptive={"threshold": t, "max_samples": most},
                       light_adaptive=1, **adaptive_base) for t in thresholds])

    if name == "glass":
        spp = min(64, args.max_spp)
        weights = [0.3, 0.1, 0.03, 0.01, 0.001, 0.0001, 1e-5, GLASS_REF_MIN_WEIGHT]
        curve("min_weight", f"min_weight ({spp} Sobol' spp, max_depth 40)",
              "Child rays lighter than min_weight are not traced: a high cut-off saves little "
              "time here and leaves the glass too dark.",
              [f"min_weight={m}" for m in weights],
              [variant(base, size, sampler="sobol", samples=spp, adaptive=None, max_depth=40,
                       min_weight=m) for m in weights])
        depths = [0, 1, 2, 3, 4, 6, 8, 12, 16]
        curve("max_depth", f"max_depth ({spp} Sobol' spp, min_weight {GLASS_REF_MIN_WEIGHT})",
              "The recursion limit: each extra bounce costs little and lowers the error until "
              "the image noise dominates.",
              [f"max_depth={d}" for d in depths],
              [variant(base, size, sampler="sobol", samples=spp, adaptive=None, max_depth=d,
                       min_weight=GLASS_REF_MIN_WEIGHT) for d in depths])

    povray_points = []
    pov = {"soft-shadows": "soft.pov", "whitted": "whitted.pov"}.get(name)
    if pov and pov_dir and shutil.which("povray"):
        ref_png = os.path.join(out_dir, f"{name}-povray-reference.png")
        ref_s, _ = povray(pov_dir, pov, size, args.threads, ref_png, POV_REFERENCE)
        log(f"[{name}] POV-Ray reference {' '.join(POV_REFERENCE)}: {ref_s:.1f} s")
        settings = list(POV_SETTINGS)
        if name == "soft-shadows":
            settings += [(f"{label} adaptive 1", opts + ["Declare=AL_ADAPTIVE=1"])
                         for label, opts in POV_SETTINGS[1:4]]
        for label, opts in settings:
            png = os.path.join(out_dir, f"{name}-povray.png")
            best = min(povray(pov_dir, pov, size, args.threads, png, opts)
                       for _ in range(2 if not args.tiny else 1))
            m = bench.compare(png, ref_png)
            povray_points.append({"setting": label, "time_s": round(best[0], 5),
                                  "wall_s": best[1], "rmse": m["rmse"],
                                  "relmse": m["relmse"], "p99": m["p99"]})
        # How far apart the two renderers' converged images are (model differences: POV-Ray's
        # Blinn highlight, its handedness is undone by the mirror).
        sep = bench.compare(ref_png, reference, mirror=True)
        log(f"[{name}] POV-Ray: {len(povray_points)} points; its reference against ours: "
            f"RMSE {sep['rmse']:.3g} (16-bit PNG, clipped to [0, 1])")
    elif pov:
        log(f"[{name}] POV-Ray is not installed (apt-get install povray): no POV-Ray curve")

    with open(os.path.join(out_dir, f"{name}.csv"), "w", newline="") as f:
        wr = csv.writer(f)
        wr.writerow(["scene", "method", "setting", "time_s", "wall_s", "rmse", "relmse", "p99",
                     "samples", "rays"])
        for c in curves:
            for p in c["points"]:
                wr.writerow([name, c["method"], p["setting"], p["time_s"], p["wall_s"],
                             p["rmse"], p["relmse"], p["p99"], p["samples"], p["rays"]])
        for p in povray_points:
            wr.writerow([name, "povray", p["setting"], p["time_s"], p["wall_s"], p["rmse"],
                         p["relmse"], p["p99"], "", ""])
    return {
        "scene": name,
        "size": f"{size[0]}x{size[1]}",
        "reference": {"samples": args.ref_samples * 2, "sampler": "sobol",
                      "seeds_rmse": float(f"{seeds_rmse:.3g}"),
                      "note": f"mean of two renders of {args.ref_samples} spp with different "
                              f"seeds, {REF_LIGHT_SAMPLES} shadow rays a sample; seeds_rmse is "
                              "the RMSE between them"
                              + (f"; max_depth 40, min_weight {GLASS_REF_MIN_WEIGHT}"
                                 if name == "glass" else "")},
        "curves": curves,
        "povray": povray_points,
    }


# --- Time to reach an RMSE ----------------------------------------------------------------

def time_to(points, target):
    """Render time at which the curve first reaches `target`, interpolated on the log-log
    segment that crosses it; None when no point reaches it."""
    pts = sorted(points, key=lambda p: p["time_s"])
    for i, p in enumerate(pts):
        if p["rmse"] <= target:
            if i == 0:  # already there at the fastest setting: at most its time
                return p["time_s"]
            q = pts[i - 1]
            if q["rmse"] <= target or q["rmse"] == p["rmse"]:
                return p["time_s"]
            f = (math.log(q["rmse"]) - math.log(target)) / (math.log(q["rmse"]) - math.log(p["rmse"]))
            return math.exp(math.log(q["time_s"]) + f * (math.log(p["time_s"]) - math.log(q["time_s"])))
    return None


FIXED = ("random", "stratified", "sobol", "light-random", "light-stratified", "light-sobol",
         "stratified-4-shadow-rays", "stratified-1-shadow-rays", "min_weight", "max_depth")


def speedups(scene):
    """For each target: every curve's time, the best fixed setting's, and the adaptive
    speed-up over it."""
    out = []
    for target in TARGETS:
        times = {c["method"]: time_to(c["points"], target) for c in scene["curves"]}
        if scene["povray"]:
            times["povray"] = time_to(scene["povray"], target)
        fixed = {m: t for m, t in times.items() if m in FIXED and t is not None}
        best = min(fixed.items(), key=lambda kv: kv[1]) if fixed else None
        out.append({"target": target, "times": times, "best_fixed": best})
    return out


def fmt(t):
    return "-" if t is None else (f"{t:.3g} s" if t < 10 else f"{t:.0f} s")


def table(scenes):
    lines = []
    for s in scenes:
        ups = speedups(s)
        methods = [c["method"] for c in s["curves"]] + (["povray"] if s["povray"] else [])
        lines.append(f"### {s['scene']} ({s['size']}, reference noise RMSE "
                     f"{s['reference']['seeds_rmse']})\n")
        lines.append("| method | to RMSE 0.01 | to RMSE 0.002 |")
        lines.append("| --- | --- | --- |")
        for m in methods:
            lines.append(f"| {m} | " + " | ".join(fmt(u["times"].get(m)) for u in ups) + " |")
        for u in ups:
            best = u["best_fixed"]
            for m in ("adaptive", "adaptive+light", "adaptive-4-shadow-rays",
                      "adaptive-1-shadow-rays"):
                t = u["times"].get(m)
                if m not in u["times"]:
                    continue
                if best and t:
                    lines.append(f"\nAt RMSE {u['target']}: {m} {fmt(t)}, best fixed "
                                 f"({best[0]}) {fmt(best[1])}: speed-up {best[1] / t:.2f}x")
                else:
                    lines.append(f"\nAt RMSE {u['target']}: {m} {fmt(t)}, best fixed "
                                 f"{fmt(best[1]) if best else '-'}: not both reached")
        lines.append("")
    return "\n".join(lines) + "\n"


# --- Charts ---------------------------------------------------------------------------------

def plot(scene, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(8, 5.5), dpi=100)
    markers = "os^vD<>phX*"
    for i, c in enumerate(scene["curves"]):
        pts = sorted(c["points"], key=lambda p: p["time_s"])
        # Past the ten colours of the cycle, dashed lines tell the curves apart.
        ax.plot([p["time_s"] for p in pts], [p["rmse"] for p in pts], marker=markers[i % 11],
                markersize=4, linewidth=1.3, linestyle="-" if i < 10 else "--",
                label=c["label"])
    if scene["povray"]:
        ax.scatter([p["time_s"] for p in scene["povray"]], [p["rmse"] for p in scene["povray"]],
                   marker="x", s=50, color="black", zorder=5,
                   label="POV-Ray 3.7 (vs its own reference)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    # The mean of two reference renders is off by about half the RMSE between them: errors
    # near that line are the reference's, not the method's.
    floor = scene["reference"]["seeds_rmse"] / 2
    if floor > 0:
        ax.axhline(floor, color="grey", linestyle=":", linewidth=1)
        ax.text(0.99, floor, "reference noise", va="bottom", ha="right", fontsize=8,
                color="grey", transform=ax.get_yaxis_transform())
    for target in TARGETS:
        ax.axhline(target, color="lightgrey", linewidth=0.8, zorder=0)
    ax.set_xlabel("render time, s (CPU time over 2 threads)")
    ax.set_ylabel("RMSE against the converged reference")
    ax.set_title(f"{scene['scene']} at {scene['size']}: error against time")
    ax.grid(True, which="both", alpha=0.25)
    ax.legend(fontsize=7, loc="lower left")
    fig.subplots_adjust(left=0.1, right=0.97, top=0.93, bottom=0.1)
    fig.savefig(path)
    plt.close(fig)


# --- The web page's format -----------------------------------------------------------------

FIXTURE = os.path.join(ROOT, "tests", "e2e", "fixtures", "speed-accuracy.json")


def shape_errors(ours, fixture, where=""):
    """Keys of the page's fixture (the format server/web/chart.js reads) missing from ours,
    and values of another JSON type; lists are compared element by element against the
    fixture's first element."""
    errors = []
    if isinstance(fixture, dict):
        if not isinstance(ours, dict):
            return [f"{where or '/'}: not an object"]
        for k, v in fixture.items():
            if k not in ours:
                errors.append(f"{where}/{k}: missing")
            else:
                errors += shape_errors(ours[k], v, f"{where}/{k}")
    elif isinstance(fixture, list):
        if not isinstance(ours, list):
            return [f"{where}: not an array"]
        if fixture:
            for i, item in enumerate(ours):
                errors += shape_errors(item, fixture[0], f"{where}/{i}")
    elif isinstance(fixture, (int, float)) and not isinstance(fixture, bool):
        if not isinstance(ours, (int, float)) or isinstance(ours, bool):
            errors.append(f"{where}: not a number")
    elif isinstance(fixture, str) and not isinstance(ours, str):
        errors.append(f"{where}: not a string")
    return errors


# --- Main -----------------------------------------------------------------------------------

def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", default=None, help="WxH; default: each scene's own size")
    ap.add_argument("--ref-samples", type=int, default=1024)
    ap.add_argument("--max-spp", type=int, default=256)
    ap.add_argument("--max-light", type=int, default=256)
    ap.add_argument("--point-budget", type=float, default=30,
                    help="a sweep stops after a point that takes longer (seconds)")
    ap.add_argument("--thresholds", type=int, default=len(THRESHOLDS),
                    help="how many adaptive thresholds")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--scenes", default=DEFAULT_SCENES)
    ap.add_argument("--build-dir", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--out", default=None)
    ap.add_argument("--json", default=os.path.join(ROOT, "docs", "charts", "speed-accuracy.json"))
    ap.add_argument("--charts", default=os.path.join(ROOT, "docs", "charts"))
    ap.add_argument("--no-plot", action="store_true")
    ap.add_argument("--reuse-references", action="store_true",
                    help="keep reference renders already in --out (same size and samples)")
    ap.add_argument("--merge", action="store_true",
                    help="keep the scenes of the existing --json that this run does not redo")
    ap.add_argument("--tiny", action="store_true")
    ap.add_argument("--plot-only", action="store_true",
                    help="draw the charts and the table again from the existing --json")
    args = ap.parse_args()
    if args.tiny:
        args.size, args.ref_samples, args.max_spp, args.max_light, args.thresholds = (
            "16x12", 16, 4, 4, 2)
    args.size = tuple(int(v) for v in args.size.split("x")) if args.size else None
    out_dir = args.out or os.path.join(args.build_dir, "accuracy")
    os.makedirs(out_dir, exist_ok=True)
    if args.tiny:  # nothing outside --out
        args.json = os.path.join(out_dir, "speed-accuracy.json")
        args.charts = out_dir
    if not args.no_plot:
        try:
            import matplotlib  # noqa: F401
        except ImportError:
            sys.exit("accuracy.py: matplotlib is missing (apt-get install python3-matplotlib, "
                     "see scripts/install-deps.sh), or pass --no-plot")
    if args.plot_only:
        with open(args.json) as f:
            scenes = json.load(f)["scenes"]
        log(table(scenes))
        for s in scenes:
            plot(s, os.path.join(args.charts, f"speed-accuracy-{s['scene']}.png"))
        return
    binary = os.path.join(args.build_dir, "bench", "accuracy_bench")
    if not os.path.exists(binary):
        sys.exit(f"accuracy.py: {binary} not found: build it (cmake --build --preset release)")
    pov_dir = os.path.join(ROOT, "bench", "peers", "povray")
    if not os.path.exists(os.path.join(pov_dir, "soft.pov")):
        pov_dir = None

    scenes = []
    with tempfile.TemporaryDirectory() as work:
        bench = Bench(binary, args.threads, work, 1 if args.tiny else 3)
        for name in args.scenes.split(","):
            with open(os.path.join(ROOT, "scenes", f"{name}.json")) as f:
                base = json.load(f)
            scenes.append(sweep_scene(name, base, args, bench, out_dir, pov_dir))

    if args.merge and os.path.exists(args.json):
        with open(args.json) as f:
            old = json.load(f).get("scenes", [])
        redone = {s["scene"] for s in scenes}
        # The order of the default --scenes, then any other in the order met.
        order = []
        for n in DEFAULT_SCENES.split(",") + [s["scene"] for s in old + scenes]:
            if n not in order and (n in redone or any(o["scene"] == n for o in old)):
                order.append(n)
        by_name = {s["scene"]: s for s in old if s["scene"] not in redone}
        for kept in by_name.values():  # their words follow the current text
            for c in kept["curves"]:
                if c["method"] in CURVE_TEXT:
                    c["label"], c["description"] = CURVE_TEXT[c["method"]]
        by_name.update({s["scene"]: s for s in scenes})
        scenes = [by_name[n] for n in order]
    text = table(scenes)
    with open(os.path.join(out_dir, "time-to-rmse.md"), "w") as f:
        f.write(text)
    log("\n" + text)
    data = {
        "generated": datetime.date.today().isoformat(),
        "machine": f"{platform.machine()} {os.cpu_count()} CPUs, {args.threads} render threads, "
                   "shared; bench/accuracy.py"
                   + (f" --size {args.size[0]}x{args.size[1]}" if args.size else ""),
        "scenes": scenes,
    }
    os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
    with open(FIXTURE) as f:
        problems = shape_errors(data, json.load(f))
    if problems:  # the page would not draw it: say so, and write nothing
        sys.exit("accuracy.py: the chart data does not have the web page's format:\n  "
                 + "\n  ".join(problems[:20]))
    with open(args.json, "w") as f:
        json.dump(data, f, indent=1)
        f.write("\n")
    os.makedirs(args.charts, exist_ok=True)
    if not args.tiny:  # the CSV behind each chart goes beside it
        for s in scenes:
            src = os.path.join(out_dir, f"{s['scene']}.csv")
            if os.path.exists(src):
                shutil.copyfile(src, os.path.join(args.charts, f"speed-accuracy-{s['scene']}.csv"))
    if not args.no_plot:
        for s in scenes:
            path = os.path.join(args.charts, f"speed-accuracy-{s['scene']}.png")
            plot(s, path)
            log("chart:", path)
    log("json:", args.json)


if __name__ == "__main__":
    main()
