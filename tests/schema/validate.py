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
print(f"{passes} passed, {fails} failed")
sys.exit(1 if fails else 0)
