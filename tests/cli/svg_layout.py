#!/usr/bin/env python3
"""Every picture stands on its own: the SVGs of `show`, `show --toolpath`, `preview` and
`simulate` for the examples are well-formed, have a title, a scale bar (mm) or ring values, and
nothing drawn or written outside the picture (text extents estimated at 0.6 em per character).

    svg_layout.py PDWCAM SOURCE_DIR
"""
import os
import re
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

pdwcam, src = sys.argv[1], sys.argv[2]
NS = "{http://www.w3.org/2000/svg}"
fails = 0


def fail(what):
    global fails
    fails += 1
    print("FAIL:", what)


def check(path, what, need_scale=True):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        fail(f"{what}: not XML: {e}")
        return
    w, h = float(root.get("width")), float(root.get("height"))
    if root.find(NS + "title") is None:
        fail(f"{what}: no <title>")
    texts = [t for t in root.iter(NS + "text")]
    if need_scale and not any(re.fullmatch(r"[0-9.]+ mm", (t.text or "")) for t in texts):
        fail(f"{what}: no scale bar")
    tol = 1.0
    for e in root.iter():
        tag = e.tag.replace(NS, "")
        pts = []
        if tag == "line":
            pts = [(float(e.get("x1")), float(e.get("y1"))), (float(e.get("x2")), float(e.get("y2")))]
        elif tag in ("polyline", "polygon"):
            for p in e.get("points").split():
                x, y = p.split(",")
                pts.append((float(x), float(y)))
        elif tag == "circle":
            cx, cy, r = float(e.get("cx")), float(e.get("cy")), float(e.get("r"))
            pts = [(cx - r, cy - r), (cx + r, cy + r)]
        elif tag == "text":
            x, y, size = float(e.get("x")), float(e.get("y")), float(e.get("font-size"))
            width = 0.6 * size * len(e.text or "")
            anchor = e.get("text-anchor", "start")
            x0 = {"start": x, "middle": x - width / 2, "end": x - width}[anchor]
            pts = [(x0, y - size), (x0 + width, y)]
        for x, y in pts:
            if not (-tol <= x <= w + tol and -tol <= y <= h + tol):
                fail(f"{what}: <{tag}> at ({x:.1f}, {y:.1f}) outside {w:.0f} x {h:.0f}"
                     + (f' "{e.text}"' if tag == "text" else ""))
                break


def run(*args):
    r = subprocess.run([pdwcam, *args], capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"{' '.join(args)}: exit {r.returncode}: {r.stderr}")
    return r.returncode == 0


with tempfile.TemporaryDirectory() as tmp:
    examples = sorted(f for f in os.listdir(os.path.join(src, "examples")) if f.endswith(".json"))
    for ex in examples:
        name, path = ex[:-5], os.path.join(src, "examples", ex)
        if run("show", path, "-o", f"{tmp}/{name}.svg"):
            check(f"{tmp}/{name}.svg", f"show {name}")
        if run("show", "--toolpath", path, "-o", f"{tmp}/{name}.tp.svg"):
            check(f"{tmp}/{name}.tp.svg", f"show --toolpath {name}")
    for name, extra in [("grid-sliding-20x20", ["--log"]), ("squares-type2", ["--tiles", "2"]),
                        ("circles-sliding", [])]:
        if run("preview", os.path.join(src, "examples", name + ".json"), "-q", "-o",
               f"{tmp}/{name}.p.svg", *extra):
            check(f"{tmp}/{name}.p.svg", f"preview {name} {' '.join(extra)}", need_scale=False)
    for name in ["diagonal-pull-sliding-8x8", "diagonal-pull-fused-8x8"]:
        if run("simulate", os.path.join(src, "examples", name + ".json"), "-q", "--svg",
               f"{tmp}/{name}.s.svg"):
            check(f"{tmp}/{name}.s.svg", f"simulate {name}")
    # A G-code file drawn by role (a plate of a sweep).
    ex = os.path.join(src, "examples", "fig4-cell-one-fused.json")
    if run(ex, "-o", f"{tmp}/one.gcode", "-q", "--no-validate") and \
            run("show", f"{tmp}/one.gcode", "-o", f"{tmp}/one.gcode.svg", "-q"):
        check(f"{tmp}/one.gcode.svg", "show one.gcode")
print("svg layout:", "all pictures within their frames" if fails == 0 else f"{fails} failures")
sys.exit(1 if fails else 0)
