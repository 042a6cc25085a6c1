#!/usr/bin/env python3
"""Writes hill.csv: the non-flat free surface of samples/paper_fig7.toml.

The paper's Fig. 7 topography is only drawn, not specified (samples/paper/README.md), so this is a
stand-in of the same kind: flat ground with a smooth hill, y = 50 exp(-((x - 700)/80)^2) m,
sampled every 2 m over 0..1400 m. Run: python3 samples/paper_fig7/make_hill.py
"""
import math
import pathlib

out = pathlib.Path(__file__).with_name("hill.csv")
with out.open("w") as f:
    f.write("# synthetic Gaussian hill for the paper's Fig. 7 experiment (see make_hill.py)\n")
    f.write("# y = 50 exp(-((x - 700)/80)^2) m, x = 0..1400 m every 2 m\n")
    f.write("distance,elevation\n")
    for k in range(701):
        x = 2.0 * k
        f.write(f"{x:g},{50.0 * math.exp(-((x - 700.0) / 80.0) ** 2):.6f}\n")
