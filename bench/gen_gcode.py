#!/usr/bin/env python3
"""Writes a large, valid, slicer-like G-code file for the lint benchmark: a plate of parts
printed layer by layer (0.2 mm layers; perimeters and zig-zag infill), heated, homed and shut
down properly. Usage: bench/gen_gcode.py OUT.gcode SIZE_MB"""
import math, sys

out_path, size_mb = sys.argv[1], float(sys.argv[2])
target = size_mb * 1e6
parts = [(40 + 56 * i, 40 + 56 * j) for i in range(3) for j in range(3)]  # 9 parts, 40 mm each
with open(out_path, "w") as out:
    out.write("; pdwcam lint benchmark input\nM862.3 P \"MK3S\"\nM862.1 P0.4\nM83\nM104 S215\n"
              "M140 S60\nM190 S60\nM109 S215\nG28 W\nG80\nG1 Z0.2 F720\n")
    # Thinner layers for bigger files, so the part stays within the printer's height.
    layer_h = min(0.2, 0.2 * 40e6 / target)
    layer, z = 0, 0.2
    while out.tell() < target and z < 200:
        out.write(f";LAYER_CHANGE\n;Z:{z:.3f}\nG1 E-0.8 F2100\nG1 Z{z:.3f} F720\n")
        for (cx, cy) in parts:
            out.write(f"G1 E-0.8 F2100\nG1 X{cx + 20:.3f} Y{cy:.3f} F9000\nG1 E0.8 F2100\n;TYPE:Perimeter\n")
            for k in range(1, 61):
                a = 2 * math.pi * k / 60
                out.write(f"G1 X{cx + 20 * math.cos(a):.3f} Y{cy + 20 * math.sin(a):.3f} E0.0931 F2400\n")
            out.write(";TYPE:Solid infill\n")
            x0 = cx - 12 if layer % 2 == 0 else cx + 12
            step = 0.45 if layer % 2 == 0 else -0.45
            out.write(f"G1 E-0.8 F2100\nG1 X{x0:.3f} Y{cy - 12:.3f} F9000\nG1 E0.8 F2100\n")
            for i in range(53):
                x = x0 + i * step
                y0, y1 = (cy - 12, cy + 12) if i % 2 == 0 else (cy + 12, cy - 12)
                out.write(f"G1 X{x:.3f} Y{y1:.3f} E0.7982 F4800\nG1 X{x + step:.3f} E0.015\n")
        layer += 1
        z = round(z + layer_h, 4)
    out.write("G1 E-0.8 F2100\nG1 Z{:.1f} F720\nM104 S0\nM140 S0\nM107\nM84\n".format(min(z + 10, 210)))
