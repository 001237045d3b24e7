#!/usr/bin/env bash
# Installs what is missing, builds Release (with the renderer's profile: scripts/build-release.sh),
# and starts tessera-server in the foreground on
# http://127.0.0.1:8080/ (this machine only). Ctrl-C (or SIGTERM) drains it: renders in
# flight finish, then it exits. Flags after the script's name go to the server
# (scripts/run.sh --port 9000); so do TESSERA_* variables (docs/cli.md).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build-release.sh -- tessera-server tessera
echo "Starting tessera-server (default http://127.0.0.1:8080/; its first line says where)."
echo "Try: curl --data-binary @scenes/whitted.json -o whitted.png http://127.0.0.1:8080/v1/render"
exec build/release/server/tessera-server "$@"
