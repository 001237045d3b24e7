#!/usr/bin/env bash
# Installs the Debian 12 packages Tessera builds and tests with, only those that are missing.
set -euo pipefail

packages=(
    g++ cmake ninja-build pkg-config python3
    nlohmann-json3-dev libboost-dev libstb-dev zlib1g-dev libgtest-dev
    libcpp-httplib-dev
    povray libembree-dev  # the peers of bench/ (the renderer itself needs neither)
    python3-matplotlib    # the charts of bench/accuracy.py (its CTest runs without them)
    chromium              # the browser of the web page's tests (tests/e2e), driven headless
    nginx-light python3-yaml  # the balancer of tests/distributed, and its files' test
    clang-format          # the format check of the sources (tests/format_check.sh)
    assimp-testmodels     # real-world OBJ files for tests/renderer/scene/assimp_obj_test.cpp
)
# The web page's tests run under Node with npm (playwright-core from the npm registry, no
# browser download): Debian's nodejs and npm, only where no node is installed at all (a newer
# one from elsewhere is kept).
command -v node >/dev/null 2>&1 || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
    exit 0
fi
echo "install-deps: installing ${missing[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
