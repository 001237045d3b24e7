#!/usr/bin/env bash
# Installs what is missing, builds Release, and renders scenes/whitted.json to whitted.png.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake --preset release
cmake --build --preset release --target tessera
build/release/client/tessera render scenes/whitted.json -o whitted.png --stats
echo "Rendered whitted.png"
