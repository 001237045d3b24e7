#!/usr/bin/env bash
# Drives the real `tessera` program as a user would (docs/cli.md). Run by ctest as
#   TESSERA=<binary> SCENES=<dir> bash cli_test.sh
# Each check says what it checks; the first failure stops the test with its reason.
set -euo pipefail

: "${TESSERA:?set TESSERA to the tessera binary}"
: "${SCENES:?set SCENES to the scenes directory}"

T="$(mktemp -d)"
trap 'umount "$T/small" 2>/dev/null || true; rm -rf "$T"' EXIT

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
        "refraction_rays", "triangles_dropped", "normals_replaced", "rays", "rays_per_second", "build_ms",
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

check "a full disk exits 1, says so, and leaves nothing behind"
# A full device (/dev/full's numbers): written in place, as any device or pipe; a temporary
# renamed onto it would replace the node itself (as root).
if [[ "$(id -u)" == 0 ]] && mknod "$T/full" c 1 7 2>/dev/null; then
    run 1 render "$MINIMAL" -o "$T/full"
    stderr_has "cannot write $T/full: No space left on device"
    [[ -c "$T/full" ]] || fail "the device node was replaced"
    rm -f "$T/full"
else
    echo "  (skipped /dev/full: mknod needs root)"
fi
# A real file system that fills up (a 64 KiB tmpfs; mounting needs root), and one mounted
# read-only (which even root cannot write): the temporary is removed, no image is left.
mkdir "$T/small"
if [[ "$(id -u)" == 0 ]] && mount -t tmpfs -o size=64k tmpfs "$T/small" 2>/dev/null; then
    run 1 render "$MINIMAL" --format pfm -o "$T/small/x.pfm"  # 3.6 MB of floats
    stderr_has "cannot write $T/small/x.pfm: No space left on device"
    left="$(ls -A "$T/small")"
    umount "$T/small"
    [[ -z "$left" ]] || fail "files left on the full file system: $left"
    mount -t tmpfs -o ro,size=64k tmpfs "$T/small"
    run 1 render "$MINIMAL" -o "$T/small/x.png"
    umount "$T/small"
    stderr_has "cannot write $T/small/x.png: Read-only file system"
else
    echo "  (skipped the full and read-only file systems: mount needs root)"
fi

check "a pipe as the output gets the image, in place"
mkfifo "$T/pipe"
(cat "$T/pipe" >"$T/from-pipe.png") &
reader=$!
run 0 render "$MINIMAL" -o "$T/pipe"
if [[ ! -p "$T/pipe" ]]; then
    kill "$reader"  # it still waits for a writer that never came
    fail "the pipe was replaced by a file"
fi
wait "$reader"
png_info "$T/from-pipe.png" >/dev/null || fail "no PNG came through the pipe"
rm -f "$T/pipe" "$T/from-pipe.png"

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

check "batch tiles: --tiles N --index I, then stitch, give the one-piece render's bytes"
WHITTED="$SCENES/whitted.json"
run 0 render "$WHITTED" -o "$T/whole.png"
for i in 0 1 2; do run 0 render "$WHITTED" --tiles 3 --index "$i" -o "$T/tile$i.png"; done
[[ -f "$T/tile1.png.json" ]] || fail "no description tile1.png.json beside tile1.png"
run 0 stitch "$WHITTED" -o "$T/stitched.png" "$T/tile2.png" "$T/tile0.png" "$T/tile1.png"
cmp -s "$T/whole.png" "$T/stitched.png" || fail "stitched image differs from the whole render"

check "stitch refuses a missing, a duplicated and a foreign tile"
run 2 stitch "$WHITTED" -o "$T/x.png" "$T/tile0.png" "$T/tile1.png"
stderr_has "tile 2 of 3 is missing"
run 2 stitch "$WHITTED" -o "$T/x.png" "$T/tile0.png" "$T/tile1.png" "$T/tile1.png" "$T/tile2.png"
stderr_has "is given twice"
run 2 stitch "$SCENES/glass.json" -o "$T/x.png" "$T/tile0.png" "$T/tile1.png" "$T/tile2.png"
stderr_has "a tile of another scene"
[[ ! -e "$T/x.png" ]] || fail "a refused stitch wrote x.png"

check "bad tile and server flags are refused, exit 2"
run 2 render "$MINIMAL" -o "$T/x.png" --tiles 4
stderr_has "--tiles and --index go together"
run 2 render "$MINIMAL" -o "$T/x.png" --tiles 4 --index 4
stderr_has "--index 4: must be below --tiles 4"
run 2 render "$MINIMAL" -o "$T/x.png" --server localhost:8080
stderr_has "must be an http:// URL"
run 2 render "$MINIMAL" -o "$T/x.png" --parallel 4
stderr_has "--parallel applies to a render over servers"
run 2 render "$MINIMAL" -o "$T/x.png" --server http://127.0.0.1:9 --threads 2
stderr_has "--threads applies to a render here"

check "an unreachable server is a failed render (exit 1), named, with no file left"
run 1 render "$MINIMAL" -o "$T/x.png" --server http://127.0.0.1:9 --retries 0
stderr_has "http://127.0.0.1:9: cannot connect"
[[ ! -e "$T/x.png" ]] || fail "a failed render wrote x.png"

check "--token and TESSERA_TOKEN are sent as a bearer token (the flag wins); a 401 exits 1, token unprinted"
run 2 render "$MINIMAL" -o "$T/x.png" --token abc
stderr_has "--token applies to a render over servers"
run 2 render "$MINIMAL" -o "$T/x.png" --server http://127.0.0.1:9 --token "a b"
stderr_has "--token: only printable ASCII without spaces"
# A server that refuses every token and writes down the Authorization header it got.
python3 - "$T/auth" >"$T/port" <<'PY' &
import http.server, sys
class H(http.server.BaseHTTPRequestHandler):
    def do_POST(self):
        self.rfile.read(int(self.headers.get("Content-Length", 0)))
        open(sys.argv[1], "a").write(self.headers.get("Authorization", "-") + "\n")
        body = b'{"error": {"code": "unauthorized", "message": "a token is needed"}}'
        self.send_response(401)
        self.send_header("WWW-Authenticate", "Bearer")
        self.send_header("Content-Type", "application/json")
        self.send_header("Content-Length", str(len(body)))
        self.end_headers()
        self.wfile.write(body)
    do_GET = do_PUT = do_POST  # the scene's GET comes first
    def log_message(self, *a): pass
s = http.server.HTTPServer(("127.0.0.1", 0), H)
print(s.server_address[1], flush=True)
s.serve_forever()
PY
AUTH_PID=$!
for _ in $(seq 50); do [[ -s "$T/port" ]] && break; sleep 0.1; done
AUTH_URL="http://127.0.0.1:$(cat "$T/port")"
run 1 render "$MINIMAL" -o "$T/x.png" --server "$AUTH_URL" --parallel 1
stderr_has "server $AUTH_URL: 401: the server needs a token (--token, or TESSERA_TOKEN)"
TESSERA_TOKEN=from-env run 1 render "$MINIMAL" -o "$T/x.png" --server "$AUTH_URL" --parallel 1
stderr_has "401: the server refused the token"
TESSERA_TOKEN=from-env run 1 render "$MINIMAL" -o "$T/x.png" --server "$AUTH_URL" --parallel 1 --token from-flag
stderr_has "401: the server refused the token"
! grep -q "from-" "$T/stderr" || fail "the token was printed: $(cat "$T/stderr")"
kill "$AUTH_PID"
[[ "$(cat "$T/auth")" == $'-\nBearer from-env\nBearer from-flag' ]] ||
    fail "the server got these Authorization headers: $(cat "$T/auth")"
[[ ! -e "$T/x.png" ]] || fail "a refused render wrote x.png"

BALLS="$SCENES/spd/balls.nff"
TEAPOT="$SCENES/spd/teapot.nff"
[[ -f "$BALLS" && -f "$TEAPOT" ]] || fail "no SPD scenes in $SCENES/spd"

check "render an NFF file: balls.nff gives its 512x512 image"
run 0 render "$BALLS" -o "$T/balls.png" --threads 2
read -r w h nonzero < <(png_info "$T/balls.png") || fail "balls.png is not a valid PNG"
[[ "$w $h" == "512 512" ]] || fail "balls.png is ${w}x${h}, expected 512x512"
[[ "$nonzero" -gt 0 ]] || fail "balls.png is all black"

check "validate an NFF file"
run 0 validate "$TEAPOT"
grep -qF "$TEAPOT: ok (512x512" "$T/stdout" || fail "validate printed: $(cat "$T/stdout")"
grep -qF "2 lights" "$T/stdout" || fail "validate printed: $(cat "$T/stdout")"

check "NFF is recognised on standard input by its first word"
"$TESSERA" render - -o "$T/balls-stdin.png" --threads 2 <"$BALLS" 2>"$T/stderr" ||
    fail "render of NFF from stdin failed"
cmp -s "$T/balls-stdin.png" "$T/balls.png" || fail "NFF from stdin renders differently"
printf '# a comment first\ns 0 0 0 1\n' | "$TESSERA" validate - >"$T/stdout" 2>"$T/stderr" ||
    fail "validate - refused NFF that starts with a comment"
grep -qF "<stdin>: ok (640x480, 1 objects, 0 lights)" "$T/stdout" ||
    fail "validate - printed: $(cat "$T/stdout")"

check "a file named .nff is NFF whatever it starts with"
echo '{"objects": []}' >"$T/json.nff"
run 2 validate "$T/json.nff"
stderr_has "$T/json.nff:1: {\"objects\":: unknown entity"

check "an NFF syntax error prints FILE:LINE: entity: what, exits 2 and writes nothing"
printf 'b 0 0 0\nv\nfrom 0 0 -5\n' >"$T/truncated.nff"
run 2 render "$T/truncated.nff" -o "$T/x.png"
stderr_has "$T/truncated.nff:2: v: the view lacks at, up, angle, resolution (the file ends)"
[[ ! -e "$T/x.png" ]] || fail "a refused NFF scene wrote x.png"
no_temporaries_in "$T"
printf 's 0 0 0 1\np 3\n0 0 0\n1 x 0\n0 1 0\n' >"$T/syntax.nff"
run 2 validate "$T/syntax.nff"
stderr_has "$T/syntax.nff:4: p: vertex 2 of 3: 'x' is not a number"
run 2 validate - <"$T/syntax.nff"
stderr_has "<stdin>:4: p: vertex 2 of 3"

check "an NFF scene that breaks a rule names its NFF line too"
printf 's 0 0 0 1\n\ns 1 1 1 0\n' >"$T/rule.nff"
run 2 validate "$T/rule.nff"
stderr_has "$T/rule.nff:3: s: radius must be greater than 0"

check "--spd --stats: 513x513 eye rays through the pixel corners, and the SPD ray counts"
run 0 render "$BALLS" -o "$T/spd.png" --spd --stats --threads 2
python3 - "$T/stderr" <<'EOF' || fail "--spd --stats output is wrong: $(cat "$T/stderr")"
import json, sys
stats = json.loads(open(sys.argv[1]).read().splitlines()[-1])
assert (stats["width"], stats["height"]) == (513, 513), stats
assert stats["camera_rays"] == 513 * 513, stats
# The statistics published for balls (scenes/spd/README.md), within 10%.
for key, published in [("camera_hits", 263169), ("reflection_rays", 175095),
                       ("shadow_rays", 954368)]:
    assert abs(stats[key] - published) <= 0.1 * published, (key, stats[key], published)
assert stats["refraction_rays"] == 0, stats
EOF
read -r w h nonzero < <(png_info "$T/spd.png")
[[ "$w $h" == "513 513" ]] || fail "spd.png is ${w}x${h}, expected 513x513"

check "--spd works for JSON scenes, and a region is checked against the larger image"
run 0 render "$MINIMAL" -o "$T/spd-json.png" --spd --stats --region 640,480,1,1
grep -qF '"width":1,"height":1' "$T/stderr" || fail "--spd --region: $(cat "$T/stderr")"
run 2 render "$MINIMAL" -o "$T/x.png" --spd --region 641,0,1,1
stderr_has "--region 641,0,1,1: outside the 641x481 image"
run 2 render "$MINIMAL" -o "$T/x.png" --spd --spd
stderr_has "--spd given twice"
run 2 render "$MINIMAL" -o "$T/x.png" --stats --stats
stderr_has "--stats given twice"
run 2 render "$MINIMAL" -o "$T/x.png" --spd=yes
stderr_has "--spd takes no value"
[[ ! -e "$T/x.png" ]] || fail "a refused command wrote x.png"
run 0 render --help
grep -q -- "--spd" "$T/stdout" || fail "render --help does not list --spd"

# under_pty OUT ERR ARGS...: runs tessera with its stderr on a pseudo-terminal and its stdout
# to OUT; what it wrote on the terminal goes to ERR. Fails unless it exits 0.
under_pty() {
    local out="$1" err="$2"
    shift 2
    python3 - "$out" "$err" "$TESSERA" "$@" <<'EOF' || fail "tessera $* under a pty failed: $(cat "$err")"
import os, pty, subprocess, sys
out, err, cmd = sys.argv[1], sys.argv[2], sys.argv[3:]
master, slave = pty.openpty()
with open(out, "wb") as stdout:
    p = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=stdout, stderr=slave)
os.close(slave)
data = b""
while True:
    try:
        chunk = os.read(master, 65536)
    except OSError:  # EIO: the program closed its end
        break
    if not chunk:
        break
    data += chunk
open(err, "wb").write(data)
sys.exit(p.wait())
EOF
}

check "a render here draws no progress bar when stderr is not a terminal"
WHITTED="$SCENES/whitted.json"
run 0 render "$WHITTED" -o "$T/nobar.png" --threads 2
[[ ! -s "$T/stderr" ]] || fail "stderr is not empty: $(head -c 300 "$T/stderr")"

check "on a terminal, a render here draws the bar (tiles, rays/s, time left) on stderr, same image"
under_pty "$T/pty-stdout" "$T/pty-stderr" render "$WHITTED" -o "$T/bar.png" --threads 2
grep -qaE '\[=+\] 300/300 tiles, [0-9.]+ Mrays/s, [0-9]+ s left' "$T/pty-stderr" ||
    fail "no final bar on the terminal: $(tr '\r' '\n' <"$T/pty-stderr" | tail -c 300)"
tr '\r' '\n' <"$T/pty-stderr" | grep -qaE '\] ([0-9]|[0-9][0-9]|[12][0-9][0-9])/300 tiles, [0-9.]+ Mrays/s' ||
    fail "no bar while tracing: $(tr '\r' '\n' <"$T/pty-stderr" | tail -c 300)"
[[ ! -s "$T/pty-stdout" ]] || fail "the bar went to stdout"
cmp -s "$T/bar.png" "$T/nobar.png" || fail "the image with the bar differs from the one without"

check "the bar ends its line before --stats, and -o - keeps stdout the image's"
under_pty "$T/pty-stdout" "$T/pty-stderr" render "$WHITTED" -o - --threads 2 --stats
cmp -s "$T/pty-stdout" "$T/nobar.png" || fail "-o - under a pty: stdout is not the image"
tr '\r' '\n' <"$T/pty-stderr" | grep -qE '^\{"ms":' || fail "--stats is not on a line of its own"

check "--quiet: no bar, even on a terminal; given twice is refused"
under_pty "$T/pty-stdout" "$T/pty-stderr" render "$WHITTED" -o "$T/quiet.png" --threads 2 --quiet
[[ ! -s "$T/pty-stderr" ]] || fail "--quiet drew: $(head -c 300 "$T/pty-stderr")"
cmp -s "$T/quiet.png" "$T/nobar.png" || fail "the image with --quiet differs"
run 2 render "$MINIMAL" -o "$T/x.png" --quiet --quiet
stderr_has "--quiet given twice"
run 0 render --help
grep -q -- "--quiet" "$T/stdout" || fail "render --help does not list --quiet"

check "--tile auto and --allow-mixed-builds: taken, shown in --help, refused where they do not apply"
run 0 render "$MINIMAL" -o "$T/auto.png" --tile auto --threads 2
cmp -s "$T/auto.png" "$T/out/minimal.png" || fail "--tile auto here differs from the default render"
run 2 render "$MINIMAL" -o "$T/x.png" --allow-mixed-builds
stderr_has "--allow-mixed-builds applies to a render over servers (--server)"
run 2 render "$MINIMAL" -o "$T/x.png" --server http://127.0.0.1:9 --allow-mixed-builds --allow-mixed-builds
stderr_has "--allow-mixed-builds given twice"
run 2 render "$MINIMAL" -o "$T/x.png" --server http://127.0.0.1:9 --tile big
stderr_has "--tile"
run 0 render --help
grep -q -- "--tile auto|N" "$T/stdout" || fail "render --help does not show --tile auto|N"
grep -q -- "--allow-mixed-builds" "$T/stdout" || fail "render --help does not list --allow-mixed-builds"

check "quick look: render model.obj frames it; tessera scene writes that scene, naming the model by file"
mkdir -p "$T/look/models"
printf 'v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nv 0 1.5 0\nf 1 2 3 4\nf 1 5 2\nf 2 5 3\nf 3 5 4\nf 4 5 1\n' \
    >"$T/look/models/pyramid.obj"
run 0 render "$T/look/models/pyramid.obj" -o "$T/look/direct.png" --quiet
read -r w h nonzero < <(png_info "$T/look/direct.png")
[[ "$w $h" == "800 600" ]] || fail "the quick look is ${w}x${h}, not 800x600"
(cd "$T/look" && "$TESSERA" scene models/pyramid.obj >scene.json 2>"$T/stderr") ||
    fail "tessera scene models/pyramid.obj failed"
python3 - "$T/look/scene.json" <<'EOF' || fail "the framed scene is not as documented: $(cat "$T/look/scene.json")"
import json, sys
s = json.load(open(sys.argv[1]))
assert {"type": "mesh", "file": "models/pyramid.obj"} in s["objects"], s["objects"]
assert s["objects"][0]["type"] == "plane" and s["objects"][0]["point"][1] == 0, s["objects"][0]
assert s["camera"]["look_at"] == [0, 0.75, 0], s["camera"]
assert len(s["lights"]) == 1
EOF
run 0 render "$T/look/scene.json" -o "$T/look/edited.png" --quiet
cmp -s "$T/look/direct.png" "$T/look/edited.png" || fail "the written scene renders otherwise than the quick look"
# The model is in view: the floor alone renders other bytes.
python3 -c 'import json, sys; s = json.load(open(sys.argv[1])); s["objects"] = s["objects"][:1]; print(json.dumps(s))' \
    "$T/look/scene.json" >"$T/look/floor.json"
run 0 render "$T/look/floor.json" -o "$T/look/floor.png" --quiet
! cmp -s "$T/look/direct.png" "$T/look/floor.png" || fail "the quick look shows no model"
run 2 render "$T/look/missing.obj" -o "$T/x.png" --quiet
stderr_has "missing.obj"
if (cd "$T/look" && "$TESSERA" scene "$T/look/models/pyramid.obj" >/dev/null 2>"$T/stderr"); then
    fail "tessera scene took an absolute path, which a scene cannot name"
fi
stderr_has "inside its own folder"

check "a model's warnings go to stderr, once each: render (local), validate, and tessera scene"
mkdir -p "$T/warn/models"
printf 'v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nv 0 1.5 0\nvn 0 1 0\nvn 0 0 0\nf 1//1 2//1 3//1 4//1\nf 1//2 5//2 2//2\nf 2//2 5//2 3//2\nf 3//1 5//1 4//1\n' \
    >"$T/warn/models/bad.obj"
cat >"$T/warn/scene.json" <<'EOF'
{"image": {"width": 32, "height": 24},
 "camera": {"position": [2, 2, 4], "look_at": [0, 0.5, 0]},
 "lights": [{"type": "point", "position": [-3, 5, 3]}],
 "objects": [{"type": "mesh", "file": "models/bad.obj"}]}
EOF
run 0 render "$T/warn/scene.json" -o "$T/warn/local.png" --quiet
stderr_has "tessera: warning: $T/warn/scene.json: /objects/0: models/bad.obj line 7: 1 normal (vn) of zero length"
[[ "$(grep -c '^tessera: warning: ' "$T/stderr")" == 1 ]] || fail "not one warning line: $(cat "$T/stderr")"
grep '^tessera: warning: ' "$T/stderr" | sed "s|^tessera: warning: $T/warn/scene.json: ||" >"$T/warn/local.warnings"
run 0 validate "$T/warn/scene.json"
stderr_has "/objects/0: models/bad.obj line 7: "
run 0 render "$T/warn/models/bad.obj" -o "$T/warn/look.png" --quiet
stderr_has "tessera: warning: $T/warn/models/bad.obj: /objects/1: bad.obj line 7: "
(cd "$T/warn" && "$TESSERA" scene models/bad.obj >framed.json 2>"$T/stderr") ||
    fail "tessera scene models/bad.obj failed"
stderr_has "tessera: warning: models/bad.obj: bad.obj line 7: 1 normal (vn) of zero length"
[[ "$(grep -c '^tessera: warning: ' "$T/stderr")" == 1 ]] || fail "not one warning line: $(cat "$T/stderr")"
grep -q '"models/bad.obj"' "$T/warn/framed.json" || fail "tessera scene wrote no scene: $(cat "$T/warn/framed.json")"

SPIDER=/usr/share/assimp/models/OBJ
if [[ -f "$SPIDER/spider.obj" && -f "$SPIDER/spider.mtl" ]]; then
    check "a mesh by file: assimp's spider.obj with its MTL and JPEG textures, beside the scene"
    mkdir -p "$T/spider/models"
    cp "$SPIDER"/spider.obj "$SPIDER"/spider.mtl "$SPIDER"/*.jpg "$T/spider/models/"
    cat >"$T/spider/scene.json" <<'EOF'
{"image": {"width": 64, "height": 48},
 "camera": {"position": [150, 150, 250], "look_at": [0, 20, 0], "fov": 45},
 "ambient": [0.3, 0.3, 0.3],
 "lights": [{"type": "point", "position": [300, 400, 300]}],
 "objects": [{"type": "mesh", "file": "models/spider.obj"}]}
EOF
    run 0 render "$T/spider/scene.json" -o "$T/spider/textured.png"
    stderr_has "models/spider.mtl: 5 statements not used (Ka x5)"
    # Its textures show: the same model with one plain material renders other bytes.
    sed 's|"models/spider.obj"}|"models/spider.obj", "material": {"color": [0.8, 0.8, 0.8]}}|' \
        "$T/spider/scene.json" >"$T/spider/plain.json"
    run 0 render "$T/spider/plain.json" -o "$T/spider/plain.png"
    ! cmp -s "$T/spider/textured.png" "$T/spider/plain.png" || fail "spider.obj renders without its textures"
    read -r w h nonzero < <(png_info "$T/spider/textured.png")
    [[ "$w $h" == "64 48" && "$nonzero" -gt 0 ]] || fail "the spider render is ${w}x${h}, $nonzero lit"
    # The scene may not name a path outside its folder, nor one that is not there.
    sed 's|"models/spider.obj"|"../spider.obj"|' "$T/spider/scene.json" >"$T/spider/up.json"
    run 2 render "$T/spider/up.json" -o "$T/x.png"
    stderr_has "/objects/0/file"
    sed 's|"models/spider.obj"|"models/gone.obj"|' "$T/spider/scene.json" >"$T/spider/gone.json"
    run 2 render "$T/spider/gone.json" -o "$T/x.png"
    stderr_has "models/gone.obj"

    check "the quick look at every OBJ of assimp's OBJ/ and invalid/ folders, as a user would open them"
    # Each renders (exit 0) or is refused (exit 2) naming its line, or saying it has no
    # triangles to frame (point clouds, lines, the empty file); nothing crashes.
    for obj in "$SPIDER"/*.obj "$SPIDER"/../invalid/*.obj; do
        status=0
        (cd "$(dirname "$obj")" && "$TESSERA" render "$(basename "$obj")" -o "$T/look.png" \
            --region 380,280,40,40 --quiet >"$T/stdout" 2>"$T/stderr") || status=$?
        case "$status" in
            0) [[ -s "$T/look.png" ]] || fail "$obj: exit 0 without an image" ;;
            2) grep -Eq "line [0-9]+|no triangles to look at" "$T/stderr" ||
                fail "$obj: refused without naming its line" ;;
            *) fail "$obj: exit $status" ;;
        esac
        rm -f "$T/look.png"
    done
else
    echo "skip: $SPIDER/spider.obj is not installed (Debian package assimp-testmodels)"
fi

if [[ -n "${TESSERA_SERVER:-}" ]]; then
    check "over a real server: the scene uploaded once, tiles by id, the local bytes; its size bounds --region"
    "$TESSERA_SERVER" --port 0 --threads 1 >"$T/server.out" 2>"$T/server.err" &
    SERVER_PID=$!
    for _ in $(seq 100); do grep -q "listening on" "$T/server.out" && break; sleep 0.1; done
    SERVER_URL="$(grep -o 'http://[0-9.:]*[0-9]' "$T/server.out" | head -1)"
    [[ -n "$SERVER_URL" ]] || fail "tessera-server did not start: $(cat "$T/server.err")"
    check "over a real server: a scene naming a file sends it with the scene (multipart); the local bytes"
    run 0 render "$T/look/scene.json" -o "$T/look/remote.png" --server "$SERVER_URL" --quiet
    cmp -s "$T/look/edited.png" "$T/look/remote.png" || fail "the scene with its file over a server differs"
    run 0 render "$T/look/models/pyramid.obj" -o "$T/look/remote-direct.png" --server "$SERVER_URL" --quiet
    cmp -s "$T/look/direct.png" "$T/look/remote-direct.png" || fail "the quick look over a server differs"
    check "over a real server: the server's warnings print once on stderr, as the local render's"
    for round in first again; do
        run 0 render "$T/warn/scene.json" -o "$T/warn/remote.png" --server "$SERVER_URL" --quiet
        cmp -s "$T/warn/local.png" "$T/warn/remote.png" || fail "the warned scene over a server differs"
        grep '^tessera: warning: ' "$T/stderr" | sed "s|^tessera: warning: $T/warn/scene.json: ||" \
            >"$T/warn/remote.warnings"
        cmp -s "$T/warn/local.warnings" "$T/warn/remote.warnings" ||
            fail "the $round render's warnings over a server: $(cat "$T/stderr"); locally: $(cat "$T/warn/local.warnings")"
    done
    run 0 render "$WHITTED" -o "$T/local.png" --threads 2
    run 0 render "$WHITTED" -o "$T/remote.png" --server "$SERVER_URL" --stats
    cmp -s "$T/local.png" "$T/remote.png" || fail "the render over a server differs from the local one"
    python3 - "$T/stderr" "$(stat -c %s "$WHITTED")" <<'EOF' || fail "--stats over a server is wrong: $(cat "$T/stderr")"
import json, sys
stats = json.loads(open(sys.argv[1]).read().splitlines()[-1])
size = int(sys.argv[2])
for k in ["upload_s", "build_s", "trace_s", "transfer_s", "stitch_s", "tile", "servers"]:
    assert k in stats, k
(s,) = stats["servers"]
assert s["uploads"] == 1, s
assert size <= s["upload_bytes"] <= size + 500, s
assert s["request_bytes"] <= 400 * (s["tiles"] + 1), s
EOF
    check "the second render over the same server uploads nothing"
    run 0 render "$WHITTED" -o "$T/remote2.png" --server "$SERVER_URL" --stats
    grep -q '"uploads":0' "$T/stderr" || fail "uploaded again: $(cat "$T/stderr")"
    run 2 render "$WHITTED" -o "$T/x.png" --server "$SERVER_URL" --region 600,0,100,10
    stderr_has "--region 600,0,100,10: outside the 640x480 image"
    check "a batch tile over a server: its description from the server's size"
    run 0 render "$WHITTED" --tiles 3 --index 1 -o "$T/btile.png" --server "$SERVER_URL"
    grep -q '"width": *640' "$T/btile.png.json" || fail "the tile's description: $(cat "$T/btile.png.json")"

    check "a replica of another build is refused, named (exit 1); --allow-mixed-builds stitches"
    # Forwards everything to the real server, saying another build.
    python3 - "$SERVER_URL" >"$T/mixport" <<'PY' &
import http.server, sys, urllib.request, urllib.error
class H(http.server.BaseHTTPRequestHandler):
    protocol_version = "HTTP/1.1"
    def forward(self):
        n = int(self.headers.get("Content-Length", 0))
        body = self.rfile.read(n) if n else None
        req = urllib.request.Request(sys.argv[1] + self.path, data=body, method=self.command)
        if self.headers.get("Content-Type"):
            req.add_header("Content-Type", self.headers["Content-Type"])
        try:
            r = urllib.request.urlopen(req)
        except urllib.error.HTTPError as e:
            r = e
        data = r.read()
        self.send_response(r.status)
        for k, v in r.headers.items():
            if k.lower() not in ("content-length", "x-tessera-build", "connection", "date", "server"):
                self.send_header(k, v)
        self.send_header("X-Tessera-Build", "some-other-build")
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        self.wfile.write(data)
    do_GET = do_PUT = do_POST = forward
    def log_message(self, *a): pass
s = http.server.ThreadingHTTPServer(("127.0.0.1", 0), H)
print(s.server_address[1], flush=True)
s.serve_forever()
PY
    MIX_PID=$!
    for _ in $(seq 50); do [[ -s "$T/mixport" ]] && break; sleep 0.1; done
    MIX_URL="http://127.0.0.1:$(cat "$T/mixport")"
    run 1 render "$WHITTED" -o "$T/x.png" --server "$SERVER_URL" --server "$MIX_URL"
    stderr_has "servers of different builds"
    stderr_has "$MIX_URL (version"
    stderr_has "build some-other-build"
    stderr_has "--allow-mixed-builds"
    [[ ! -e "$T/x.png" ]] || fail "a refused render wrote x.png"
    run 0 render "$WHITTED" -o "$T/mixed.png" --server "$SERVER_URL" --server "$MIX_URL" --allow-mixed-builds
    cmp -s "$T/local.png" "$T/mixed.png" || fail "the mixed render differs from the local one"
    kill "$MIX_PID" "$SERVER_PID"
fi

echo "PASS: all cli checks"
