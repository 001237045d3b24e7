#!/usr/bin/env bash
# Rendering with curl against a running tessera-server (./scripts/run.sh starts one).
#   examples/curl.sh [SERVER_URL]            (default http://127.0.0.1:8080)
# Each step is a command to copy; together they render, run a job with progress, and cancel.
# The images are written to the current directory.
set -euo pipefail
SCENES="$(cd "$(dirname "$0")/.." && pwd)/scenes"
SERVER="${1:-http://127.0.0.1:8080}"

# 1. A render at once: the scene is the body, the image is the answer. --data-binary sends the
#    file as it is (-d would strip its newlines). --fail-with-body prints the JSON error and
#    exits 22 when the scene is refused. The timings are in the X-Render-Ms, X-Rays and
#    X-Samples headers.
curl --fail-with-body -sS --data-binary @$SCENES/whitted.json -H 'Content-Type: application/json' \
     -D - -o whitted.png "$SERVER/v1/render" | grep -i '^x-'
echo "saved whitted.png"

# A tile of it (bit-identical to the same pixels of the whole image), as a float PFM.
curl --fail-with-body -sS --data-binary @$SCENES/whitted.json \
     -o tile.pfm "$SERVER/v1/render?format=pfm&region=0,0,64,64"
echo "saved tile.pfm"

# 2. A job: 202 with its id and links; then its status (progress) until it ends; then the image.
job=$(curl --fail-with-body -sS --data-binary @$SCENES/soft-shadows.json "$SERVER/v1/jobs")
id=$(printf '%s' "$job" | python3 -c 'import json, sys; print(json.load(sys.stdin)["id"])')
echo "job $id"
while true; do
    status=$(curl -sS "$SERVER/v1/jobs/$id")
    state=$(printf '%s' "$status" | python3 -c 'import json, sys; s = json.load(sys.stdin); print(s["state"], "%.0f%%" % (100 * s["progress"]))')
    echo "  $state"
    case "$state" in queued*|running*) sleep 0.5 ;; *) break ;; esac
done
curl --fail-with-body -sS -o soft-shadows.png "$SERVER/v1/jobs/$id/image"
echo "saved soft-shadows.png"

# The same progress as server-sent events, one per finished tile (-N: print them as they
# come); the stream ends after its `done` event.
job=$(curl -sS --data-binary @$SCENES/glass.json "$SERVER/v1/jobs")
id=$(printf '%s' "$job" | python3 -c 'import json, sys; print(json.load(sys.stdin)["id"])')
curl -sS -N "$SERVER/v1/jobs/$id/events" | grep '^event:' | sort | uniq -c

# 3. Cancel a job.
job=$(curl -sS --data-binary @$SCENES/soft-shadows.json "$SERVER/v1/jobs")
id=$(printf '%s' "$job" | python3 -c 'import json, sys; print(json.load(sys.stdin)["id"])')
curl -sS -X DELETE "$SERVER/v1/jobs/$id"; echo

# 4. An invalid scene: 422 with the JSON Pointer of the value at fault.
curl -sS --data-binary '{"objects": [{"type": "sphere", "center": [0, 0, 0], "radius": -1}]}' \
     "$SERVER/v1/render"
