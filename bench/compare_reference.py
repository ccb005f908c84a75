#!/usr/bin/env python3
"""Compares pdwcam's G-code with the paper authors' reference files: motion time as the sum of
move length / feed (the measure the reference README uses; heating and homing excluded),
filament, and the split by kind of move. Usage:
    bench/compare_reference.py OURS.gcode REFERENCE.gcode
Standard library only."""
import math, re, sys

def analyse(path):
    x = y = z = e = 0.0
    f = 0.0
    absolute_e = True
    stats = {"strands": [0.0, 0.0], "channels": [0.0, 0.0], "travel": [0.0, 0.0], "retract": [0.0, 0.0]}
    filament = 0.0
    role = None
    for raw in open(path):
        line = raw.split(";")[0].strip()
        if raw.startswith(";TYPE:"):
            role = raw[6:].strip()
        if raw.startswith("; pdwcam role: "):  # pdwcam's name after the viewer's ;TYPE:
            role = raw[15:].strip()
        if not line:
            continue
        words = line.split()
        cmd = words[0]
        if cmd == "M82": absolute_e = True
        if cmd == "M83": absolute_e = False
        if cmd == "G92":
            for w in words[1:]:
                if w[0] == "E": e = float(w[1:])
        if cmd not in ("G0", "G1"):
            continue
        v = {w[0]: float(w[1:]) for w in words[1:] if len(w) > 1 and w[0] in "XYZEF"}
        nx, ny, nz = v.get("X", x), v.get("Y", y), v.get("Z", z)
        f = v.get("F", f)
        de = 0.0
        if "E" in v:
            de = v["E"] - e if absolute_e else v["E"]
            e = v["E"] if absolute_e else e + v["E"]
        L = math.sqrt((nx - x) ** 2 + (ny - y) ** 2 + (nz - z) ** 2)
        t = (L if L > 0 else abs(de)) / (f / 60.0) if f > 0 else 0.0
        if de > 0 and L > 0:
            filament += de
            # Channels: extrusion that climbs or descends (the reference has no ;TYPE:).
            kind = "channels" if (role == "Channel" or (role is None and abs(nz - z) > 0.4)) else "strands"
        elif L > 0:
            kind = "travel"
        else:
            kind = "retract"
        stats[kind][0] += t
        stats[kind][1] += L
        x, y, z = nx, ny, nz
    return stats, filament

ours, theirs = analyse(sys.argv[1]), analyse(sys.argv[2])
print(f"{'':12s} {'pdwcam':>22s} {'reference':>22s}")
for k in ["strands", "channels", "travel", "retract"]:
    a, b = ours[0][k], theirs[0][k]
    print(f"{k:12s} {a[0]/60:8.2f} min {a[1]:8.0f} mm  {b[0]/60:8.2f} min {b[1]:8.0f} mm")
ta = sum(v[0] for v in ours[0].values()); tb = sum(v[0] for v in theirs[0].values())
print(f"{'total':12s} {ta/60:8.2f} min {'':11s} {tb/60:8.2f} min   (sum of length / feed)")
print(f"{'filament':12s} {ours[1]:8.1f} mm {'':12s}{theirs[1]:8.1f} mm")
