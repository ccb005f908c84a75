#!/usr/bin/env bash
# Command-line behaviour: help, presets, exit codes, messages, and output-file safety.
set -uo pipefail
bin=$1 src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0 passes=0
check() { # description, command status expectation
    local what=$1; shift
    if "$@"; then passes=$((passes + 1)); else echo "FAIL: $what"; fails=$((fails + 1)); fi
}
# run CMD...: captures stdout+stderr in $out and the exit code in $rc
run() { out=$("$@" 2>&1); rc=$?; }

run "$bin" --help;            check "--help exits 0" test "$rc" -eq 0
check "--help mentions show" grep -q "show" <<<"$out"
run "$bin" --version;         check "--version" grep -q "pdwcam 0" <<<"$out"
run "$bin" presets;           check "presets lists the MK3S" grep -q "prusa-mk3s" <<<"$out"
check "presets lists PLA" grep -q "pla" <<<"$out"
run "$bin" presets --show pla; check "presets --show prints JSON" grep -q "\"nozzle_temp_c\": 180" <<<"$out"
run "$bin" presets --show nope; check "presets --show unknown: exit 2" test "$rc" -eq 2
run "$bin";                   check "no design: exit 2" test "$rc" -eq 2
check "no design: the error starts pdwcam:" grep -q "^pdwcam: error: no design file given" <<<"$out"
run "$bin" simualte x.json;   check "mistyped command: exit 2" test "$rc" -eq 2
check "mistyped command: did you mean" grep -q 'unknown command "simualte"; did you mean "simulate"?' <<<"$out"
run "$bin" help;              check "help: exit 0" test "$rc" -eq 0
check "help lists the commands" grep -q "preview" <<<"$out"
run "$bin" help lint;         check "help lint: exit 0" test "$rc" -eq 0
check "help lint: its options and examples" grep -q "Examples:" <<<"$out"
check "help lint: --printer" grep -q -- "--printer" <<<"$out"
run "$bin" help nope;         check "help of an unknown command: exit 2" test "$rc" -eq 2
for c in compile show simulate preview presets lint batch batch-merge schema inverse report; do
    run "$bin" "$c" --version; check "$c --version" grep -q "^pdwcam 0" <<<"$out"
    run "$bin" "$c" --help;    check "$c --help has examples" grep -q "Examples:" <<<"$out"
done
for c in compile show simulate preview report; do
    run "$bin" "$c" --help;    check "$c takes --printer/--material/--process" grep -q -- "--process" <<<"$out"
done
# Every example file a --help names exists.
for f in $(for c in compile show simulate preview presets lint batch batch-merge schema inverse report; do
               "$bin" "$c" --help; done | grep -oE 'examples/[A-Za-z0-9/_.-]+\.json' | sort -u); do
    check "--help names $f, which exists" test -e "$src/$f"
done
run "$bin" schema;            check "schema lists the schemas" grep -q "output lint" <<<"$out"
run "$bin" schema design;     check "schema design: the design schema" grep -q '"\$id": "urn:pdwcam:schema:design:1"' <<<"$out"
cmp -s <("$bin" schema design) "$src/docs/design.schema.json"; check "schema design: the file in docs/" test $? -eq 0
run "$bin" schema output lint; check "schema output lint" grep -q '"const": "lint"' <<<"$out"
run "$bin" schema output nope; check "schema output nope: exit 2" test "$rc" -eq 2
run "$bin" schema output;     check "schema output without a kind: exit 2" test "$rc" -eq 2
run "$bin" show "$src/examples/fig4-cell-one-fused.json" -o "$tmp/c.svg" --json "$tmp/c.json"
check "show --json: exit 0" test "$rc" -eq 0
check "show --json: the crossings table" grep -q '"flip_override"' "$tmp/c.json"
check "show --json: its kind" grep -q '"kind": "crossings"' "$tmp/c.json"
run "$bin" show "$src/examples/fig4-cell-one-fused.json" --toolpath --json "$tmp/c2.json"
check "show --toolpath --json: exit 2" test "$rc" -eq 2
# -o and --json on every command.
for c in compile show simulate preview presets lint batch batch-merge schema; do
    run "$bin" "$c" --help
    check "$c has -o" grep -qE -- "-o,--(output|svg)" <<<"$out"
    [[ $c == schema ]] && continue
    check "$c has --json" grep -q -- "--json" <<<"$out"
done
"$bin" "$src/examples/grid-fused-20x20.json" -o "$tmp/lint-o.gcode" -q --no-validate
run "$bin" lint "$tmp/lint-o.gcode" -o "$tmp/report.txt"
check "lint -o: the report in the file" grep -q "0 errors" "$tmp/report.txt"
check "lint -o: nothing on standard output" test -z "$(grep -v 'checking against' <<<"$out")"
run "$bin" presets --json "$tmp/presets.json"
check "presets --json" grep -q '"kind": "presets"' "$tmp/presets.json"
run "$bin" presets --show pla -o "$tmp/pla.json"
check "presets --show -o" grep -q '"nozzle_temp_c": 180' "$tmp/pla.json"
run "$bin" batch "$src/examples/sweeps/fig4-all-cells.json" -o "$tmp/bxl" --plates-only --printer prusa-xl -q
check "batch --printer: exit 0 ($out)" test "$rc" -eq 0
check "batch --printer: plates for the XL" grep -q "; printer: prusa-xl;" "$tmp/bxl/"*plate*1*.gcode
run "$bin" --printer prusa-mk4 show "$src/examples/actuation.json" -o "$tmp/early.svg"
check "a main-job option before a command: exit 2, not ignored" test "$rc" -eq 2
check "  ... saying where it belongs" grep -q "belongs after the command: pdwcam show" <<<"$out"
run "$bin" lint --bogus;      check "bad option: exit 2" test "$rc" -eq 2
check "bad option: pdwcam lint: error: ... and where to read" grep -q "^pdwcam lint: error: .*--bogus" <<<"$out"
run "$bin" --bogus x.json;    check "unknown flag: exit 2" test "$rc" -eq 2

# Compile with and without the explicit subcommand; default output name.
(cd "$tmp" && "$bin" "$src/examples/grid-fused-20x20.json" -q) ; rc=$?
check "default output name" test "$rc" -eq 0 -a -s "$tmp/grid-fused-20x20.gcode"
run "$bin" compile "$src/examples/grid-fused-20x20.json" -o "$tmp/a.gcode"
check "compile subcommand" test "$rc" -eq 0 -a -s "$tmp/a.gcode"
check "byte-identical reruns" cmp -s "$tmp/a.gcode" "$tmp/grid-fused-20x20.gcode"
# Same input, same bytes, across processes: every example compiled twice in separate processes
# with different heap contents (glibc's MALLOC_PERTURB_), working directories, locales and
# spellings of the path (the golden test compares one process with itself).
mkdir -p "$tmp/det1" "$tmp/det2"
for ex in "$src"/examples/*.json; do
    name=$(basename "$ex" .json)
    (cd "$tmp/det1" && MALLOC_PERTURB_=165 LC_ALL=C "$bin" "$ex" -q --no-validate -o "$name.gcode")
    (cd "$src/examples" && MALLOC_PERTURB_=90 LC_ALL=C.UTF-8 "$bin" "./$name.json" -q --no-validate \
        -o "$tmp/det2/$name.gcode")
    check "byte-identical across processes: $name" cmp -s "$tmp/det1/$name.gcode" "$tmp/det2/$name.gcode"
done
run "$bin" show "$src/examples/squares-type4.json" -o "$tmp/s.svg"
check "show writes svg" grep -q "<svg" "$tmp/s.svg"
run "$bin" show "$src/examples/squares-type4.json" --toolpath -o "$tmp/t.svg"
check "show --toolpath writes svg" grep -q "channels" "$tmp/t.svg"

# Bad input: exit 2, a message naming file and place, no output, existing output untouched.
bad() { # name, json, expected message fragment
    local name=$1 json=$2 frag=$3
    printf '%s' "$json" > "$tmp/$name.json"
    echo "previous contents" > "$tmp/$name.gcode"
    run "$bin" "$tmp/$name.json" -o "$tmp/$name.gcode"
    check "$name: exit 2 (got $rc: $out)" test "$rc" -eq 2
    check "$name: message names the file" grep -q "$name.json" <<<"$out"
    check "$name: message '$frag' (got: $out)" grep -qF -- "$frag" <<<"$out"
    check "$name: existing output untouched" grep -qx "previous contents" "$tmp/$name.gcode"
    check "$name: no temporary files left" test -z "$(ls -A "$tmp" | grep '\.tmp\.' || true)"
}
grid='"patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": 4}]'
bad malformed '{"pdwcam": 1,
  "patterns": [' ':2:'
bad unknown_key '{"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "colums": 3, "pitch_mm": 4}]}' 'did you mean "columns"'
bad wrong_type '{"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": "4"}]}' '/patterns/0/pitch_mm: expected a number, got a string'
bad negative '{"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": -4}]}' 'must be positive'
bad zero_radius '{"pdwcam": 1, "patterns": [{"type": "circles", "rows": 2, "columns": 2, "radius_mm": 0}]}' '/patterns/0/radius_mm: must be positive'
bad nan '{"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": NaN}]}' 'invalid JSON'
bad infinite '{"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": 1e400}]}' 'number overflow'
bad missing '{"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "pitch_mm": 4}]}' 'missing required key "columns"'
bad unknown_preset "{\"pdwcam\": 1, \"printer\": \"ender3\", $grid}" 'unknown printer preset "ender3"'
bad too_big '{"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 80, "pitch_mm": 4}]}' 'does not fit on the bed'
bad too_close '{"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": 2, "connections": {"default": "sliding"}}]}' 'too close along strand'
bad bad_process "{\"pdwcam\": 1, \"process\": {\"strand_feed\": 600}, $grid}" 'did you mean "strand_feed_mm_per_min"'
bad not_object '[1, 2]' 'expected an object'
bad tiny_pitch '{"pdwcam": 1, "patterns": [{"type": "grid", "rows": 2000, "columns": 2000, "pitch_mm": 0.1}]}' '/patterns/0/pitch_mm: pitch 0.1 mm is less than the strand width'
bad tiny_circles '{"pdwcam": 1, "patterns": [{"type": "circles", "rows": 500, "columns": 500, "radius_mm": 0.2}]}' '/patterns/0/radius_mm: radius 0.2 mm is less than the strand width'
bad huge_circle '{"pdwcam": 1, "patterns": [{"type": "circles", "rows": 1, "columns": 1, "radius_mm": 5000000}]}' '/patterns/0/radius_mm: the pattern would span'
bad far_point '{"pdwcam": 1, "patterns": [{"type": "curve", "interpolation": "polyline", "points": [[0, 0], [1e9, 0]]}]}' '/patterns/0/points/1: point'
bad duplicate_key '{"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": 4, "pitch_mm": 5}]}' '/patterns/0/pitch_mm: duplicate key "pitch_mm"'
bad empty '' 'invalid JSON'
printf '\x00\xff\xfe binary junk' > "$tmp/junk.json"
run "$bin" "$tmp/junk.json" -o "$tmp/junk.gcode"; check "binary junk: exit 2" test "$rc" -eq 2
run "$bin" "$tmp/does-not-exist.json" -o "$tmp/x.gcode"
check "missing file: exit 2" test "$rc" -eq 2
check "missing file: message" grep -q "does-not-exist.json" <<<"$out"
run "$bin" "$src/examples/grid-fused-20x20.json" -o "$tmp/no/such/dir/x.gcode"
check "unwritable output: exit 2" test "$rc" -eq 2
run "$bin" "$tmp"; check "directory as design: exit 2" test "$rc" -eq 2

# pdwcam lint: exit 0 clean, 1 with errors or too many warnings, 2 unreadable; --json; --ignore.
"$bin" "$src/examples/grid-sliding-20x20.json" -o "$tmp/ours.gcode" -q
run "$bin" lint "$tmp/ours.gcode" --json "$tmp/ours.json"
check "lint of our output: exit 0 ($out)" test "$rc" -eq 0
check "lint of our output: clean (pla's 180 C is deliberate)" grep -q "0 errors, 0 warnings" <<<"$out"
check "lint --json has stats" grep -q '"print_time_s"' "$tmp/ours.json"
check "lint names the printer it took from the header" grep -q "checking against prusa-mk3s (named in the file's pdwcam header" <<<"$out"
# The same 180 C with a material that does not say it is deliberate: W001.
cat >"$tmp/plain-pla.json" <<'JSON'
{"kind": "material", "name": "plain-pla", "nozzle_temp_c": 180, "bed_temp_c": 60, "density_g_per_cm3": 1.24}
JSON
run "$bin" lint "$tmp/ours.gcode" --material "$tmp/plain-pla.json" --json "$tmp/ours.json"
check "lint, material not deliberate: W001" grep -q "0 errors, 1 warning" <<<"$out"
check "lint --json has the warning" grep -q '"rule": "W001"' "$tmp/ours.json"
run "$bin" lint "$tmp/ours.gcode" --material "$tmp/plain-pla.json" --max-warnings 0
check "lint --max-warnings 0: exit 1" test "$rc" -eq 1
# Today's printers: compile for each, our lint finds nothing, and lint takes the printer
# from the file (pdwcam's header, or the M862.3 check of a file without it).
for p in prusa-mk4 prusa-mk4s prusa-coreone prusa-xl prusa-mini; do
    run "$bin" "$src/examples/grid-sliding-20x20.json" --printer "$p" -o "$tmp/$p.gcode" -q --no-validate
    check "compile --printer $p: exit 0 ($out)" test "$rc" -eq 0
    run "$bin" lint "$tmp/$p.gcode"
    check "lint $p output: clean ($out)" grep -q "0 errors, 0 warnings" <<<"$out"
    check "lint $p output: checked against $p" grep -q "checking against $p " <<<"$out"
done
grep -v -e '^; printer:' -e '^; generated by pdwcam' "$tmp/prusa-coreone.gcode" >"$tmp/noheader.gcode"
run "$bin" lint "$tmp/noheader.gcode"
check "lint without header: printer from M862.3" grep -q 'checking against prusa-coreone (the file.s printer check M862.3 P "COREONE"' <<<"$out"
run "$bin" lint - <"$tmp/noheader.gcode"
check "lint of stdin: printer from M862.3" grep -q 'checking against prusa-coreone' <<<"$out"
# A PrusaSlicer printer profile (.ini) as --printer, for compile and lint alike.
cat >"$tmp/my-printer.ini" <<'INI'
# generated by PrusaSlicer
bed_shape = 0x0,250x0,250x210,0x210
max_print_height = 210
nozzle_diameter = 0.4
printer_model = MK3S
machine_max_acceleration_e = 5000,5000
machine_max_acceleration_extruding = 1250,1250
machine_max_acceleration_retracting = 1250,1250
machine_max_acceleration_travel = 1500,1250
machine_max_acceleration_x = 1000,960
machine_max_acceleration_y = 1000,960
machine_max_acceleration_z = 200,200
machine_max_feedrate_e = 120,120
machine_max_feedrate_x = 200,100
machine_max_feedrate_y = 200,100
machine_max_feedrate_z = 12,12
machine_max_jerk_e = 4.5,4.5
machine_max_jerk_x = 8,8
machine_max_jerk_y = 8,8
machine_max_jerk_z = 0.4,0.4
start_gcode = M862.3 P \"[printer_model]\" ; printer model check\nM862.1 P[nozzle_diameter] ; nozzle diameter check\nG90 ; use absolute coordinates\nM83 ; extruder relative mode\nM104 S[first_layer_temperature] ; set extruder temp\nM140 S[first_layer_bed_temperature] ; set bed temp\nM190 S[first_layer_bed_temperature] ; wait for bed temp\nM109 S[first_layer_temperature] ; wait for extruder temp\nG28 W ; home all without mesh bed level\nG80 ; mesh bed leveling\nG1 Z0.2 F720\nG1 Y-3 F1000 ; go outside print area\nG92 E0\nG1 X60 E9 F1000 ; intro line\nG1 X100 E12.5 F1000 ; intro line\nG92 E0
end_gcode = M104 S0 ; turn off temperature\nM140 S0 ; turn off heatbed\nM107 ; turn off fan\nG1 X0 Y200 F3000 ; home X axis\nM84 ; disable motors
INI
run "$bin" "$src/examples/grid-fused-20x20.json" --printer "$tmp/my-printer.ini" -o "$tmp/ini.gcode" -q --no-validate
check "compile --printer my.ini: exit 0 ($out)" test "$rc" -eq 0
check "compile --printer my.ini: its start G-code, filled" grep -q "^M104 S180 ; set extruder temp" "$tmp/ini.gcode"
run "$bin" lint "$tmp/ini.gcode" --printer "$tmp/my-printer.ini"
check "lint --printer my.ini: clean ($out)" grep -q "0 errors, 0 warnings" <<<"$out"
sed 's/G80 ; mesh bed leveling/G80 ; mesh bed leveling\\nM999/' "$tmp/my-printer.ini" >"$tmp/bad-gcode.ini"
run "$bin" "$src/examples/grid-fused-20x20.json" --printer "$tmp/bad-gcode.ini" -o "$tmp/bad.gcode" --no-validate
check "a printer whose start G-code fails lint: exit 2 (bad input, not internal)" test "$rc" -eq 2
check "  ... naming the preset and its line" grep -q 'printer preset "bad-gcode": its start_gcode line 11 (G-code line [0-9]*) fails pdwcam.s lint: E013 unknown command M999' <<<"$out"
sed 's/^start_gcode = .*/start_gcode = G90\\nM83\\nG28\\nG1 Z0.2 F720/' "$tmp/my-printer.ini" >"$tmp/no-heat.ini"
run "$bin" "$src/examples/grid-fused-20x20.json" --printer "$tmp/no-heat.ini" -o "$tmp/no-heat.gcode" --no-validate
check "a start G-code that does not heat: exit 2 ($out)" test "$rc" -eq 2
check "  ... saying what a start G-code must do" grep -q 'its start G-code leaves the printer unprepared for the toolpath (G-code line [0-9]*: E004 .*must home (G28) and heat the nozzle' <<<"$out"
check "  ... and no output" test ! -e "$tmp/no-heat.gcode"
printf 'start_gcode = G28\\n{if layer_z > 0}G29{endif}\n' >>"$tmp/my-printer.ini"
run "$bin" "$src/examples/grid-fused-20x20.json" --printer "$tmp/my-printer.ini" -o "$tmp/ini2.gcode"
check "compile --printer with a PrusaSlicer macro: exit 2" test "$rc" -eq 2
check "  ... naming the macro and the line" grep -q "my-printer.ini:start_gcode line 2: uses the PrusaSlicer macro {if layer_z > 0}" <<<"$out"
check "  ... and no output" test ! -e "$tmp/ini2.gcode"
run "$bin" lint "$tmp/prusa-coreone.gcode" --printer prusa-mk3s
check "lint --printer wins over the file: E009 printer check mismatch" grep -q "E009" <<<"$out"
run "$bin" lint "$tmp/ours.gcode" --max-warnings 0 --ignore W001
check "lint --ignore W001: exit 0" test "$rc" -eq 0
run "$bin" lint "$tmp/ours.gcode" --ignore near-cold-extrusion --max-warnings 0
check "lint --ignore by name" test "$rc" -eq 0
run "$bin" lint "$tmp/ours.gcode" --ignore W999
check "lint --ignore unknown rule: exit 2" test "$rc" -eq 2
printf 'G1 X10\nM500\n' > "$tmp/bad.gcode"
run "$bin" lint "$tmp/bad.gcode"
check "lint with errors: exit 1" test "$rc" -eq 1
check "lint compiler-style line" grep -q "bad.gcode:2: error E010" <<<"$out"
run "$bin" lint "$tmp/no-such-file.gcode"
check "lint unreadable: exit 2" test "$rc" -eq 2
run "$bin" lint "$tmp/ours.gcode" --printer nope
check "lint unknown printer: exit 2" test "$rc" -eq 2
run "$bin" lint --rules
check "lint --rules lists E016" grep -q "E016" <<<"$out"
head -c 100000 /dev/urandom > "$tmp/random.gcode"
run "$bin" lint "$tmp/random.gcode"
check "lint of random bytes: exit 1, no crash ($rc)" test "$rc" -eq 1
ref="$src/../shared/reference-gcode/SlidingGrid.gcode"
if [ -f "$ref" ]; then
    run "$bin" lint "$ref"
    check "lint of the authors' sliding grid finds the nozzle collisions" grep -q "E016" <<<"$out"
elif [ "${CI:-}" = "true" ]; then
    check "CI: the authors' reference G-code must be beside the checkout ($ref)" false
else
    echo "skip: $ref not found beside the checkout"
fi

# pdwcam inverse: a met target, an infeasible one (exit 1, the nearest written), a malformed one
# (exit 2, the JSON path, nothing written), shards merged to the unsharded result.
inv=$src/examples/inverse/pitch-and-cell.json
run "$bin" inverse "$inv" -o "$tmp/best.json" --gcode "$tmp/best.gcode" --json "$tmp/ranked.json" --csv "$tmp/ranked.csv" --svg "$tmp/polar.svg"
check "inverse: exit 0" test "$rc" -eq 0
check "inverse: the summary says met" grep -q "pitch-and-cell: met by" <<<"$out"
check "inverse: the best design compiles" "$bin" "$tmp/best.json" -o "$tmp/best2.gcode" -q
check "inverse: --gcode is that design's G-code" cmp -s "$tmp/best.gcode" "$tmp/best2.gcode"
check "inverse: ranked CSV" grep -q "^1,7," "$tmp/ranked.csv"
check "inverse: polar SVG" grep -q "</svg>" "$tmp/polar.svg"
sed 's/"N_per_mm": 100/"N_per_mm": 1000/' "$inv" > "$tmp/far.json"
sed -i "s|\"base\": \"../|\"base\": \"$src/examples/|" "$tmp/far.json"
run "$bin" inverse "$tmp/far.json" -o "$tmp/far.best.json"
check "inverse: infeasible target: exit 1" test "$rc" -eq 1
check "inverse: infeasible target: the nearest written" test -s "$tmp/far.best.json"
check "inverse: infeasible target: says so" grep -q "NOT met" <<<"$out"
sed 's/"states": \["F", "V"\]/"states": ["F", "Q"]/' "$tmp/far.json" > "$tmp/bad.json"
run "$bin" inverse "$tmp/bad.json" -o "$tmp/bad.best.json"
check "inverse: bad state: exit 2" test "$rc" -eq 2
check "inverse: bad state: the JSON path" grep -q "/cell/states/1" <<<"$out"
check "inverse: bad state: nothing written" test ! -e "$tmp/bad.best.json"
run "$bin" inverse "$inv" --shard 1/2 -o "$tmp/x.json"
check "inverse --shard without --json: exit 2" test "$rc" -eq 2
for i in 1 2; do "$bin" inverse "$inv" -q --shard $i/2 --json "$tmp/shard$i.json"; done
run "$bin" inverse "$inv" --merge "$tmp/shard1.json" "$tmp/shard2.json" -o "$tmp/merged.json" --json "$tmp/merged-ranked.json"
check "inverse --merge: exit 0" test "$rc" -eq 0
check "inverse --merge: the unsharded best design" cmp -s "$tmp/merged.json" "$tmp/best.json"
strip() { grep -v -E '"(screen_seconds|verify_seconds|candidates_per_second|threads)"' "$1"; }
check "inverse --merge: the unsharded ranking" cmp -s <(strip "$tmp/merged-ranked.json") <(strip "$tmp/ranked.json")
run "$bin" inverse "$inv" --merge "$tmp/shard1.json" -o "$tmp/m2.json"
check "inverse --merge with a shard missing: exit 2" test "$rc" -eq 2

# pdwcam batch / batch-merge
run "$bin" batch "$src/examples/sweeps/fig4-all-cells.json" -o "$tmp/batch" --plates -j 2 -q
check "batch: exit 0 ($out)" test "$rc" -eq 0
check "batch: 16 variant files" test "$(ls "$tmp/batch"/fig4_cell*.gcode | wc -l)" -eq 16
check "batch: a plate" test -s "$tmp/batch/fig4-plate1.gcode"
check "batch: manifest.csv" grep -q "^variant,index,cell,status" "$tmp/batch/manifest.csv"
check "batch: manifest.json" grep -q '"variants"' "$tmp/batch/manifest.json"
check "batch: plate labels objects" grep -q '^M486 S0 A"' "$tmp/batch/fig4-plate1.gcode"
run "$bin" lint "$tmp/batch/fig4-plate1.gcode"
check "batch: the plate lints without errors" test "$rc" -eq 0
for i in 1 2; do "$bin" batch "$src/examples/sweeps/fig4-all-cells.json" -o "$tmp/shard$i" --shard "$i/2" -q >/dev/null; done
run "$bin" batch-merge "$tmp/shard1/manifest.json" "$tmp/shard2/manifest.json" -o "$tmp/merged"
check "batch-merge: exit 0" test "$rc" -eq 0
check "batch-merge: 16 variants" test "$(grep -c '^fig4_cell' "$tmp/merged/manifest.csv")" -eq 16
run "$bin" batch "$src/examples/sweeps/fig4-all-cells.json" -o "$tmp/b2" --shard 3/2
check "batch --shard 3/2: exit 2" test "$rc" -eq 2
run "$bin" batch "$src/examples/sweeps/fig4-all-cells.json" -o "$tmp/b3" --preview -q
check "batch --preview: exit 0 ($out)" test "$rc" -eq 0
check "batch --preview: stiffness columns" grep -q "E_min_N_per_mm" "$tmp/b3/manifest.csv"
check "batch --preview: stiffness in JSON" grep -q '"stiffness"' "$tmp/b3/manifest.json"
check "batch --preview: the sliding cell is a mechanism" grep -q "^fig4_cellS-S-S-S.*,yes," "$tmp/b3/manifest.csv"
printf '{"pdwcam_sweep": 1, "base": {"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": 4, "connections": {"default": "sliding"}}]}, "parameters": [{"path": "/patterns/0/pitch_mm", "values": [4, 1]}]}' > "$tmp/badsweep.json"
run "$bin" batch "$tmp/badsweep.json" -o "$tmp/b4"
check "batch with a failing variant: exit 2" test "$rc" -eq 2
check "batch with a failing variant: the good one is written" test -s "$tmp/b4/badsweep_pitch4.gcode"
check "batch with a failing variant: reported" grep -q "FAIL  badsweep_pitch1" <<<"$out"

# pdwcam simulate
run "$bin" simulate "$src/examples/diagonal-pull-sliding-8x8.json" --json "$tmp/sim.json" --vtp "$tmp/sim.vtp" --svg "$tmp/sim.svg"
check "simulate: exit 0 ($out)" test "$rc" -eq 0
check "simulate: summary names the model" grep -q "model: planar" <<<"$out"
check "simulate: JSON converged" grep -q '"converged": true' "$tmp/sim.json"
check "simulate: JSON has sliding amounts" grep -q '"sliding_mm"' "$tmp/sim.json"
check "simulate: JSON has no NaN" bash -c "! grep -qiE 'nan|inf' '$tmp/sim.json'"
check "simulate: VTP" grep -q "<VTKFile type=\"PolyData\"" "$tmp/sim.vtp"
check "simulate: JSON parses" python3 -c "import json, sys; json.load(open(sys.argv[1]))" "$tmp/sim.json"
check "simulate: VTP is XML" python3 -c "import sys, xml.etree.ElementTree as E; E.parse(sys.argv[1])" "$tmp/sim.vtp"
check "simulate: SVG is XML" python3 -c "import sys, xml.etree.ElementTree as E; E.parse(sys.argv[1])" "$tmp/sim.svg"
check "simulate: SVG" grep -q "<svg" "$tmp/sim.svg"
# --vtp's arrays are consistent and its per-edge energy sums to the JSON's elastic terms;
# --pvd writes one file per load step, the last the final state.
mkdir -p "$tmp/series"
run "$bin" simulate "$src/examples/diagonal-pull-sliding-8x8.json" --json "$tmp/pv.json" --vtp "$tmp/pv.vtp" --pvd "$tmp/series/pull.pvd" -q
check "simulate --pvd: exit 0 ($out)" test "$rc" -eq 0
check "simulate --vtp/--pvd: consistent files" python3 - "$tmp/pv.vtp" "$tmp/pv.json" "$tmp/series/pull.pvd" <<'PY'
import json, os, sys, xml.etree.ElementTree as E
vtp, js, pvd = sys.argv[1:4]
piece = E.parse(vtp).find(".//Piece")
npts, ncells = int(piece.get("NumberOfPoints")), int(piece.get("NumberOfLines"))
def arrays(tag):
    return {a.get("Name"): a for a in E.parse(vtp).find(".//" + tag)}
for name, a in arrays("PointData").items():
    comps = int(a.get("NumberOfComponents", "1"))
    assert len(a.text.split()) == npts * comps, name
for name, a in arrays("CellData").items():
    assert len(a.text.split()) == ncells, name
bc = [int(v) for v in arrays("PointData")["boundary_condition"].text.split()]
assert 1 in bc and 2 in bc, "a support and a pulled node"
types = set(int(v) for v in arrays("PointData")["crossing_type"].text.split())
assert types == {0, 2}, types  # sliding crossings only, and rod interiors
energy = sum(float(v) for v in arrays("CellData")["energy_N_mm"].text.split())
e = json.load(open(js))["energy"]
elastic = e["stretch_N_mm"] + e["bend_twist_N_mm"] + e["fused_joints_N_mm"]
assert abs(energy - elastic) <= 1e-5 * elastic + 1e-9, (energy, elastic)
names = [d.get("file") for d in E.parse(pvd).iter("DataSet")]
times = [float(d.get("timestep")) for d in E.parse(pvd).iter("DataSet")]
assert len(names) >= 2 and times == sorted(times) and abs(times[-1] - 1) < 1e-9, times
for n in names:
    assert os.path.exists(os.path.join(os.path.dirname(pvd), n)), n
last = open(os.path.join(os.path.dirname(pvd), names[-1])).read()
assert last == open(vtp).read(), "the last step is the final state"
PY
run "$bin" simulate "$src/examples/squares-type1.json" --json "$tmp/none.json"
check "simulate without a simulation block: exit 2" test "$rc" -eq 2
check "simulate without a simulation block: says so" grep -q 'no "simulation" block' <<<"$out"
printf '{"pdwcam": 1, "patterns": [{"type": "curve", "id": "b", "interpolation": "polyline", "points": [[0, 0], [10, 0]]}], "simulation": {"forces": [{"at_mm": [10, 0], "force_N": [1, 0]}]}}' > "$tmp/free.json"
run "$bin" simulate "$tmp/free.json"
check "simulate with nothing held: exit 2 ($out)" test "$rc" -eq 2
check "simulate with nothing held: names the block" grep -q "free.json: /simulation" <<<"$out"
echo "previous contents" > "$tmp/pin.out.json"
run "$bin" simulate "$src/examples/diagonal-pull-fused-8x8.json" --max-iterations 2 --json "$tmp/pin.out.json"
check "simulate that does not converge: exit 1 ($rc)" test "$rc" -eq 1
check "simulate that does not converge: the reason" grep -q "did not converge" <<<"$out"
check "simulate that cannot converge: output untouched" grep -qx "previous contents" "$tmp/pin.out.json"
printf '{"pdwcam": 1, "patterns": [{"type": "curve", "id": "b", "interpolation": "polyline", "points": [[0, 0], [10, 0]]}], "simulation": {"fix": [{"region": {"min_mm": [50, 50], "max_mm": [60, 60]}}]}}' > "$tmp/empty.json"
run "$bin" simulate "$tmp/empty.json"
check "simulate with an empty region: exit 2" test "$rc" -eq 2
check "simulate with an empty region: JSON path" grep -q "/simulation/fix/0/region" <<<"$out"

# pdwcam preview
run "$bin" preview "$src/examples/grid-fused-20x20.json" --json "$tmp/p.json" --svg "$tmp/p.svg"
check "preview: exit 0 ($out)" test "$rc" -eq 0
check "preview: summary has E min and max" grep -q "E min" <<<"$out"
check "preview: JSON unit cell" grep -q '"unit_cell"' "$tmp/p.json"
check "preview: 200 samples" test "$(grep -c '"theta_deg"' "$tmp/p.json")" -eq 200
check "preview: polar SVG" grep -q "<svg" "$tmp/p.svg"
check "preview: JSON parses" python3 -c "import json, sys; d = json.load(open(sys.argv[1])); assert len(d['samples']) == 200 and abs(d['samples'][0]['E_N_per_mm'] - 171.806) < 0.01" "$tmp/p.json"
check "preview: SVG is XML" python3 -c "import sys, xml.etree.ElementTree as E; E.parse(sys.argv[1])" "$tmp/p.svg"
run "$bin" preview "$src/examples/grid-sliding-20x20.json" --json "$tmp/ps.json" -q
check "preview: the sliding grid's mechanism is flagged" grep -q '"mechanism_directions_deg": \[' "$tmp/ps.json"
run "$bin" preview "$src/examples/actuation.json"
check "preview of a non-periodic design: exit 2" test "$rc" -eq 2
check "preview of a non-periodic design: says why" grep -q "not periodic" <<<"$out"
run "$bin" preview "$src/examples/squares-type1.json" --strain 0.05 --directions 4 --json "$tmp/p5.json" -q
check "preview --strain: exit 0 ($rc: $out)" test "$rc" -eq 0
check "preview --strain: JSON strain" grep -q '"strain": 0.05' "$tmp/p5.json"
check "preview --strain: JSON cell boundary" grep -q '"cell_bc": "uniaxial-stress"' "$tmp/p5.json"
run "$bin" preview "$src/examples/squares-type1.json" --strain 0.05 --directions 1 --stability-cells 3 --cell-bc authors --json "$tmp/p6.json" -q
check "preview --stability-cells --cell-bc: exit 0 ($rc: $out)" test "$rc" -eq 0
run "$bin" preview "$src/examples/fig4-cell-one-fused.json" --directions 2 --slider-bumps catch -q
check "preview --slider-bumps catch: exit 0 ($rc: $out)" test "$rc" -eq 0
run "$bin" preview "$src/examples/fig4-cell-one-fused.json" --slider-bumps stick
check "preview --slider-bumps with an unknown value: exit 2 ($rc)" test "$rc" -eq 2
check "preview --stability-cells: the supercell checked" grep -q "3 x 3 cells checked" "$tmp/p6.json"
check "preview --cell-bc: in the JSON" grep -q '"cell_bc": "authors"' "$tmp/p6.json"
run "$bin" preview "$src/examples/squares-type1.json" --strain 0.05 --cell-bc free
check "preview --cell-bc with an unknown value: exit 2 ($rc)" test "$rc" -eq 2
# --linear-solver: every solver gives the same stiffness; an unknown one is refused.
run "$bin" preview "$src/examples/fig4-cell-one-fused.json" --directions 6 --json "$tmp/ls0.json" -q
for ls in cholmod-simplicial cholmod-supernodal eigen-ldlt cg; do
    run "$bin" preview "$src/examples/fig4-cell-one-fused.json" --directions 6 --linear-solver "$ls" --json "$tmp/ls.json" -q
    check "preview --linear-solver $ls: exit 0 ($rc: $out)" test "$rc" -eq 0
    check "preview --linear-solver $ls: the default's E to 1e-6" python3 -c "import json, sys
a, b = (json.load(open(f))['samples'] for f in sys.argv[1:])
m = max(s['E_N_per_mm'] for s in a)
assert all(abs(x['E_N_per_mm'] - y['E_N_per_mm']) <= 1e-6 * m for x, y in zip(a, b))" "$tmp/ls0.json" "$tmp/ls.json"
done
run "$bin" preview "$src/examples/fig4-cell-one-fused.json" --linear-solver lu
check "preview --linear-solver lu: exit 2 ($rc)" test "$rc" -eq 2
check "preview --linear-solver lu: names the option" grep -q -- "--linear-solver" <<<"$out"
run "$bin" simulate "$src/examples/diagonal-pull-sliding-8x8.json" --linear-solver eigen-ldlt --steps 2 -q --json "$tmp/sls.json"
check "simulate --linear-solver eigen-ldlt: exit 0 ($rc: $out)" test "$rc" -eq 0

printf '{"pdwcam": 1, "patterns": [{"type": "circles", "id": "c", "rows": 4, "columns": 4, "radius_mm": 8, "overlap": 0.1, "connections": {"default": "sliding", "slider": "first"}}]}' > "$tmp/circ8.json"
run "$bin" preview "$tmp/circ8.json" --json "$tmp/circ8.out.json"
check "preview of a design the planner refuses: exit 0 ($rc)" test "$rc" -eq 0
check "preview of a design the planner refuses: warns" grep -q "the G-code for it would be refused" <<<"$out"
run "$bin" preview "$src/examples/fig4-cell-one-fused.json" --directions 2
check "preview says where sliders are printed with bumps it does not simulate" \
    grep -q "slider comes down to the bed between two of its sliding crossings" <<<"$out"
run "$bin" preview "$src/examples/grid-sliding-20x20.json" --directions 2
check "preview of sliders lifted throughout: no bump warning" \
    test "$(grep -c 'comes down to the bed' <<<"$out")" -eq 0

# The main job validates by simulation
run "$bin" "$src/examples/grid-sliding-20x20.json" -o "$tmp/v.gcode"
check "main job: stiffness summary" grep -q "predicted stiffness" <<<"$out"
check "main job: an all-sliding mechanism is expected, not a warning" \
    bash -c 'grep -q "expected: every crossing slides" <<<"$1" && ! grep -q "warning:" <<<"$1"' _ "$out"
printf '{"pdwcam": 1, "patterns": [{"type": "squares", "id": "sq", "rows": 3, "columns": 3, "side_mm": 12, "overlap": 0.3, "connections": {"cell": {"types": [[["F", "H", "H", "H", "H", "H", "H", "H"]]]}}}]}' > "$tmp/t2f.json"
run "$bin" "$tmp/t2f.json" -o "$tmp/t2f.gcode"
check "main job: a mechanism in a partly fused weave is a warning ($out)" grep -q "warning: .*zero-stiffness mechanism" <<<"$out"
run "$bin" "$src/examples/grid-sliding-20x20.json" -o "$tmp/v2.gcode" --no-validate
check "main job --no-validate: no summary" bash -c '! grep -q "predicted stiffness" <<<"$1"' _ "$out"
cmp -s "$tmp/v.gcode" "$tmp/v2.gcode"; check "main job: validation does not change the G-code" test $? -eq 0
printf '{"pdwcam": 1, "patterns": [{"type": "grid", "id": "g", "rows": 3, "columns": 3, "pitch_mm": 4, "overhang_mm": 4}, {"type": "curve", "id": "loose", "interpolation": "polyline", "points": [[20, 20], [30, 20]]}]}' > "$tmp/loose.json"
run "$bin" "$tmp/loose.json" -o "$tmp/loose.gcode"
check "main job: warns about a strand crossing nothing ($out)" grep -q "1 strand not connected to the largest piece of the weave by any crossing (it prints as a separate piece): loose" <<<"$out"
# A second grid that holds itself together but crosses nothing of the first: one separate piece
# of six strands, not "nothing holds them".
printf '{"pdwcam": 1, "patterns": [{"type": "grid", "id": "g", "rows": 4, "columns": 4, "pitch_mm": 4, "overhang_mm": 4}, {"type": "grid", "id": "h", "rows": 3, "columns": 3, "pitch_mm": 4, "overhang_mm": 4, "offset_mm": [40, 0]}]}' > "$tmp/two.json"
run "$bin" "$tmp/two.json" -o "$tmp/two.gcode"
check "main job: a separate piece that holds itself ($out)" grep -q "6 strands not connected to the largest piece of the weave by any crossing (they print as 1 separate piece)" <<<"$out"
run "$bin" "$tmp/loose.json" -o "$tmp/loose.gcode" -q
check "main job -q: silent, warnings included ($out)" test -z "$out"

# Work is bounded: a connection cell larger than the pattern is no periodic material (the check
# skips it and says so); a design file past 32 MB is refused before it is parsed.
python3 -c "import json, random; random.seed(1); print(json.dumps({'pdwcam': 1, 'patterns': [{'type': 'grid', 'rows': 3, 'columns': 3, 'pitch_mm': 4, 'connections': {'slider': 'vertical', 'cell': {'types': [[random.choice('FS') for _ in range(200)] for _ in range(200)]}}}]}))" > "$tmp/bigcell.json"
run "$bin" "$tmp/bigcell.json" -o "$tmp/bigcell.gcode"
check "a 200 x 200 cell on a 3 x 3 grid compiles ($rc)" test "$rc" -eq 0
check "a 200 x 200 cell: the check says it skipped" grep -q "more than the pattern has" <<<"$out"
python3 -c "import sys; sys.stdout.write('{\"pdwcam\": 1, \"x\": \"' + 'a' * (33 << 20) + '\"}')" > "$tmp/huge.json"
run "$bin" "$tmp/huge.json" -o "$tmp/huge.gcode"
check "a 33 MB design: exit 2 ($rc)" test "$rc" -eq 2
check "a 33 MB design: says the limit" grep -q "at most 32 MB" <<<"$out"
rm -f "$tmp/huge.json"

# Output safety: never destroy what the user has.
cp "$src/examples/grid-fused-20x20.json" "$tmp/same.json"
cp "$tmp/same.json" "$tmp/same.orig"
ln -sf same.json "$tmp/same-link.json"
for o in "$tmp/same.json" "$tmp/./same.json" "$tmp/same-link.json"; do
    run "$bin" "$tmp/same.json" -o "$o"
    check "-o the input itself ($o): exit 2 ($rc)" test "$rc" -eq 2
    check "-o the input itself: says so" grep -q "output would overwrite the input" <<<"$out"
done
run "$bin" simulate "$src/examples/diagonal-pull-sliding-8x8.json" --json "$src/examples/diagonal-pull-sliding-8x8.json"
check "simulate --json over its design: exit 2" test "$rc" -eq 2
run "$bin" preview "$tmp/same.json" --svg "$tmp/same.json"
check "preview --svg over its design: exit 2" test "$rc" -eq 2
cmp -s "$tmp/same.json" "$tmp/same.orig"; check "the design is untouched" test $? -eq 0
run "$bin" "$tmp/same.json" -o ""
check "-o '': exit 2, not a default" test "$rc" -eq 2
check "-o '': says the value is empty" grep -q "empty value" <<<"$out"
"$bin" "$tmp/same.json" -o - > "$tmp/stdout.gcode" 2> "$tmp/stderr.txt"; rc=$?
"$bin" "$tmp/same.json" -o "$tmp/same.gcode" -q
check "-o -: exit 0" test "$rc" -eq 0
check "-o -: the G-code on standard output" cmp -s "$tmp/stdout.gcode" "$tmp/same.gcode"
check "-o -: the summary on standard error" grep -q "predicted stiffness" "$tmp/stderr.txt"
"$bin" - -q < "$tmp/same.json" > "$tmp/stdin.gcode"; rc=$?
check "design from standard input: exit 0" test "$rc" -eq 0
check "design from standard input: G-code on standard output" grep -q "^G28" "$tmp/stdin.gcode"
run "$bin" lint - < "$tmp/a.gcode"
check "lint - reads standard input ($out)" test "$rc" -eq 0
ln -sf real.gcode "$tmp/via-link.gcode"
run "$bin" "$tmp/same.json" -o "$tmp/via-link.gcode" -q
check "-o a symlink: the link stays" test -L "$tmp/via-link.gcode"
check "-o a symlink: its target is written" test -s "$tmp/real.gcode"
run "$bin" "$tmp/same.json" -o /dev/null -q
check "-o /dev/null: exit 0" test "$rc" -eq 0
check "-o /dev/null: still a character device" test -c /dev/null
run "$bin" lint "$tmp"
check "lint of a directory: exit 2 ($rc)" test "$rc" -eq 2
: > "$tmp/empty.gcode"
run "$bin" lint "$tmp/empty.gcode"
check "lint of an empty file: exit 2 ($rc)" test "$rc" -eq 2

# G-code contains only what we mean: user text cannot start a new line.
python3 - "$tmp/same.json" "$tmp/inject.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["name"] = "x\nG28\nM104 S290\r\u0000\u2028;"
json.dump(d, open(sys.argv[2], "w"))
PY
run "$bin" "$tmp/inject.json" -o "$tmp/inject.gcode" -q
check "injected name: exit 0" test "$rc" -eq 0
check "injected name: no M104 S290" bash -c "! grep -q '^M104 S290' '$tmp/inject.gcode'"
check "injected name: one G28, the start G-code's" test "$(grep -c '^G28' "$tmp/inject.gcode")" -eq 1
check "injected name: the commands are those of a plain name" bash -c "diff <(grep -v '^;' '$tmp/inject.gcode') <(grep -v '^;' '$tmp/a.gcode') >/dev/null"

# Process values outside the printer's limits are refused where the design is read.
limit() { # name, process block, expected fragment
    printf '{"pdwcam": 1, "process": %s, %s}' "$2" "$grid" > "$tmp/$1.json"
    run "$bin" "$tmp/$1.json" -o "$tmp/$1.gcode"
    check "$1: exit 2 ($rc: $out)" test "$rc" -eq 2
    check "$1: names the JSON path and the limit ($out)" grep -qF -- "$3" <<<"$out"
    check "$1: nothing written" test ! -e "$tmp/$1.gcode"
}
limit cold_nozzle '{"inherits": "pdw-paper", "nozzle_temp_c": 100}' '/process/nozzle_temp_c: nozzle temperature 100 C is outside'
limit hot_nozzle '{"inherits": "pdw-paper", "nozzle_temp_c": 320}' '175 to 305 C'
limit hot_bed '{"inherits": "pdw-paper", "bed_temp_c": 150}' '/process/bed_temp_c: bed temperature 150 C'
limit fast_travel '{"inherits": "pdw-paper", "travel_feed_mm_per_min": 20000}' '/process/travel_feed_mm_per_min: 20000 mm/min is outside'
limit fast_z '{"inherits": "pdw-paper", "z_feed_mm_per_min": 2000}' 'Z feed limit (0 to 720 mm/min'

# show of a G-code file: its toolpath by role, as lint reads it; the same channels as the plan.
"$bin" "$src/examples/squares-type3.json" -o "$tmp/sq3.gcode" -q --no-validate
run "$bin" show "$tmp/sq3.gcode" -o "$tmp/sq3.gcode.svg"
check "show a .gcode: exit 0 ($out)" test "$rc" -eq 0
check "show a .gcode: says what it drew" grep -q "extruding) in .* roles; lint: 0 errors" <<<"$out"
check "show a .gcode: drawn for the printer its header names" grep -q "drawing against prusa-mk3s (named in the file's pdwcam header" <<<"$out"
"$bin" show "$src/examples/squares-type3.json" --toolpath -o "$tmp/sq3.plan.svg"
n_file=$(grep -c 'stroke="#e06000" stroke-width' "$tmp/sq3.gcode.svg")
n_plan=$(grep -c 'stroke="#e06000" stroke-width' "$tmp/sq3.plan.svg")
check "show a .gcode: as many channel segments as the plan ($n_file, $n_plan)" test "$n_file" -eq "$n_plan" -a "$n_file" -gt 10
run "$bin" show "$tmp/sq3.gcode" --json "$tmp/x.json"
check "show a .gcode --json: exit 2" test "$rc" -eq 2
: > "$tmp/empty.gcode"
run "$bin" show "$tmp/empty.gcode" -o "$tmp/empty.svg"
check "show an empty .gcode: exit 2, nothing written" test "$rc" -eq 2 -a ! -e "$tmp/empty.svg"
printf 'GCDE' > "$tmp/plate.bgcode"
run "$bin" show "$tmp/plate.bgcode" -o "$tmp/plate.svg"
check "show a .bgcode: exit 2, says so" bash -c "test $rc -eq 2 && grep -q 'binary G-code' <<<'$out'"
mkdir -p "$tmp/dir.gcode"
run "$bin" show "$tmp/dir.gcode" -o "$tmp/dir.svg"
check "show a directory: exit 2" test "$rc" -eq 2
if [ -f "$src/../shared/reference-gcode/Type1.gcode" ]; then
    run "$bin" show "$src/../shared/reference-gcode/Type1.gcode" -o "$tmp/type1.svg" -q
    check "show the authors' Type1.gcode: exit 0" test "$rc" -eq 0 -a -s "$tmp/type1.svg"
fi

# pdwcam report: one self-contained page; the main job's --report; bad input writes nothing.
run "$bin" report "$src/examples/squares-type2.json" -o "$tmp/r.html" --gcode "$tmp/r.gcode"
check "report: exit 0 ($out)" test "$rc" -eq 0
check "report: an HTML page" grep -q '^<!DOCTYPE html>' "$tmp/r.html"
check "report: its data" grep -q '<script type="application/json" id="pdw-data">{"pdwcam_report":1' "$tmp/r.html"
check "report: three.js inline" grep -q 'REVISION="111"' "$tmp/r.html"
check "report: nothing fetched from the network" bash -c "! grep -qE '(src|href)=\"https?:' '$tmp/r.html'"
check "report: the stiffness" grep -q 'E(θ), N/mm' "$tmp/r.html"
check "report --gcode: the main job's G-code" cmp -s "$tmp/r.gcode" <("$bin" "$src/examples/squares-type2.json" -o - -q --no-validate)
(cd "$tmp" && "$bin" report "$src/examples/actuation.json" -q); rc=$?
check "report: default name <design>.report.html" test "$rc" -eq 0 -a -s "$tmp/actuation.report.html"
check "report of a design that is not periodic: says why" grep -q 'no stiffness predicted' "$tmp/actuation.report.html"
run "$bin" "$src/examples/diagonal-pull-fused-8x8.json" -o "$tmp/pull.gcode" --report "$tmp/pull.html" -q
check "main job --report: exit 0" test "$rc" -eq 0 -a -s "$tmp/pull.gcode"
check "main job --report: the simulation in it" grep -q '"supports":\[{' "$tmp/pull.html"
check "main job --report: names the G-code" grep -q '"gcode_file":"[^"]*pull.gcode"' "$tmp/pull.html"
echo "keep" > "$tmp/keep.html"
run "$bin" report "$tmp/wrong_type.json" -o "$tmp/keep.html"
check "report of a bad design: exit 2" test "$rc" -eq 2
check "report of a bad design: the message" grep -q "wrong_type.json: /patterns/0/pitch_mm" <<<"$out"
check "report of a bad design: existing output untouched" grep -qx keep "$tmp/keep.html"
run "$bin" report "$src/examples/squares-type2.json" -o "$src/examples/squares-type2.json"
check "report over its own design: exit 2" test "$rc" -eq 2
run "$bin" report "$src/examples/squares-type2.json" --strain 0.1 --directions 6 -o "$tmp/r10.html" -q
check "report --strain: exit 0 ($out)" test "$rc" -eq 0
check "report --strain: the finite-strain plot" grep -q '"finite":{' "$tmp/r10.html"

echo "$passes passed, $fails failed"
test "$fails" -eq 0
