#!/usr/bin/env bash
# Installs what is missing, builds Release, and runs every test. CI runs exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release -DTESSERA_BUILD_TESTS=ON
cmake --build --preset release
ctest --preset release -j2
