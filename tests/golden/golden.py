#!/usr/bin/env python3
"""The golden images: every example scene and both SPD scenes against a stored reference.

    golden.py check  --tessera BIN [--golden DIR] [--out DIR]   (the ctest golden_images)
    golden.py update --tessera BIN [--golden DIR]               (scripts/update-golden.sh)

Each reference is the 8-bit PNG the CLI writes (images/NAME.png, for a person to look at and
for the pixel diff) and, in manifest.json, the SHA-256 of that PNG and of the float PFM, so a
change below 8-bit resolution is caught too. Tessera promises the same bytes on every build
(Release, PGO, ASan, TSan: all -ffp-contract=off) and thread count, so the tolerance is zero.
"""

import argparse
import hashlib
import json
import os
import struct
import subprocess
import sys
import tempfile
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
THREADS = "2"
# Other thread counts and tile sizes must give the very same bytes (cheap scenes only).
VARIANTS = {
    "whitted": ["--threads", "1", "--tile", "13"],
    "spd-balls": ["--threads", "3", "--tile", "64"],
}


def scenes(source):
    """(name, scene path relative to source, extra CLI arguments) of every scene to check."""
    found = []
    for f in sorted(os.listdir(os.path.join(source, "scenes"))):
        if f.endswith(".json"):
            found.append((f[: -len(".json")], "scenes/" + f, []))
    for f in sorted(os.listdir(os.path.join(source, "scenes", "spd"))):
        if f.endswith(".nff"):
            found.append(("spd-" + f[: -len(".nff")], "scenes/spd/" + f, ["--spd"]))
    return found


def render(tessera, source, scene, args, out):
    threads = [] if "--threads" in args else ["--threads", THREADS]
    cmd = [tessera, "render", os.path.join(source, scene), "-o", out] + threads + args
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"golden: {' '.join(cmd)} failed ({done.returncode}): {done.stderr.strip()}")
    with open(out, "rb") as f:
        return f.read()


def sha256(data):
    return hashlib.sha256(data).hexdigest()


def decode_png(data):
    """(width, height, rows of RGB bytes) of an 8-bit RGB PNG, as the CLI writes them."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, width, height = 8, [], 0, 0
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos : pos + 4])
        kind, body = data[pos + 4 : pos + 8], data[pos + 8 : pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            if (depth, colour) != (8, 2):
                raise ValueError(f"PNG of bit depth {depth}, colour type {colour}: not 8-bit RGB")
        elif kind == b"IDAT":
            idat.append(body)
        pos += 12 + n
    raw, stride, bpp = zlib.decompress(b"".join(idat)), width * 3, 3
    rows, prev = [], bytearray(stride)
    for y in range(height):
        start = y * (stride + 1)
        kind, row = raw[start], bytearray(raw[start + 1 : start + 1 + stride])
        if kind == 1:
            for i in range(bpp, stride):
                row[i] = (row[i] + row[i - bpp]) & 255
        elif kind == 2:
            row = bytearray((a + b) & 255 for a, b in zip(row, prev))
        elif kind == 3:
            for i in range(stride):
                left = row[i - bpp] if i >= bpp else 0
                row[i] = (row[i] + ((left + prev[i]) >> 1)) & 255
        elif kind == 4:
            for i in range(stride):
                a = row[i - bpp] if i >= bpp else 0
                b, c = prev[i], prev[i - bpp] if i >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                row[i] = (row[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        elif kind != 0:
            raise ValueError(f"PNG row {y}: unknown filter {kind}")
        rows.append(bytes(row))
        prev = row
    return width, height, rows


def pixel_diff(old_png, new_png):
    """A sentence saying how the 8-bit pixels of two PNGs differ ('' when they do not)."""
    ow, oh, old = decode_png(old_png)
    nw, nh, new = decode_png(new_png)
    if (ow, oh) != (nw, nh):
        return f"size {ow}x{oh} -> {nw}x{nh}"
    differing, largest, box = 0, 0, None
    for y, (a, b) in enumerate(zip(old, new)):
        if a == b:
            continue
        for x in range(ow):
            d = max(abs(a[3 * x + c] - b[3 * x + c]) for c in range(3))
            if d:
                differing += 1
                largest = max(largest, d)
                box = (x, y, x, y) if box is None else (min(box[0], x), box[1], max(box[2], x), y)
    if not differing:
        return ""
    return (f"{differing} of {ow * oh} pixels differ, largest difference {largest}/255, "
            f"within x {box[0]}..{box[2]}, y {box[1]}..{box[3]}")


def load_manifest(golden):
    path = os.path.join(golden, "manifest.json")
    if not os.path.exists(path):
        return {}
    with open(path) as f:
        return {entry["name"]: entry for entry in json.load(f)["images"]}


def render_all(tessera, source, work, only=None):
    """name -> (entry for the manifest, PNG bytes, PFM bytes) of every scene, rendered now."""
    out = {}
    for name, scene, args in scenes(source):
        if only and name not in only:
            continue
        png = render(tessera, source, scene, args, os.path.join(work, name + ".png"))
        pfm = render(tessera, source, scene, args, os.path.join(work, name + ".pfm"))
        entry = {"name": name, "scene": scene, "args": args, "png": "images/" + name + ".png",
                 "png_sha256": sha256(png), "pfm_sha256": sha256(pfm)}
        out[name] = (entry, png, pfm)
    return out


def compare(name, old, entry, png, golden):
    """The lines that say how a render differs from its reference (none when it does not)."""
    if old is None:
        return [f"{name}: no reference ({entry['scene']} is new)"]
    problems = []
    ref_path = os.path.join(golden, old["png"])
    ref_png = open(ref_path, "rb").read() if os.path.exists(ref_path) else None
    if ref_png is None:
        problems.append(f"{name}: reference image {old['png']} is missing")
    elif ref_png != png:
        diff = pixel_diff(ref_png, png)
        same = "PNG bytes differ though every pixel is the same (the encoder changed)"
        problems.append(f"{name}: {diff or same}")
        problems.append(f"{name}: PNG hash {sha256(ref_png)} -> {entry['png_sha256']}")
    if ref_png is not None and sha256(ref_png) != old["png_sha256"]:
        problems.append(f"{name}: {old['png']} does not match its manifest hash")
    if old["pfm_sha256"] != entry["pfm_sha256"]:
        below = " (every 8-bit pixel the same: a change below 8-bit resolution)"
        problems.append(f"{name}: float image (PFM) hash {old['pfm_sha256']} -> "
                        f"{entry['pfm_sha256']}{below if ref_png == png else ''}")
    return problems


def check(args):
    manifest = load_manifest(args.golden)
    if not manifest:
        sys.exit(f"golden: no manifest in {args.golden} (scripts/update-golden.sh makes it)")
    work = args.out or tempfile.mkdtemp(prefix="golden-")
    os.makedirs(work, exist_ok=True)
    rendered = render_all(args.tessera, args.source, work, args.only)
    failures = []
    for name, (entry, png, _) in rendered.items():
        problems = compare(name, manifest.get(name), entry, png, args.golden)
        for ext in ["png", "pfm"] if name in VARIANTS else []:
            variant = VARIANTS[name]
            again = render(args.tessera, args.source, entry["scene"], entry["args"] + variant,
                           os.path.join(work, f"{name}.variant.{ext}"))
            if sha256(again) != entry[ext + "_sha256"]:
                problems.append(f"{name}: with {' '.join(variant)} the {ext.upper()} differs from "
                                f"--threads {THREADS}'s (hash {sha256(again)} against "
                                f"{entry[ext + '_sha256']})")
        print(f"{name}: " + ("DIFFERS" if problems else "same bytes (PNG and PFM)"))
        failures += problems
    for name in [] if args.only else sorted(set(manifest) - set(rendered)):
        failures.append(f"{name}: a reference for a scene that is gone ({manifest[name]['scene']})")
    if failures:
        print("\ngolden: renders differ from the references (tolerance 0):", file=sys.stderr)
        for line in failures:
            print("  " + line, file=sys.stderr)
        print(f"the new renders are in {work}; if the change is meant, "
              "scripts/update-golden.sh regenerates the references", file=sys.stderr)
        return 1
    print(f"golden: {len(rendered)} scenes render their references' bytes")
    return 0


def update(args):
    manifest = load_manifest(args.golden)
    with tempfile.TemporaryDirectory(prefix="golden-") as work:
        rendered = render_all(args.tessera, args.source, work)
        changed = []
        for name, (entry, png, _) in rendered.items():
            problems = compare(name, manifest.get(name), entry, png, args.golden)
            if problems or manifest.get(name) != entry:
                changed.append(name)
                for line in problems or [f"{name}: its manifest entry changed"]:
                    print(line)
        gone = sorted(set(manifest) - set(rendered))
        for name in gone:
            print(f"{name}: removed ({manifest[name]['scene']} is gone)")
        if not changed and not gone:
            print(f"golden: all {len(rendered)} references are current; nothing written")
            return 0
        os.makedirs(os.path.join(args.golden, "images"), exist_ok=True)
        for name in changed:
            with open(os.path.join(args.golden, rendered[name][0]["png"]), "wb") as f:
                f.write(rendered[name][1])
        for name in gone:
            path = os.path.join(args.golden, manifest[name]["png"])
            if os.path.exists(path):
                os.remove(path)
        with open(os.path.join(args.golden, "manifest.json"), "w") as f:
            json.dump({"images": [rendered[n][0] for n in sorted(rendered)]}, f, indent=2)
            f.write("\n")
        print(f"golden: wrote {len(changed)} reference(s), removed {len(gone)}")
    return 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("command", choices=["check", "update"])
    parser.add_argument("--tessera", required=True, help="the tessera CLI to render with")
    parser.add_argument("--source", default=SOURCE, help="the source tree (its scenes/)")
    parser.add_argument("--golden", default=HERE, help="the references: manifest.json, images/")
    parser.add_argument("--out", help="check: keep the new renders here")
    parser.add_argument("--only", nargs="+", help="check: only these scenes (golden_selftest.py)")
    args = parser.parse_args()
    return check(args) if args.command == "check" else update(args)


if __name__ == "__main__":
    sys.exit(main())
