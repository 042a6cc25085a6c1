#!/usr/bin/env python3
"""Writes hill.csv: the Gaussian hill y = 700 + 30 exp(-((x - 500)/80)^2) m of the peer
comparison (docs/performance.md, "Rayleigh waves behind a hill"), every 1 m from x = -300 to
1300 m, as a profile with distance = x + 300 m (0 ... 1600 m)."""
import math
import sys

out = sys.argv[1] if len(sys.argv) > 1 else "hill.csv"
with open(out, "w") as f:
    f.write("distance,elevation\n")
    for k in range(1601):
        x = k - 300.0
        f.write(f"{k:.1f},{700.0 + 30.0 * math.exp(-((x - 500.0) / 80.0) ** 2):.6f}\n")
