#!/usr/bin/env bash
# 64x64 renders of scenes/whitted.json sustained by wrk against a tessera-server: requests
# per second and latency percentiles. Starts its own server unless a URL is given.
#   bench/http_wrk.sh [SERVER_BINARY] [--url URL] [--threads 2] [--connections 8] [--seconds 10]
# Needs wrk (apt-get install wrk); bench/http_bench measures the same with its own client.
set -euo pipefail
cd "$(dirname "$0")/.."

binary=build/release/server/tessera-server
url=""
threads=2
connections=8
seconds=10
while [[ $# -gt 0 ]]; do
    case "$1" in
        --url) url="$2"; shift 2 ;;
        --threads) threads="$2"; shift 2 ;;
        --connections) connections="$2"; shift 2 ;;
        --seconds) seconds="$2"; shift 2 ;;
        *) binary="$1"; shift ;;
    esac
done
command -v wrk >/dev/null || { echo "http_wrk: wrk is not installed (apt-get install wrk)" >&2; exit 1; }

work="$(mktemp -d)"
server_pid=""
cleanup() {
    [[ -n "$server_pid" ]] && kill "$server_pid" 2>/dev/null && wait "$server_pid" 2>/dev/null
    rm -rf "$work"
}
trap cleanup EXIT

python3 - "$work/scene.json" <<'PY'
import json, sys
scene = json.load(open("scenes/whitted.json"))
scene["image"] = {"width": 64, "height": 64}
open(sys.argv[1], "w").write(json.dumps(scene))
PY
# wrk sends the scene as the body of every request.
cat >"$work/post.lua" <<LUA
local f = io.open("$work/scene.json", "rb")
wrk.method = "POST"
wrk.body = f:read("*a")
wrk.headers["Content-Type"] = "application/json"
f:close()
LUA

if [[ -z "$url" ]]; then
    "$binary" --port 0 >"$work/stdout" 2>/dev/null &
    server_pid=$!
    for _ in $(seq 100); do
        grep -q listening "$work/stdout" 2>/dev/null && break
        sleep 0.05
    done
    url="$(sed -n 's/.*listening on \(http:[^ ]*\)\/$/\1/p' "$work/stdout")"
fi
echo "wrk: $threads threads, $connections connections, ${seconds}s, 64x64 whitted against $url"
wrk --latency -t "$threads" -c "$connections" -d "${seconds}s" -s "$work/post.lua" "$url/v1/render"
