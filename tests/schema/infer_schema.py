#!/usr/bin/env python3
"""Drafts the JSON Schema of one kind of pdwcam output from sample outputs (a maintainer's
tool, not a test): every object closed (additionalProperties false) with the keys present in
every sample required, arrays of one item shape, numbers as numbers. Review the draft, add
descriptions, then commit it as docs/schemas/output-KIND.schema.json; the test
validate_outputs.py then checks every output of every example against it.

    infer_schema.py KIND TITLE sample.json [sample.json ...] > docs/schemas/output-KIND.schema.json
"""
import json, sys


def kind_of(v):
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "boolean"
    if isinstance(v, (int, float)):
        return "number"
    if isinstance(v, str):
        return "string"
    if isinstance(v, list):
        return "array"
    return "object"


def infer(values):
    """A schema accepting every value of `values` (all at the same place in the samples)."""
    kinds = sorted({kind_of(v) for v in values})
    branches = []
    for k in kinds:
        vs = [v for v in values if kind_of(v) == k]
        if k == "object":
            keys = []
            for v in vs:
                for key in v:
                    if key not in keys:
                        keys.append(key)
            # Objects keyed by data (role names, rule ids): one value schema for all keys.
            data_keyed = len(keys) > 0 and all(
                any(c.isupper() for c in key[:1]) or " " in key or key[:1].isdigit() for key in keys)
            if data_keyed:
                branches.append({"type": "object", "additionalProperties":
                                 infer([x for v in vs for x in v.values()])})
                continue
            props = {key: infer([v[key] for v in vs if key in v]) for key in keys}
            required = [key for key in keys if all(key in v for v in vs)]
            branches.append({"type": "object", "additionalProperties": False,
                             "required": required, "properties": props})
        elif k == "array":
            items = [x for v in vs for x in v]
            s = {"type": "array"}
            if items:
                s["items"] = infer(items)
            branches.append(s)
        else:
            branches.append({"type": k})
    if len(branches) == 1:
        return branches[0]
    if all(set(b) == {"type"} for b in branches):
        return {"type": [b["type"] for b in branches]}
    return {"anyOf": branches}


def main():
    kind, title, files = sys.argv[1], sys.argv[2], sys.argv[3:]
    samples = [json.load(open(f)) for f in files]
    schema = infer(samples)
    schema["properties"]["pdwcam_output"] = {
        "type": "object", "additionalProperties": False, "required": ["kind", "version"],
        "properties": {"kind": {"const": kind}, "version": {"const": 1}},
        "description": "What this file is: pdwcam's output of this kind, format version 1."}
    out = {"$schema": "https://json-schema.org/draft/2020-12/schema",
           "$id": f"https://github.com/pdwcam/pdwcam/docs/schemas/output-{kind}.schema.json",
           "title": title}
    out.update(schema)
    json.dump(out, sys.stdout, indent=2)
    sys.stdout.write("\n")


main()
