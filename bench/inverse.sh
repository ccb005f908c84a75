#!/usr/bin/env bash
# `pdwcam inverse` speed (issue targets: the exhaustive 3 x 3 grid cell, 3^9 = 19 683
# assignments, screened in < 5 s on one core; a 4 x 4 search to a tolerance in < 60 s on 2
# cores): wall time of whole CLI runs, candidates per second, and how both scale with the cell.
#   bench/inverse.sh [build/release/pdwcam]
set -euo pipefail
bin=${1:-build/release/pdwcam}
src=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
target() { # name columns rows states objectives [search]
    cat > "$tmp/$1.json" <<JSON
{"pdwcam_inverse": 1, "name": "$1", "base": "$src/examples/grid-fused-20x20.json",
 "cell": {"columns": $2, "rows": $3, "states": $4}, "objectives": $5, "search": ${6:-{\}}}
JSON
}
obj='{"E": [{"theta_deg": 0, "min_N_per_mm": 150}, {"theta_deg": 45, "N_per_mm": 1.2, "tolerance": 0.05}]}'
printf "%-34s %8s %10s %12s %10s %8s\n" case jobs classes candidates "screen s" "cand/s"
one() { # name jobs
    local t0 t1
    t0=$(date +%s.%N)
    "$bin" inverse "$tmp/$1.json" -q -j "$2" -o "$tmp/$1.best.json" --json "$tmp/$1.ranked.json" >/dev/null 2>&1 || true
    t1=$(date +%s.%N)
    python3 - "$tmp/$1.ranked.json" "$1" "$2" "$t0" "$t1" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))["search"]
wall = float(sys.argv[5]) - float(sys.argv[4])
print(f"{sys.argv[2]:34s} {sys.argv[3]:>8s} {d['classes']:10d} {d['evaluations']:12d} {d['screen_seconds']:10.2f} "
      f"{d['evaluations'] / d['screen_seconds']:8.0f}   (wall {wall:.2f} s, verify {d['verify_seconds']:.2f} s)")
PY
}
for size in "1 1" "2 1" "2 2" "3 2" "3 3"; do
    set -- $size
    target "grid-${1}x${2}-FHV" "$1" "$2" '["F", "H", "V"]' "$obj"
    one "grid-${1}x${2}-FHV" 1
done
one grid-3x3-FHV 2
target grid-4x4-FHV 4 4 '["F", "H", "V"]' "$obj" '{"method": "evolutionary", "evaluations": 3000}'
one grid-4x4-FHV 2
