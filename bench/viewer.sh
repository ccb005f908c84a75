#!/usr/bin/env bash
# Our G-code as users see it: compiles designs, opens each in PrusaSlicer's G-code viewer under
# Xvfb (software GL), saves a screenshot of its legend (feature types, times, filament) and
# prints pdwcam lint's per-role times beside it for comparison.
#   bench/viewer.sh [OUT_DIR] [DESIGN...]      (default: build/viewer, three examples)
# Needs: prusa-slicer, xvfb, imagemagick, an en_US.UTF-8 locale (the viewer refuses to start
# without one: apt-get install locales; locale-gen en_US.UTF-8).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=${PDWCAM:-$root/build/release/pdwcam}
out=${1:-$root/build/viewer}
shift || true
designs=("$@")
if [ ${#designs[@]} -eq 0 ]; then
    designs=("$root/examples/grid-sliding-20x20.json" "$root/examples/squares-type4.json"
             "$root/examples/circles-sliding.json")
fi
for tool in prusa-slicer xvfb-run import; do
    command -v "$tool" >/dev/null || { echo "viewer.sh: $tool not installed" >&2; exit 2; }
done
mkdir -p "$out"
shot=$(mktemp)
trap 'rm -f "$shot"' EXIT
cat > "$shot" <<'SH'
#!/usr/bin/env bash
LANG=en_US.UTF-8 LC_ALL=en_US.UTF-8 prusa-slicer --gcodeviewer "$1" >/dev/null 2>&1 &
pid=$!
sleep "${VIEWER_WAIT_S:-25}"
import -window root "$2"
kill "$pid" 2>/dev/null || true
SH
chmod +x "$shot"
for d in "${designs[@]}"; do
    name=$(basename "$d" .json)
    "$bin" "$d" -o "$out/$name.gcode" -q --no-validate
    timeout 120 xvfb-run -a -s "-screen 0 1600x1000x24" "$shot" "$out/$name.gcode" "$out/$name.png"
    echo "== $name: $out/$name.png (viewer legend), pdwcam lint:"
    "$bin" lint "$out/$name.gcode" | grep -E "motion time|: [0-9]+ moves"
done
