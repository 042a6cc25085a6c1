#!/usr/bin/env python3
"""Writes hill.csv: the free surface of case (c) (hill.toml) of the time-against-error study.

A Gaussian hill, 30 m high and 80 m wide, on flat ground:

    y(x) = 30 exp(-((x - 450) / 40)^2) m,   x = 0 .. 900 m, sampled every 0.5 m.

"80 m wide" is the 1/e full width: y falls to 30/e = 11.0 m at x = 450 -+ 40 m (the full width
at half maximum is 2 * 40 * sqrt(ln 2) = 66.6 m). Between the samples the domain is the
straight-line interpolation of these points (the default `interpolation = "linear"`); at 0.5 m
that polyline is within 1.2 mm of the Gaussian (h^2/8 max|y''|), far below every spacing of the
study, and all three methods (HPM, FEM, and the FEM reference) see the same polyline. At the
source (x = 300) and the receiver (x = 600) the ground is flat to 3e-5 m.

Run: /usr/bin/python3 bench/time_vs_error/make_hill.py   (hill.csv is committed as well)
"""
import math
import pathlib

HEIGHT, CENTRE, HALF_WIDTH = 30.0, 450.0, 40.0   # m; 1/e full width = 2 * HALF_WIDTH = 80 m
X_END, STEP = 900.0, 0.5                         # m

out = pathlib.Path(__file__).with_name("hill.csv")
n = int(round(X_END / STEP))
with out.open("w") as f:
    f.write("# Gaussian hill of bench/time_vs_error/hill.toml (written by make_hill.py)\n")
    f.write("# y = 30 exp(-((x - 450)/40)^2) m (30 m high, 80 m 1/e full width), "
            "x = 0..900 m every 0.5 m\n")
    f.write("distance,elevation\n")
    for k in range(n + 1):
        x = STEP * k
        f.write(f"{x:g},{HEIGHT * math.exp(-((x - CENTRE) / HALF_WIDTH) ** 2):.6f}\n")
