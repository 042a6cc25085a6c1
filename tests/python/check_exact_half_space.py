"""`hpmseis exact --half-space` writes Lamb's problem, not the full-space solution.

The scene (tests/cli/scenes/lamb_rayleigh.toml) has a vertical 30 Hz force on the surface and a
surface receiver 250 m away. On the surface of a Poisson solid the Rayleigh wave dominates:
the peak of |vy| arrives at x / c_R + t0 (c_R = 0.91937 vs = 2123.74 m/s) and the horizontal to
vertical amplitude ratio of the pulse is 0.681 (Viktorov 1967). The full-space answer has
neither (its largest pulse is the S wave at x / vs + t0, 9 ms earlier, with vx = 0 on this
axis)."""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import hpmseis_io as hio  # noqa: E402

s = hio.read_seismogram(sys.argv[1])
t, vx, vy = s.t, s["vx"], s["vy"]
vs, f0, x = 2310.0, 30.0, 250.0
t_rayleigh = x / (0.91937 * vs) + 1.2 / f0
k = int(np.argmax(np.abs(vy)))
# The peak between samples (a parabola through the largest |vy| and its neighbours).
y0, y1, y2 = np.abs(vy[k - 1:k + 2])
t_peak = t[k] + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2) * (t[1] - t[0])
window = np.abs(t - t_rayleigh) < 1.5 / f0
# vx of the Rayleigh pulse is the Hilbert transform of vy times H/V, and the Hilbert transform
# keeps the L2 norm, so H/V is the ratio of the components' norms in the window.
hv = np.sqrt(np.sum(vx[window] ** 2) / np.sum(vy[window] ** 2))
# Recorded (docs/verification.md): the peak 0.066 ms after x / c_R + t0 (the pulse of a surface
# force is not exactly the Ricker's shape) and H/V 0.6846 in the window (Viktorov's 0.681 is the
# ratio of the amplitudes, not of windowed norms). Bounds: 0.02 ms and 0.002, where the
# full-space solution would peak 9 ms earlier with H/V = 0.
recorded_delay, recorded_hv = 0.066e-3, 0.6846
fails = []
if abs(t_peak - t_rayleigh - recorded_delay) > 0.02e-3:
    fails.append(f"peak |vy| at {t_peak:.6f} s, {1e3 * (t_peak - t_rayleigh):.4f} ms after "
                 f"x / c_R + t0 = {t_rayleigh:.6f} s; recorded {1e3 * recorded_delay:.3f} ms")
if abs(hv - recorded_hv) > 0.002:
    fails.append(f"H/V of the Rayleigh pulse {hv:.4f}, recorded {recorded_hv}")
print(f"Rayleigh peak at {t_peak:.6f} s ({1e3 * (t_peak - t_rayleigh):+.4f} ms from x / c_R + t0 = "
      f"{t_rayleigh:.6f} s), H/V of the pulse {hv:.4f}")
if fails:
    print("FAIL: " + "; ".join(fails))
    sys.exit(1)
