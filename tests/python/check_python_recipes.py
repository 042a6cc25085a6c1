#!/usr/bin/python3
"""The Python lines docs/postproc.md gives for reading a seismogram CSV (pandas with
comment="#", numpy on the lines without '#') read what scripts/hpmseis_io.py reads: the same
columns and values, for every seismogram of a run.
  check_python_recipes.py RUN_DIR
"""
import glob
import os
import sys

import numpy as np
import pandas as pd

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import hpmseis_io as hio  # noqa: E402

files = sorted(glob.glob(os.path.join(sys.argv[1], "seismograms", "*.csv")))
assert files, f"no seismograms in {sys.argv[1]}"
for f in files:
    ref = hio.read_seismogram(f)
    s = pd.read_csv(f, comment="#")
    d = np.loadtxt((l for l in open(f) if l[0] != "#"), delimiter=",", skiprows=1)
    a = np.genfromtxt((l for l in open(f) if l[0] != "#"), delimiter=",", names=True)
    assert list(s.columns) == ref.columns, (f, list(s.columns), ref.columns)
    assert list(a.dtype.names) == ref.columns, (f, a.dtype.names)
    assert d.shape == ref.data.shape, (f, d.shape, ref.data.shape)
    for k, c in enumerate(ref.columns):
        # pandas' default float parser may differ from strtod in the last bit (measured: 2e-16).
        assert np.allclose(s[c].to_numpy(), ref[c], rtol=4e-16, atol=0), (f, c, "pandas")
        assert np.array_equal(d[:, k], ref[c]), (f, c, "loadtxt")
        assert np.array_equal(a[c], ref[c]), (f, c, "genfromtxt")
print(f"{len(files)} seismograms: pandas, numpy.loadtxt and numpy.genfromtxt read the columns "
      f"{', '.join(ref.columns)} as hpmseis_io does")
