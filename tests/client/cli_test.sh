#!/usr/bin/env bash
# Drives the real `tessera` program as a user would (docs/cli.md). Run by ctest as
#   TESSERA=<binary> SCENES=<dir> bash cli_test.sh
# Each check says what it checks; the first failure stops the test with its reason.
set -euo pipefail

: "${TESSERA:?set TESSERA to the tessera binary}"
: "${SCENES:?set SCENES to the scenes directory}"

T="$(mktemp -d)"
trap 'rm -rf "$T"' EXIT

fail() {
    echo "FAIL: $*" >&2
    if [[ -s "$T/stderr" ]]; then
        echo "--- stderr of the last command:" >&2
        head -c 2000 "$T/stderr" >&2
    fi
    exit 1
}

check() { echo "check: $*"; }

# run EXPECTED_STATUS ARGS...: runs tessera, stdout to $T/stdout, stderr to $T/stderr.
run() {
    local expected="$1"
    shift
    local status=0
    "$TESSERA" "$@" >"$T/stdout" 2>"$T/stderr" || status=$?
    if [[ "$status" != "$expected" ]]; then
        fail "tessera $* exited $status, expected $expected"
    fi
}

stderr_has() {
    grep -qF -- "$1" "$T/stderr" || fail "stderr does not contain '$1': $(head -c 500 "$T/stderr")"
}

# png_info FILE: prints "WIDTH HEIGHT NONZERO" (NONZERO: pixel bytes that are not 0), after
# checking the signature and decoding the IDAT stream.
png_info() {
    python3 - "$1" <<'EOF'
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
if data[:8] != b"\x89PNG\r\n\x1a\n":
    sys.exit("not a PNG signature")
pos, idat, width, height = 8, b"", None, None
while pos < len(data):
    length, kind = struct.unpack(">I4s", data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + length]
    if kind == b"IHDR":
        width, height, depth, colour = struct.unpack(">IIBB", body[:10])
        if (depth, colour) != (8, 2):
            sys.exit("not 8-bit RGB")
    elif kind == b"IDAT":
        idat += body
    pos += 12 + length
raw = zlib.decompress(idat)
stride = 1 + 3 * width
if len(raw) != stride * height:
    sys.exit("IDAT holds %d bytes, expected %d" % (len(raw), stride * height))
# Every filter maps an all-zero image to all-zero bytes, so no unfiltering is needed to
# count non-zero pixel bytes of a black image (any other image just counts > 0).
nonzero = sum(1 for row in range(height) for b in raw[row * stride + 1:(row + 1) * stride] if b)
print(width, height, nonzero)
EOF
}

no_temporaries_in() {
    if compgen -G "$1/.*.tmp-*" >/dev/null; then fail "temporary files left in $1: $(ls -a "$1")"; fi
}

MINIMAL="$SCENES/minimal.json"
[[ -f "$MINIMAL" ]] || fail "no $MINIMAL"

check "--version prints the version and exits 0"
run 0 --version
grep -qx "tessera 0.1.0" "$T/stdout" || fail "--version printed: $(cat "$T/stdout")"

check "--help, render --help and validate --help exit 0 and print usage"
run 0 --help
grep -q "tessera render SCENE" "$T/stdout" || fail "--help does not show the render usage"
run 0 render --help
grep -q -- "--region" "$T/stdout" || fail "render --help does not list --region"
run 0 validate --help
grep -q "Usage: tessera validate" "$T/stdout" || fail "validate --help shows no usage"

check "render minimal.json: a 640x480 all-black PNG"
mkdir "$T/out"
run 0 render "$MINIMAL" -o "$T/out/minimal.png"
[[ -z "$(cat "$T/stdout")" ]] || fail "render wrote to stdout: $(head -c 200 "$T/stdout")"
read -r w h nonzero < <(png_info "$T/out/minimal.png") || fail "minimal.png is not a valid PNG"
[[ "$w $h" == "640 480" ]] || fail "minimal.png is ${w}x${h}, expected 640x480"
[[ "$nonzero" == 0 ]] || fail "minimal.png has $nonzero non-black bytes"
no_temporaries_in "$T/out"

check "the rendered file gets the usual permissions (0666 less the umask), not mkstemp's 0600"
perms="$(umask 022 && "$TESSERA" render "$MINIMAL" -o "$T/out/perm.png" && stat -c %a "$T/out/perm.png")"
[[ "$perms" == 644 ]] || fail "perm.png has mode $perms, expected 644"

check "--region renders only the rectangle"
run 0 render "$MINIMAL" -o "$T/region.png" --region 10,20,30,40
read -r w h nonzero < <(png_info "$T/region.png")
[[ "$w $h" == "30 40" ]] || fail "region.png is ${w}x${h}, expected 30x40"
run 0 render "$MINIMAL" -o "$T/corner.png" --region=630,470,10,10 --threads 1 --tile 4
read -r w h nonzero < <(png_info "$T/corner.png")
[[ "$w $h" == "10 10" ]] || fail "corner.png is ${w}x${h}, expected 10x10"

check "a region outside the image is refused with exit 2"
run 2 render "$MINIMAL" -o "$T/outside.png" --region 0,0,800,10
stderr_has "--region 0,0,800,10: outside the 640x480 image"
[[ ! -e "$T/outside.png" ]] || fail "outside.png was written"

check ".pfm output: PF header, little-endian scale, 640*480*12 bytes of zeros"
run 0 render "$MINIMAL" -o "$T/minimal.pfm"
python3 - "$T/minimal.pfm" <<'EOF' || fail "minimal.pfm is not the expected PFM"
import sys
data = open(sys.argv[1], "rb").read()
header = b"PF\n640 480\n-1.0\n"
assert data.startswith(header), data[:20]
assert len(data) == len(header) + 640 * 480 * 12, len(data)
assert not any(data[len(header):])
EOF

check "--format overrides the extension both ways"
run 0 render "$MINIMAL" -o "$T/image.pfm" --format png
png_info "$T/image.pfm" >/dev/null || fail "--format png did not write a PNG"
run 0 render "$MINIMAL" -o "$T/image.png" --format=pfm
[[ "$(head -c 2 "$T/image.png")" == "PF" ]] || fail "--format pfm did not write a PFM"

check "-o - writes the same bytes to stdout"
run 0 render "$MINIMAL" -o -
cmp -s "$T/stdout" "$T/out/minimal.png" || fail "stdout differs from the file output"

check "SCENE - reads the scene from stdin"
"$TESSERA" render - -o "$T/stdin.png" <"$MINIMAL" 2>"$T/stderr" || fail "render from stdin failed"
cmp -s "$T/stdin.png" "$T/out/minimal.png" || fail "render from stdin differs"

check "--stats prints one JSON object with every key on stderr"
run 0 render "$MINIMAL" -o "$T/stats.png" --stats --threads 2
python3 - "$T/stderr" <<'EOF' || fail "--stats output is wrong: $(cat "$T/stderr")"
import json, sys
lines = open(sys.argv[1]).read().splitlines()
assert len(lines) == 1, lines
stats = json.loads(lines[0])
keys = ["ms", "samples", "camera_rays", "camera_hits", "shadow_rays", "reflection_rays",
        "refraction_rays", "triangles_dropped", "rays", "rays_per_second", "build_ms",
        "threads", "width", "height"]
missing = [k for k in keys if k not in stats]
assert not missing, missing
assert stats["samples"] == 640 * 480, stats
assert stats["camera_hits"] == 0, stats
assert (stats["width"], stats["height"], stats["threads"]) == (640, 480, 2), stats
EOF

check "validate: a valid scene exits 0"
run 0 validate "$MINIMAL"
grep -q "ok" "$T/stdout" || fail "validate printed: $(cat "$T/stdout")"
for scene in "$SCENES"/*.json; do
    run 0 validate "$scene"
done

check "validate: an invalid scene exits 2 with the value's JSON Pointer"
echo '{"objects": [{"type": "sphere", "center": [0, 0, 0], "radius": -1}]}' >"$T/invalid.json"
run 2 validate "$T/invalid.json"
stderr_has "$T/invalid.json: /objects/0/radius"
run 2 render "$T/invalid.json" -o "$T/invalid.png"
stderr_has "/objects/0/radius"
[[ ! -e "$T/invalid.png" ]] || fail "an invalid scene left invalid.png"
no_temporaries_in "$T"

check "validate: malformed JSON exits 2 with FILE:LINE:COLUMN"
printf '{\n  "objects": [\n    {"type": "sphere",, }\n' >"$T/malformed.json"
run 2 validate "$T/malformed.json"
stderr_has "$T/malformed.json:3:23: "
run 2 validate - <"$T/malformed.json"
stderr_has "<stdin>:3:23: "

check "a missing scene file exits 1"
run 1 render "$T/no-such.json" -o "$T/x.png"
stderr_has "cannot read $T/no-such.json"
run 1 validate "$T/no-such.json"

check "an unwritable output exits 1 before rendering and leaves nothing behind"
run 1 render "$MINIMAL" -o "$T/no-such-dir/x.png"
stderr_has "cannot write $T/no-such-dir/x.png"
run 1 render "$MINIMAL" -o "$T/out"
stderr_has "Is a directory"
if [[ "$(id -u)" != 0 ]]; then  # root writes anywhere
    mkdir "$T/readonly" && chmod 555 "$T/readonly"
    run 1 render "$MINIMAL" -o "$T/readonly/x.png"
    [[ -z "$(ls -A "$T/readonly")" ]] || fail "files left in a read-only directory"
fi
no_temporaries_in "$T"
no_temporaries_in "$T/out"

check "SIGTERM during a render stops it, leaves no output and no temporary"
# Far too slow to finish: it is killed once its temporary file shows that rendering began.
cat >"$T/slow.json" <<'EOF'
{"image": {"width": 4000, "height": 4000}, "render": {"samples": 64},
 "lights": [{"type": "rect", "corner": [-1, 4, -1], "edge_u": [2, 0, 0], "edge_v": [0, 0, 2],
             "samples": 64}],
 "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1}]}
EOF
mkdir "$T/slow"
"$TESSERA" render "$T/slow.json" -o "$T/slow/slow.png" --threads 2 2>"$T/stderr" &
pid=$!
for _ in $(seq 100); do
    compgen -G "$T/slow/.*.tmp-*" >/dev/null && break
    sleep 0.1
done
compgen -G "$T/slow/.*.tmp-*" >/dev/null || fail "no temporary file appeared while rendering"
kill -TERM "$pid"
status=0
wait "$pid" || status=$?
[[ "$status" == 143 ]] || fail "the render killed by SIGTERM exited $status, expected 143"
[[ -z "$(ls -A "$T/slow")" ]] || fail "files left after SIGTERM: $(ls -A "$T/slow")"

check "an existing output is replaced whole"
echo "old" >"$T/replace.png"
run 0 render "$MINIMAL" -o "$T/replace.png"
cmp -s "$T/replace.png" "$T/out/minimal.png" || fail "replace.png was not replaced"

check "bad usage exits 2 and names the flag"
run 2
run 2 frobnicate
run 2 render
stderr_has "no scene given"
run 2 render "$MINIMAL"
stderr_has "no output given"
run 2 render "$MINIMAL" "$MINIMAL" -o "$T/x.png"
stderr_has "more than one scene"
run 2 render "$MINIMAL" -o "$T/x.png" --bogus
stderr_has "unknown option --bogus"
run 2 render "$MINIMAL" -o
stderr_has "-o needs a value"
run 2 render "$MINIMAL" -o "$T/x.png" --threads abc
stderr_has "--threads abc: not an integer"
run 2 render "$MINIMAL" -o "$T/x.png" --tile 0
stderr_has "--tile 0: must be between"
run 2 render "$MINIMAL" -o "$T/x.png" --region 1,2,3
stderr_has "--region 1,2,3: expected x,y,w,h"
run 2 render "$MINIMAL" -o "$T/x.png" --region 0,0,0,5
stderr_has "--region 0,0,0,5"
run 2 render "$MINIMAL" -o "$T/x.png" --format jpg
stderr_has "--format jpg: must be png or pfm"
run 2 render "$MINIMAL" -o "$T/x.png" --stats=yes
stderr_has "--stats takes no value"
run 2 validate
run 2 validate "$MINIMAL" --stats
[[ ! -e "$T/x.png" ]] || fail "a refused command wrote x.png"

check "features of later versions are refused by name, exit 2"
run 2 render "$MINIMAL" -o "$T/x.png" --server http://localhost:8080
stderr_has "--server is not available yet"
run 2 render "$MINIMAL" -o "$T/x.png" --tiles 4 --index 0
stderr_has "--tiles is not available yet"
run 2 render "$MINIMAL" -o "$T/x.png" --spd
stderr_has "--spd is not available yet"
run 2 stitch "$MINIMAL" -o "$T/x.png" a.png
stderr_has "stitch is not available yet"
printf 'b 0 0 0\nv\nfrom 0 0 -5\n' >"$T/scene.nff"
run 2 render "$T/scene.nff" -o "$T/x.png"
stderr_has "NFF scenes are not available yet"
run 2 validate - <"$T/scene.nff"
stderr_has "NFF scenes are not available yet"

echo "PASS: all cli checks"
