#!/usr/bin/env bash
# Runs the compile benchmarks: whole-process timings of the CLI (what a user waits for) and the
# per-stage Google Benchmark. Usage: bench/run.sh [build-dir]   (default build/release)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/release}
bin=$build/pdwcam
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Median wall time of N whole-process runs, in milliseconds.
median_ms() {
    local n=$1; shift
    local times=()
    for _ in $(seq "$n"); do
        local t0 t1
        t0=$(date +%s%N)
        "$@" >/dev/null
        t1=$(date +%s%N)
        times+=($(( (t1 - t0) / 1000 )))
    done
    printf '%s\n' "${times[@]}" | sort -n | awk '{a[NR]=$1} END {printf "%.1f", a[int((NR+1)/2)]/1000}'
}
echo "whole process, median wall time (ms):"
printf '  %-40s %8s ms\n' "examples/grid-sliding-20x20.json" \
    "$(median_ms 21 "$bin" "$root/examples/grid-sliding-20x20.json" -o "$tmp/a.gcode" -q)"
printf '  %-40s %8s ms\n' "examples/grid-fused-20x20.json" \
    "$(median_ms 21 "$bin" "$root/examples/grid-fused-20x20.json" -o "$tmp/a.gcode" -q)"
for n in 20 50 100 200 300; do
    printf '  %-40s %8s ms\n' "sliding $n x $n ($((n * n)) crossings)" \
        "$(median_ms 3 "$bin" "$root/bench/designs/sliding-$n.json" -o "$tmp/a.gcode" -q)"
done
printf '  %-40s %8s ms\n' "fused 300 x 300 on the MK3S (0.65 mm)" \
    "$(median_ms 3 "$bin" "$root/bench/designs/fused-300-mk3s.json" -o "$tmp/a.gcode" -q)"
echo
echo "lint throughput (whole process; slicer-style plate of parts, and a 300 x 300 weave):"
python3 "$root/bench/gen_gcode.py" "$tmp/plate-20.gcode" 20
python3 "$root/bench/gen_gcode.py" "$tmp/plate-120.gcode" 120
"$bin" "$root/bench/designs/sliding-300.json" -o "$tmp/weave.gcode" -q
for f in plate-20 plate-120 weave; do
    printer=prusa-mk3s
    [ "$f" = weave ] && printer="$root/bench/designs/large-format-printer.json"
    bytes=$(stat -c %s "$tmp/$f.gcode")
    t0=$(date +%s%N)
    /usr/bin/time -f "%M" -o "$tmp/rss" "$bin" lint "$tmp/$f.gcode" --printer "$printer" -q >/dev/null || true
    t1=$(date +%s%N)
    awk -v b="$bytes" -v ns="$((t1 - t0))" -v rss="$(cat "$tmp/rss")" -v n="$f" \
        'BEGIN {printf "  %-10s %7.1f MB  %6.2f s  %6.1f MB/s  max RSS %6.1f MB\n", n, b/1e6, ns/1e9, b/1e6/(ns/1e9), rss/1024}'
done
echo
"$build/bench/bench_compile" --benchmark_min_time=0.2 "${@:2}"
echo
echo "simulator (bench_sim):"
"$build/bench/bench_sim"
