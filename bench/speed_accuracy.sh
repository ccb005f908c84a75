#!/usr/bin/env bash
# The speed-accuracy study: builds the release preset if needed and regenerates
# docs/speed-accuracy.md and docs/speed-accuracy/ (an SVG chart per case, points.csv,
# failures.csv, models.csv). ~10 minutes on 2 cores; run it on a quiet machine (every point is
# timed). Usage: bench/speed_accuracy.sh [pdwcam-study options, e.g. --parts chart --only ID]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build/release
if [ ! -x "$build/study/pdwcam-study" ]; then
    cmake --preset release -S "$root" >/dev/null
fi
cmake --build "$build" --target pdwcam-study >/dev/null
exec "$build/study/pdwcam-study" --source "$root" -o "$root/docs/speed-accuracy" \
    --report "$root/docs/speed-accuracy.md" --simulation-doc "$root/docs/simulation.md" "$@"
