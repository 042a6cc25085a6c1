#!/usr/bin/env python3
"""Writes basin_model.txt, the gridded model of basin.toml: rows "x y vp vs rho" on a 10 m grid.

A sedimentary basin 800 m wide and up to 120 m deep, y = -120 (1 - ((x - 800) / 400)^2) m, in
which vs grows with depth from 500 m/s (vp/vs = 2, rho 1900 kg/m^3); the bedrock around it has
vs = 1800 m/s at the surface, growing 1 m/s per metre (vp/vs = 1.8, rho 2500 kg/m^3). The grid
spacing (10 m) smooths the basin edge over one cell; the particles take bilinear values.
"""
import math

rows = ["# x (m), y (m), vp (m/s), vs (m/s), rho (kg/m^3): written by make_basin_model.py"]
for j in range(61):            # y = 0 .. -600 m
    y = -10.0 * j + 0.0  # no "-0"
    for i in range(161):       # x = 0 .. 1600 m
        x = 10.0 * i
        depth = -y
        s = (x - 800.0) / 400.0
        basin_depth = 120.0 * (1.0 - s * s) if abs(s) < 1.0 else 0.0
        if depth < basin_depth:
            vs = 600.0 + 5.0 * depth
            vp, rho = 2.0 * vs, 1900.0
        else:
            vs = 1800.0 + 1.0 * depth
            vp, rho = 1.8 * vs, 2500.0
        rows.append(f"{x:g} {y:g} {vp:.6g} {vs:.6g} {rho:g}")
with open("basin_model.txt", "w") as f:
    f.write("\n".join(rows) + "\n")
