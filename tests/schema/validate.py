#!/usr/bin/env python3
"""Checks docs/design.schema.json is a valid JSON Schema, accepts every example and golden
design, and rejects typical mistakes. Needs python3-jsonschema (Debian)."""
import glob, json, sys

import jsonschema

root = sys.argv[1]
schema = json.load(open(f"{root}/docs/design.schema.json"))
jsonschema.Draft202012Validator.check_schema(schema)
v = jsonschema.Draft202012Validator(schema)
fails = passes = 0
for f in sorted(glob.glob(f"{root}/examples/*.json") + glob.glob(f"{root}/tests/golden/*.json")
                + glob.glob(f"{root}/tests/designs/*.json")):
    errs = list(v.iter_errors(json.load(open(f))))
    if errs:
        print(f"FAIL {f}: {errs[0].message}")
        fails += 1
    else:
        passes += 1
bad = [
    {"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "colums": 3, "pitch_mm": 4}]},
    {"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": -4}]},
    {"pdwcam": 2, "patterns": [{"type": "grid", "rows": 3, "columns": 3, "pitch_mm": 4}]},
    {"pdwcam": 1, "patterns": []},
    {"pdwcam": 1, "process": {"strand_feed": 600}, "patterns": [{"type": "circles", "rows": 1, "columns": 1, "radius_mm": 5}]},
    {"pdwcam": 1, "patterns": [{"type": "grid", "rows": 2, "columns": 2, "pitch_mm": 4, "connections": {"cell": {"types": [["F", "X"]]}}}]},
    {"pdwcam": 1, "patterns": [{"type": "grid", "rows": 2, "columns": 2, "pitch_mm": 4}], "overrides": [{"type": "fused"}]},
]
for b in bad:
    if v.is_valid(b):
        print(f"FAIL: schema accepts an invalid design: {json.dumps(b)}")
        fails += 1
    else:
        passes += 1

# The design schema describes every property, and picks the branch by the pattern's type.
def undescribed(n, path="#"):
    if isinstance(n, dict):
        for k, v in (n.get("properties") or {}).items():
            if isinstance(v, dict) and "description" not in v and "$ref" not in v:
                yield f"{path}/properties/{k}"
        for k, v in n.items():
            yield from undescribed(v, f"{path}/{k}")
    elif isinstance(n, list):
        for i, v in enumerate(n):
            yield from undescribed(v, f"{path}/{i}")
for what in list(undescribed(schema))[:5]:
    print(f"FAIL: design schema: {what} has no description")
    fails += 1
grid_typo = {"pdwcam": 1, "patterns": [{"type": "grid", "rows": 3, "colums": 3, "pitch_mm": 4}]}
errs = list(v.iter_errors(grid_typo))
if not any("colums" in e.message for e in errs) or any("radius_mm" in e.message for e in errs):
    print("FAIL: a grid's typo is not reported as that grid's mistake:", [e.message for e in errs])
    fails += 1
else:
    passes += 1

# Sweep and preset files against their schemas (the sweep's inline base is a design).
sweep_schema = json.load(open(f"{root}/docs/schemas/sweep.schema.json"))
preset_schema = json.load(open(f"{root}/docs/schemas/preset.schema.json"))
for s in (sweep_schema, preset_schema):
    jsonschema.Draft202012Validator.check_schema(s)
sv = jsonschema.Draft202012Validator(sweep_schema)
pv = jsonschema.Draft202012Validator(preset_schema)
for validator, files in ((sv, glob.glob(f"{root}/examples/sweeps/*.json")),
                         (pv, glob.glob(f"{root}/presets/*.json"))):
    for f in sorted(files):
        doc = json.load(open(f))
        errs = list(validator.iter_errors(doc))
        if validator is sv and isinstance(doc.get("base"), dict):  # an inline design
            errs += list(v.iter_errors(doc["base"]))
        if errs:
            print(f"FAIL {f}: {errs[0].message}")
            fails += 1
        else:
            passes += 1
for validator, b in ((sv, {"pdwcam_sweep": 1, "base": "d.json", "parameters": [{"path": "/x"}]}),
                     (sv, {"pdwcam_sweep": 1, "base": "d.json", "parameters": [{"path": "/x", "values": [1], "range": {"from": 1, "to": 2, "step": 1}}]}),
                     (pv, {"kind": "printer", "nozle_diameter_mm": 0.4}),
                     (pv, {"kind": "process", "strand_width_mm": "wide"}),
                     (pv, {"kind": "material", "nozzle_temp_c": 900})):
    if validator.is_valid(b):
        print(f"FAIL: schema accepts an invalid file: {json.dumps(b)}")
        fails += 1
    else:
        passes += 1
# Inverse-design targets (docs/inverse.md) against their schema.
iv = jsonschema.Draft202012Validator(json.load(open(f"{root}/docs/schemas/inverse-target.schema.json")))
jsonschema.Draft202012Validator.check_schema(iv.schema)
for f in sorted(glob.glob(f"{root}/examples/inverse/*.json")):
    errs = list(iv.iter_errors(json.load(open(f))))
    if errs:
        print(f"FAIL {f}: {errs[0].message}")
        fails += 1
    else:
        passes += 1
base = {"pdwcam_inverse": 1, "base": "d.json", "cell": {"columns": 2, "rows": 2}}
for b in (dict(base, objectives={}),
          dict(base, objectives={"E": [{"theta_deg": 0}]}),
          dict(base, objectives={"E": [{"N_per_mm": 1, "min_N_per_mm": 0.5}]}),
          dict(base, cell={"columns": 5, "rows": 2}, objectives={"E": [{"N_per_mm": 1}]}),
          dict(base, cell={"columns": 2, "rows": 2, "states": ["F", "X"]}, objectives={"E": [{"N_per_mm": 1}]})):
    if iv.is_valid(b):
        print(f"FAIL: the target schema accepts an invalid file: {json.dumps(b)}")
        fails += 1
    else:
        passes += 1
print(f"{passes} passed, {fails} failed")
sys.exit(1 if fails else 0)
