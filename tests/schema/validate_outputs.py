#!/usr/bin/env python3
"""Every --json output of every example follows its JSON Schema (docs/schemas/output-KIND):
show --json, the main job's G-code through lint --json (and the authors' reference files when
present), preview --json (small and finite strain), simulate --json, a batch manifest. Each
starts with pdwcam_output {kind, version}; none holds -0 or an empty-string key.
Needs python3-jsonschema (Debian).

    validate_outputs.py PDWCAM SOURCE_DIR [REFERENCE_GCODE_DIR]
"""
import glob, json, os, re, subprocess, sys, tempfile

import jsonschema

pdwcam, root = sys.argv[1], sys.argv[2]
ref_dir = sys.argv[3] if len(sys.argv) > 3 else ""
schemas = {}
for f in glob.glob(f"{root}/docs/schemas/output-*.schema.json"):
    s = json.load(open(f))
    jsonschema.Draft202012Validator.check_schema(s)
    schemas[os.path.basename(f)[len("output-"):-len(".schema.json")]] = jsonschema.Draft202012Validator(s)
fails = passes = 0
NEG_ZERO = re.compile(r'(?<![\w.])-0(?:\.0*)?(?:[eE][+-]?\d+)?(?=[,\s\]}])')


def fail(msg):
    global fails
    print("FAIL:", msg)
    fails += 1


def empty_keys(v, path="$"):
    if isinstance(v, dict):
        for k, x in v.items():
            if k == "":
                yield path
            yield from empty_keys(x, f"{path}.{k}")
    elif isinstance(v, list):
        for i, x in enumerate(v):
            yield from empty_keys(x, f"{path}[{i}]")


def check(path, kind):
    global passes
    text = open(path).read()
    doc = json.loads(text)
    tag = doc.get("pdwcam_output") if isinstance(doc, dict) else None
    if tag != {"kind": kind, "version": 1}:
        return fail(f"{path}: pdwcam_output is {tag}, expected kind {kind} version 1")
    errs = sorted(schemas[kind].iter_errors(doc), key=lambda e: list(e.path))
    if errs:
        e = errs[0]
        return fail(f"{path}: {'/'.join(map(str, e.path))}: {e.message[:300]}")
    if m := NEG_ZERO.search(text):
        return fail(f"{path}: negative zero {m.group(0)!r} at offset {m.start()}")
    if bad := list(empty_keys(doc)):
        return fail(f"{path}: an empty-string key at {bad[0]}")
    passes += 1


def run(*args):
    r = subprocess.run([pdwcam, *args], capture_output=True, text=True)
    if r.returncode not in (0, 1):
        fail(f"pdwcam {' '.join(args)}: exit {r.returncode}: {r.stderr.strip()[:300]}")
        return False
    return True


with tempfile.TemporaryDirectory() as tmp:
    examples = sorted(glob.glob(f"{root}/examples/*.json")) + sorted(glob.glob(f"{root}/tests/designs/*.json"))
    for ex in examples:
        name = os.path.basename(ex)[:-5]
        out = f"{tmp}/{name}"
        if run("show", ex, "-o", f"{out}.svg", "--json", f"{out}.crossings.json"):
            check(f"{out}.crossings.json", "crossings")
        if run(ex, "-o", f"{out}.gcode", "-q", "--no-validate", "--json", f"{out}.compile.json") and os.path.exists(f"{out}.gcode"):
            check(f"{out}.compile.json", "compile")
            if run("lint", f"{out}.gcode", "-q", "--json", f"{out}.lint.json"):
                check(f"{out}.lint.json", "lint")
        design = json.load(open(ex))
        periodic = len(design.get("patterns", [])) == 1 and design["patterns"][0].get("type") != "curve"
        if periodic and run("preview", ex, "-q", "--directions", "4", "--json", f"{out}.preview.json"):
            check(f"{out}.preview.json", "preview")
        if "simulation" in design and run("simulate", ex, "-q", "--json", f"{out}.simulation.json"):
            check(f"{out}.simulation.json", "simulation")
    p = f"{tmp}/validated.compile.json"  # with the check by simulation
    if run(f"{root}/examples/grid-sliding-20x20.json", "-o", f"{tmp}/validated.gcode", "-q", "--json", p):
        check(p, "compile")
    for ex in ("squares-type2", "circles-sliding"):
        p = f"{tmp}/{ex}.finite.json"
        if run("preview", f"{root}/examples/{ex}.json", "-q", "--directions", "3", "--strain", "0.1", "--json", p):
            check(p, "preview")
    sweep = f"{root}/examples/sweeps/fig4-all-cells.json"
    if run("batch", sweep, "-o", f"{tmp}/batch", "-q", "--preview", "--plates"):
        check(f"{tmp}/batch/manifest.json", "batch-manifest")
        if run("batch-merge", f"{tmp}/batch/manifest.json", "-o", f"{tmp}/merged"):
            check(f"{tmp}/merged/manifest.json", "batch-manifest")
    for t in sorted(glob.glob(f"{root}/examples/inverse/*.json")):
        p = f"{tmp}/{os.path.basename(t)}.inverse.json"
        if run("inverse", t, "-q", "-o", f"{tmp}/best.json", "--json", p):
            check(p, "inverse")
    t = f"{root}/examples/inverse/pitch-and-cell.json"
    if run("inverse", t, "-q", "--shard", "1/2", "--json", f"{tmp}/shard1.json"):
        check(f"{tmp}/shard1.json", "inverse")
    if run("presets", "--json", f"{tmp}/presets.json"):
        check(f"{tmp}/presets.json", "presets")
    for g in sorted(glob.glob(f"{ref_dir}/*.gcode")) if ref_dir else []:
        p = f"{tmp}/{os.path.basename(g)}.lint.json"
        if run("lint", g, "-q", "--json", p):
            check(p, "lint")
print(f"{passes} outputs valid, {fails} failed")
sys.exit(1 if fails else 0)
