#!/usr/bin/env bash
# Builds the images of docker/Dockerfile with podman and checks the runtime image for real:
# it runs as the unprivileged user, its health check passes, it answers /readyz, and a scene
# rendered by the server in the container is byte for byte the local render of this checkout.
#
#   docker/test-image.sh            (root; a few minutes the first time: prepare-podman.sh,
#                                    then the builder stage builds and tests everything)
#
# Not part of the README's test command: it builds the whole project again inside the image.
set -euo pipefail
cd "$(dirname "$0")/.."

docker/prepare-podman.sh >/dev/null
export CONTAINERS_CONF="$PWD/docker/containers.conf"
podman=(podman --runtime runc)
image=localhost/tessera:test
scene=scenes/whitted.json

step() { echo "test-image: $*"; }
fail() { echo "test-image: FAIL: $*" >&2; exit 1; }

step "building $image (builder stage: build and tests; then the runtime stage)"
"${podman[@]}" build --format docker --network host --pull=never -f docker/Dockerfile -t "$image" . >/tmp/tessera-image-build.log 2>&1 ||
    { tail -40 /tmp/tessera-image-build.log >&2; fail "the build failed (log: /tmp/tessera-image-build.log)"; }
grep -E "tests passed|tests failed" /tmp/tessera-image-build.log | tail -1 | sed 's/^/test-image: builder: /'
step "building the balancer stage"
"${podman[@]}" build --format docker --network host --pull=never -f docker/Dockerfile --target balancer \
    -t localhost/tessera-balancer:test . >>/tmp/tessera-image-build.log 2>&1 || fail "balancer build failed"
size=$("${podman[@]}" image inspect "$image" --format '{{.Size}}')
step "runtime image: $((size / 1000000)) MB"

uid=$("${podman[@]}" run --rm --network host --no-healthcheck --entrypoint id "$image" -u)
[[ $uid == 10001 ]] || fail "the image runs as uid $uid, not 10001"
step "runs as uid $uid ($("${podman[@]}" run --rm --network host --no-healthcheck --entrypoint id "$image" -un))"

port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
# No timer for the health check (podman asks systemd for one): it is run by hand below.
cid=$("${podman[@]}" run -d --rm --network host --health-interval disable -e TESSERA_PORT="$port" "$image")
trap '"${podman[@]}" stop -t 10 "$cid" >/dev/null 2>&1 || true' EXIT
for _ in $(seq 100); do
    curl -fsS "http://127.0.0.1:$port/readyz" >/dev/null 2>&1 && break
    sleep 0.1
done
ready=$(curl -fsS "http://127.0.0.1:$port/readyz") || fail "/readyz did not answer 200"
step "/readyz: $ready"
"${podman[@]}" healthcheck run "$cid" >/dev/null || fail "the image's HEALTHCHECK failed"
step "HEALTHCHECK passes"
page=$(curl -fsS "http://127.0.0.1:$port/") && [[ $page == *"<title>"* ]] || fail "the web page is not served"
examples=$(curl -fsS "http://127.0.0.1:$port/v1/examples" | python3 -c 'import json, sys; print(len(json.load(sys.stdin)))')
[[ $examples -gt 0 ]] || fail "no example scenes in the image"
step "serves the page and $examples example scenes"

tmp=$(mktemp -d)
trap '"${podman[@]}" stop -t 10 "$cid" >/dev/null 2>&1 || true; rm -rf "$tmp"' EXIT
curl -fsS --data-binary "@$scene" "http://127.0.0.1:$port/v1/render" -o "$tmp/container.png"
# The local render: $TESSERA or this checkout's client if it is built, else the image's.
local_client=${TESSERA:-build/release/client/tessera}
if [[ -x $local_client ]]; then
    "$local_client" render "$scene" -o "$tmp/local.png"
else
    "${podman[@]}" run --rm --network host --no-healthcheck -v "$PWD/scenes:/scenes:ro" \
        -v "$tmp:/out" --user 0 --entrypoint tessera "$image" render "/$scene" -o /out/local.png
fi
cmp "$tmp/container.png" "$tmp/local.png" || fail "the container's render differs from the local one"
step "$scene rendered in the container: identical to the local render ($(stat -c %s "$tmp/local.png") bytes)"

"${podman[@]}" stop -t 30 "$cid" >/dev/null
step "stopped (SIGTERM, drained)"
step "ok"
