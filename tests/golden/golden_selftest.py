#!/usr/bin/env python3
"""The golden test can fail: against copies of the references with one pixel of a PNG off by
one (its manifest hash made to match) or one digit of a float image's hash changed, it must
fail and say which scene, how many pixels and by how much.

    golden_selftest.py TESSERA
"""

import hashlib
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import golden  # noqa: E402


def chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))


def encode_png(width, height, rows):
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    raw = b"".join(b"\0" + row for row in rows)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw))
            + chunk(b"IEND", b""))


def check(tessera, refs, scene):
    command = [sys.executable, os.path.join(HERE, "golden.py"), "check", "--tessera", tessera,
               "--golden", refs, "--only", scene]
    done = subprocess.run(command, capture_output=True, text=True)
    return done.returncode, done.stdout + done.stderr


def main():
    tessera = sys.argv[1]
    failed = []
    with tempfile.TemporaryDirectory(prefix="golden-selftest-") as work:
        refs = os.path.join(work, "golden")
        shutil.copytree(HERE, refs, ignore=shutil.ignore_patterns("*.py", "__pycache__"))
        code, text = check(tessera, refs, "minimal")
        if code != 0:
            failed.append(f"the untouched references fail:\n{text}")

        # One pixel of minimal.png off by one in its red channel; the manifest agrees with it.
        path = os.path.join(refs, "images", "minimal.png")
        width, height, rows = golden.decode_png(open(path, "rb").read())
        row = bytearray(rows[100])
        row[3 * 200] ^= 1
        rows[100] = bytes(row)
        png = encode_png(width, height, rows)
        open(path, "wb").write(png)
        manifest_path = os.path.join(refs, "manifest.json")
        manifest = json.load(open(manifest_path))
        for entry in manifest["images"]:
            if entry["name"] == "minimal":
                entry["png_sha256"] = hashlib.sha256(png).hexdigest()
            if entry["name"] == "whitted":  # one digit of a float image's hash
                digit = "1" if entry["pfm_sha256"][0] != "1" else "2"
                entry["pfm_sha256"] = digit + entry["pfm_sha256"][1:]
        json.dump(manifest, open(manifest_path, "w"))

        code, text = check(tessera, refs, "minimal")
        expected = ("minimal: 1 of 307200 pixels differ, largest difference 1/255, "
                    "within x 200..200, y 100..100")
        if code != 1 or expected not in text:
            failed.append(f"one pixel off: exit {code}, expected 1 and '{expected}':\n{text}")
        code, text = check(tessera, refs, "whitted")
        if code != 1 or "whitted: float image (PFM) hash" not in text or "below 8-bit" not in text:
            failed.append(f"a float hash off: exit {code}, expected 1 and the hashes:\n{text}")
    for line in failed:
        print("golden_selftest: " + line, file=sys.stderr)
    if not failed:
        print("golden_selftest: the check fails on one pixel off by 1/255 and on a float hash")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
