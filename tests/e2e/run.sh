#!/usr/bin/env bash
# The browser tests of the web page: installs playwright-core from the lockfile when it is
# missing (npm ci; it downloads no browser), then runs, with Node's test runner, the page's
# JSON and model-files modules on their own (json-text.test.js, model-files.test.js) and the
# page in Debian's chromium against a real tessera-server (page.test.js). ctest runs this as `e2e_browser`, with TESSERA_SERVER (the
# server to start) and TESSERA_E2E_OUT (where the screenshots go).
set -euo pipefail
cd "$(dirname "$0")"
for tool in node npm; do
    command -v "$tool" >/dev/null || { echo "e2e: no $tool (scripts/install-deps.sh installs it)" >&2; exit 1; }
done
chromium="${CHROMIUM:-/usr/bin/chromium}"
[ -x "$chromium" ] || { echo "e2e: no $chromium (scripts/install-deps.sh installs it)" >&2; exit 1; }
if [ ! -d node_modules/playwright-core ]; then
    npm ci --no-audit --no-fund --loglevel=error
fi
exec node --test --test-reporter=spec json-text.test.js model-files.test.js event-stream.test.js auth.test.js \
    page.test.js
