#!/usr/bin/python3
"""The SU and SAC files of a real run (output.seismogram_formats = ["csv", "su", "sac"]) hold the
same seismograms as its CSV files: read with the independent numpy/struct reader's layouts
(read_su_sac.py), compared with the CSV samples (SAC exactly to float32; SU after its
whole-microsecond resampling, against a cubic spline of the CSV at the SU times).
  check_run_su_sac.py RUN_DIR
"""
import os
import struct
import sys

import numpy as np
from scipy.interpolate import CubicSpline

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from read_su_sac import SAC_FLOATS, SAC_HEADER_BYTES, SAC_INTS, SAC_TEXT, SU_HEADER_BYTES, SU_WORDS  # noqa: E402
import hpmseis_io as hio  # noqa: E402

run = sys.argv[1]
seismograms = hio.read_seismograms(run)
csv = {name: s.data for name, s in seismograms.items()}  # columns t, vx, vy, ux, uy
assert csv, "no CSV seismograms"
names = sorted(csv)
checked = 0
for comp_index, comp in enumerate(["vx", "vy", "ux", "uy"], start=1):
    data = open(f"{run}/seismograms/{comp}.su", "rb").read()
    ns = struct.unpack_from("<H", data, SU_WORDS["ns"][0])[0]
    dt_us = struct.unpack_from("<H", data, SU_WORDS["dt"][0])[0]
    trace_bytes = SU_HEADER_BYTES + 4 * ns
    assert len(data) == len(names) * trace_bytes, (comp, len(data), trace_bytes)
    for k in range(len(names)):
        start = k * trace_bytes
        assert struct.unpack_from("<i", data, start + SU_WORDS["tracl"][0])[0] == k + 1
        got = np.frombuffer(data, "<f4", ns, start + SU_HEADER_BYTES).astype(float)
        t = np.arange(ns) * dt_us * 1e-6
        # The receivers are in scene order in the SU file; find this trace's CSV by its gx.
        gx = struct.unpack_from("<i", data, start + SU_WORDS["gx"][0])[0] / 1000.0
        gy = struct.unpack_from("<i", data, start + SU_WORDS["gy"][0])[0] / 1000.0
        ref = None
        for n in names:
            ux, uy = seismograms[n].position("used_position_m")
            if abs(ux - gx) < 1e-3 and abs(uy - gy) < 1e-3:
                ref = csv[n]
        assert ref is not None, f"no CSV at ({gx}, {gy})"
        exact = CubicSpline(ref[:, 0], ref[:, comp_index])(t)
        scale = np.max(np.abs(exact))
        err = np.max(np.abs(got - exact)) / scale if scale > 0 else np.max(np.abs(got))
        # Both are O(dt^4) interpolants of the same samples: they differ by far less than this.
        assert err < 1e-4, (comp, k, err)
        checked += 1
    for n in names:
        sac = open(f"{run}/seismograms/{n}.{comp}.sac", "rb").read()
        words = {}
        for w, key in enumerate(SAC_FLOATS):
            words[key] = struct.unpack_from("<f", sac, 4 * w)[0]
        for w, key in enumerate(SAC_INTS):
            words[key] = struct.unpack_from("<i", sac, 4 * (70 + w))[0]
        npts, delta = words["npts"], words["delta"]
        assert words["nvhdr"] == 6 and npts == len(csv[n]), (n, comp, npts, len(csv[n]))
        assert abs(delta - (csv[n][1, 0] - csv[n][0, 0])) < 1e-6 * delta + 1e-12, (delta,)
        text, off = {}, SAC_HEADER_BYTES - 192
        for key, size in SAC_TEXT:
            text[key] = sac[off:off + size].decode().strip()
            off += size
        assert text["kstnm"] == n[:8] and text["kcmpnm"] == comp.upper(), (text["kstnm"], text["kcmpnm"])
        got = np.frombuffer(sac, "<f4", npts, SAC_HEADER_BYTES).astype(float)
        # float32 of the run's doubles against the CSV's 10 digits: equal to float32 rounding.
        want = csv[n][:, comp_index]
        assert np.max(np.abs(got - want)) <= 1.2e-7 * np.max(np.abs(want)), (n, comp)
        checked += 1
print(f"{run}: {checked} SU traces and SAC files agree with the CSV seismograms")
