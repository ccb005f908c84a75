#!/usr/bin/env bash
# pdwcam-study at its tiny size: exit 0, the report, a well-formed SVG chart per case and the
# CSVs, and a clear error for a bad option. Usage: study_test.sh PDWCAM-STUDY SOURCE-DIR
set -euo pipefail
bin=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
"$bin" --tiny --repeats 1 --source "$src" -o "$tmp/sa" --report "$tmp/sa.md" -q ||
    fail "tiny study exited $?"
[ -s "$tmp/sa.md" ] || fail "no report"
grep -q '^## Where methods fail' "$tmp/sa.md" || fail "report without the failure map"
grep -q '^## Model no more than the scene needs' "$tmp/sa.md" || fail "report without the model table"
n=0
for svg in "$tmp"/sa/*.svg; do
    python3 -c 'import sys, xml.dom.minidom; xml.dom.minidom.parse(sys.argv[1])' "$svg" ||
        fail "$svg is not well-formed XML"
    grep -q "$(basename "$svg")" "$tmp/sa.md" || fail "the report does not link $(basename "$svg")"
    n=$((n + 1))
done
[ "$n" -ge 5 ] || fail "only $n charts"
for f in points failures models; do
    [ "$(wc -l < "$tmp/sa/$f.csv")" -ge 2 ] || fail "$f.csv is empty"
done
# Every point's row has as many fields as the header (no unquoted comma in a setting).
python3 - "$tmp/sa/points.csv" <<'PY' || fail "points.csv is not rectangular"
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
assert all(len(r) == len(rows[0]) for r in rows), [r for r in rows if len(r) != len(rows[0])]
PY
set +e
"$bin" --repeats 0 -o "$tmp/x" > "$tmp/out" 2>&1
rc=$?
set -e
[ "$rc" -ne 0 ] || fail "--repeats 0 accepted"
grep -q "repeats" "$tmp/out" || fail "the error does not name --repeats"
[ ! -e "$tmp/x" ] || fail "a refused run wrote $tmp/x"
echo "study CLI: ok ($n charts)"
