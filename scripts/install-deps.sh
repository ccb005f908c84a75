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
    clang clang-format python3 python3-jsonschema >/dev/null
echo "pdwcam dependencies installed"
