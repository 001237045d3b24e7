#!/usr/bin/env bash
# Makes this machine able to build and run docker/Dockerfile without a Docker engine or an
# image registry: Debian's podman (with runc), a containers.conf that works inside a
# container-less sandbox, and the debian:12 base image made locally by debootstrap from the
# Debian mirror this machine already uses.
#
#   docker/prepare-podman.sh            # once; then, as it prints:
#   export CONTAINERS_CONF=$PWD/docker/containers.conf
#   podman --runtime runc build --format docker --network host --pull=never -f docker/Dockerfile -t tessera .
#
# Needs root (debootstrap, podman's storage). Idempotent: a base image already there is kept
# (TESSERA_REBUILD_BASE=1 makes it again).
set -euo pipefail
cd "$(dirname "$0")/.."

base=docker.io/library/debian:12
conf="$PWD/docker/containers.conf"

need=()
for p in podman runc debootstrap; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if ((${#need[@]})); then
    echo "prepare-podman: installing ${need[*]}"
    sudo_cmd=(); [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
    "${sudo_cmd[@]}" apt-get update -q
    DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${need[@]}"
fi

export CONTAINERS_CONF="$conf"
if podman image exists "$base" && [[ -z ${TESSERA_REBUILD_BASE:-} ]]; then
    echo "prepare-podman: $base is already there"
else
    # The mirror this machine's apt uses (deb822 sources first, then the one-line format).
    mirror=$(awk '/^URIs:/ {print $2; exit}' /etc/apt/sources.list.d/debian.sources 2>/dev/null || true)
    [[ -n $mirror ]] || mirror=$(awk '$1 == "deb" {print $2; exit}' /etc/apt/sources.list 2>/dev/null || true)
    mirror=${mirror:-http://deb.debian.org/debian}
    root=$(mktemp -d /var/tmp/tessera-debian12.XXXXXX)
    trap 'rm -rf "$root"' EXIT
    echo "prepare-podman: debootstrap bookworm from $mirror (a few minutes)"
    debootstrap --variant=minbase bookworm "$root" "$mirror" >/dev/null
    # What the official image also does: no apt caches, no docs for packages installed later.
    rm -rf "$root"/var/lib/apt/lists/* "$root"/var/cache/apt/*.bin
    tar -C "$root" -c . | podman import - "$base" >/dev/null
    echo "prepare-podman: imported $base"
fi

echo "Ready. Build and run with:"
echo "  export CONTAINERS_CONF=$conf"
echo "  podman --runtime runc build --format docker --network host --pull=never -f docker/Dockerfile -t tessera ."
echo "  podman --runtime runc run --rm --network host -e TESSERA_PORT=8080 tessera"
