#!/usr/bin/env bash
# Installs pdwcam's build and test dependencies from Debian 12 packages.
set -euo pipefail
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends \
    build-essential cmake ninja-build ccache pkg-config \
    libeigen3-dev libsuitesparse-dev libcgal-dev libgmp-dev libmpfr-dev \
    nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libbenchmark-dev \
    clang clang-format python3 python3-jsonschema libjs-three chromium >/dev/null
# The browser test drives Chromium with puppeteer-core (npm, pinned by package-lock.json).
# Node.js from Debian unless the machine already has one.
if ! command -v npm >/dev/null 2>&1; then
    $SUDO apt-get install -y -qq --no-install-recommends nodejs npm >/dev/null
fi
npm ci --prefix "$(dirname "$0")/../tests/browser" --no-audit --no-fund --loglevel=error >/dev/null
echo "pdwcam dependencies installed"
