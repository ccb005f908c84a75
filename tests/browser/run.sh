#!/usr/bin/env bash
# CTest entry of the browser test: `run.sh PDWCAM SOURCE_DIR OUT_DIR`. Needs Node.js, Debian's
# Chromium and puppeteer-core (scripts/install-deps.sh installs all three; the npm packages go
# to tests/browser/node_modules from package-lock.json). Without them the test is skipped
# (exit 77) with the reason, except under CI (CI=true), where a missing piece fails the run.
set -uo pipefail
pdwcam=$1 src=$2 out=$3
here="$src/tests/browser"
missing=""
command -v node >/dev/null 2>&1 || missing="Node.js (node)"
[ -x "${CHROMIUM:-/usr/bin/chromium}" ] || missing="${missing:+$missing, }Chromium (${CHROMIUM:-/usr/bin/chromium})"
[ -d "$here/node_modules/puppeteer-core" ] || missing="${missing:+$missing, }puppeteer-core (npm ci --prefix tests/browser)"
if [ -n "$missing" ]; then
    if [ "${CI:-}" = "true" ]; then
        echo "browser test: missing $missing under CI: scripts/install-deps.sh installs them" >&2
        exit 1
    fi
    echo "browser test skipped: missing $missing (scripts/install-deps.sh installs them)"
    exit 77
fi
exec node "$here/report.test.mjs" "$pdwcam" "$src/examples" "$out"
