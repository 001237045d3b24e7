#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test: the whole suite in Release, again
# under AddressSanitizer and UndefinedBehaviorSanitizer, and the tests of code that runs
# threads under ThreadSanitizer (CMakePresets.json). CI runs exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
# Release is built with the renderer's profile (scripts/build-release.sh), as run.sh builds it.
echo "== release"
scripts/build-release.sh -DTESSERA_BUILD_TESTS=ON
ctest --preset release -j2
for preset in asan tsan; do
    echo "== $preset"
    cmake --preset "$preset" -DTESSERA_BUILD_TESTS=ON
    cmake --build --preset "$preset"
    ctest --preset "$preset" -j2
done
