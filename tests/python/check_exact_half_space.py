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
fails = []
if abs(t[k] - t_rayleigh) > 1.5e-3:
    fails.append(f"peak |vy| at {t[k]:.4f} s, expected the Rayleigh wave at {t_rayleigh:.4f} s")
window = np.abs(t - t_rayleigh) < 1.5 / f0
# vx of the Rayleigh pulse is the Hilbert transform of vy times H/V, and the Hilbert transform
# keeps the L2 norm, so H/V is the ratio of the components' norms in the window.
hv = np.sqrt(np.sum(vx[window] ** 2) / np.sum(vy[window] ** 2))
if not 0.66 < hv < 0.70:
    fails.append(f"H/V of the Rayleigh pulse {hv:.3f}, expected about 0.681")
print(f"Rayleigh peak at {t[k]:.4f} s (expected {t_rayleigh:.4f} s), H/V of the pulse {hv:.3f}")
if fails:
    print("FAIL: " + "; ".join(fails))
    sys.exit(1)
