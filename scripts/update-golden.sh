#!/usr/bin/env bash
# Regenerates the golden images (tests/golden/) with the tessera CLI of a build folder:
#
#   scripts/update-golden.sh [BUILD_DIR]     (default build/release)
#
# Prints each image that changed (pixels differing, largest difference, hashes old and new)
# and writes nothing when none did. Use a plain Release or PGO build: every build must give the
# same bytes, which the ctest golden_images checks.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build/release}"
tessera="$build/client/tessera"
if [ ! -x "$tessera" ]; then
    echo "update-golden: no $tessera (build the tessera target first)" >&2
    exit 1
fi
exec python3 tests/golden/golden.py update --tessera "$tessera"
