#!/usr/bin/python3
"""The P/S split of a snapshot: for an x-force in a full space at t = 0.1 s, the divergence of
the velocity must sit in the P ring and the curl in the S ring (div of the S part and curl of
the P part vanish identically). Reads the last snapshot of DIR/snapshots/*.pvd with meshio
(scripts/hpmseis_io.py) and checks that only the requested arrays were written.
  check_ps_split.py DIR SOURCE_X SOURCE_Y
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import hpmseis_io as hio  # noqa: E402

out, sx, sy = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
vp, vs, t0, f0 = 4000.0, 2310.0, 0.024, 50.0
t, path = hio.read_series(hio.series_path(out))[-1]
mesh = hio.read_snapshot(path)
names = sorted(mesh.point_data)
expected = sorted(["velocity_m_per_s", "divergence_velocity_1_per_s", "curl_velocity_1_per_s"])
assert names == expected, f"arrays {names}, expected only {expected}"
pts = mesh.points
div = mesh.point_data["divergence_velocity_1_per_s"]
curl = mesh.point_data["curl_velocity_1_per_s"]
r = np.hypot(pts[:, 0] - sx, pts[:, 1] - sy)
# Ricker support |t - t0 - r/c| < 1/f0 (amplitude below 3e-4 of the peak beyond).
half = 1.0 / f0
p_ring = np.abs(t - t0 - r / vp) < half
s_ring = np.abs(t - t0 - r / vs) < half
assert not (p_ring & s_ring).any(), "rings overlap: choose a later time"
def energy(f, mask):
    return float(np.sum(f[mask] ** 2))
div_p, div_s = energy(div, p_ring), energy(div, s_ring)
curl_p, curl_s = energy(curl, p_ring), energy(curl, s_ring)
print(f"{path}: t = {t:.4f} s, {len(r)} points")
print(f"  divergence: P ring {div_p:.4e}, S ring {div_s:.4e}  (S/P = {div_s / div_p:.2e})")
print(f"  curl:       S ring {curl_s:.4e}, P ring {curl_p:.4e}  (P/S = {curl_p / curl_s:.2e})")
# The rings hold nearly all of each field; the leak is discretisation error (measured 3e-5 to
# 2e-6 for the three methods at 9 points per S wavelength); a wrong derivative puts O(1) there.
limit = 1e-3
fail = []
if not div_s < limit * div_p: fail.append(f"divergence leaks into the S ring: {div_s / div_p:.3f} >= {limit}")
if not curl_p < limit * curl_s: fail.append(f"curl leaks into the P ring: {curl_p / curl_s:.3f} >= {limit}")
total_div, total_curl = float(np.sum(div ** 2)), float(np.sum(curl ** 2))
if not div_p > 0.99 * total_div: fail.append(f"only {div_p / total_div:.3f} of the divergence is in the P ring")
if not curl_s > 0.99 * total_curl: fail.append(f"only {curl_s / total_curl:.3f} of the curl is in the S ring")
print(f"  share of div in P ring {div_p / total_div:.4f}, of curl in S ring {curl_s / total_curl:.4f}")
if fail:
    sys.exit("FAIL: " + "; ".join(fail))
