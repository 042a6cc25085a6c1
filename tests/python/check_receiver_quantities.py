#!/usr/bin/python3
"""A run of tests/cli/scenes/receiver_quantities.toml writes what its receivers ask for:
  check_receiver_quantities.py OUTDIR
- the [[receiver_line]] receivers exist with their names and places: S1..S5 from x = 60 to
  140 m on the surface (used y = 0), D1..D3 at x = 80, 105, 130 m, y = -110 m;
- their CSVs have the asked columns with units in the comments ("# column ax: ... m/s^2");
  the receiver that asks nothing has t,vx,vy,ux,uy only;
- the acceleration is that of the velocity: v(t_k+1) - v(t_k) = dt (a_k + a_k+1) / 2, the
  trapezoidal rule that Stormer-Verlet obeys exactly (all three methods; sampled every step);
  with HPM's fourth-order scheme (summary.json time_scheme) v and a are both fourth order, and
  the rule with its end correction - dt^2 (a'_k+1 - a'_k) / 12 (a' by central differences)
  holds to the scheme's O(dt^4);
- pressure = -K (exx + eyy) with the K of the header comment.
Read with the project's reader, scripts/hpmseis_io.py.
"""
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import hpmseis_io as hio  # noqa: E402

out = sys.argv[1]
traces = hio.read_seismograms(out)
summary = hio.read_summary(out)
method = summary["method"]
fourth_order = summary.get("time_scheme") == "fourth_order"
fails = []
want = {f"S{k + 1}": (60.0 + 20.0 * k, 0.0) for k in range(5)}
want.update({f"D{k + 1}": (80.0 + 25.0 * k, -110.0) for k in range(3)})
if sorted(traces) != sorted(list(want) + ["plain"]):
    fails.append(f"receivers {sorted(traces)}, expected plain, S1..S5, D1..D3")
for name, (x, y) in want.items():
    s = traces.get(name)
    if s is None:
        continue
    ux, uy = s.position("used_position_m")
    if abs(ux - x) > 1e-9 or abs(uy - y) > 1e-9:
        fails.append(f"{name}: used position ({ux}, {uy}), expected ({x}, {y})")
columns = {"S": ["t", "vx", "vy", "ux", "uy", "ax", "ay", "exx", "eyy", "exy", "pressure"],
           "D": ["t", "vx", "vy", "ux", "uy", "ax", "ay", "pressure"],
           "p": ["t", "vx", "vy", "ux", "uy"]}
worst_a, worst_p = 0.0, 0.0
for name, s in sorted(traces.items()):
    if s.columns != columns[name[0]]:
        fails.append(f"{name}: columns {s.columns}, expected {columns[name[0]]}")
        continue
    units = {c.split(":")[0][len("column "):]: c for c in s.comments if c.startswith("column ")}
    for c, unit in (("ax", "m/s^2"), ("exx", "(1)"), ("pressure", "(Pa")):
        if c in s.columns and unit not in units.get(c, ""):
            fails.append(f"{name}: no '# column {c}: ... {unit}' comment (has {sorted(units)})")
    if "ax" in s:
        dt = np.diff(s.t)
        for v, a in (("vx", "ax"), ("vy", "ay")):
            dv = np.diff(s[v])
            trap = 0.5 * dt * (s[a][1:] + s[a][:-1])
            if fourth_order:  # Euler-Maclaurin: the trapezoid's dt^2 / 12 end correction
                h, x = dt[0], s[a]  # a' by the fourth-order central difference (every step)
                da = (x[:-4] - 8.0 * x[1:-3] + 8.0 * x[3:-1] - x[4:]) / (12.0 * h)
                trap = trap[2:-2] - h ** 2 / 12.0 * np.diff(da)
                dv = dv[2:-2]
            err = np.abs(dv - trap).max() / np.abs(dv).max()
            worst_a = max(worst_a, err)
    if "pressure" in s and "exx" in s:
        k = float(re.search(r"K = lambda \+ 2 mu / 3 = ([0-9.eE+-]+) Pa", units["pressure"]).group(1))
        p = -k * (s["exx"] + s["eyy"])
        err = np.abs(s["pressure"] - p).max() / np.abs(s["pressure"]).max()
        worst_p = max(worst_p, err)
        if not np.abs(s["pressure"]).max() > 0:
            fails.append(f"{name}: pressure is zero throughout")
# Limits: with Verlet measured 3.4e-9 (HPM), 5.4e-9 (FDM), 6.5e-9 (FEM), the rounding of the
# CSV's 10 significant digits; the acceleration one step late would leave 0.18-0.33 (measured).
# The fourth-order scheme: MEASURED4 (without the end correction 8.1e-3, with a second-order
# v 4.0e-2).
if not worst_a < (1e-3 if fourth_order else 5e-8):
    fails.append(f"acceleration: trapezoidal rule residual {worst_a:.3g} of the largest dv")
# Measured 4.8e-10 to 6.8e-10: the CSV's rounding of exx and eyy.
if not worst_p < 5e-9:
    fails.append(f"pressure differs from -K (exx + eyy) by {worst_p:.3g} of its peak")
print(f"{out} ({method}): {len(traces)} receivers; acceleration vs dv/dt residual {worst_a:.2g}, "
      f"pressure vs -K div u {worst_p:.2g}")
if fails:
    print("check_receiver_quantities: FAIL:\n  " + "\n  ".join(fails), file=sys.stderr)
    sys.exit(1)
