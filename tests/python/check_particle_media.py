#!/usr/bin/python3
"""`hpmseis particlize` shows the medium of every particle: particles.vtu (read with meshio)
carries vp_m_per_s, vs_m_per_s and rho_kg_per_m3, and for a gridded model they are the
bilinear interpolation of the model file at each particle, computed here independently.
  check_particle_media.py OUTDIR MODEL.txt
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import hpmseis_io as hio  # noqa: E402

out, model = sys.argv[1], sys.argv[2]
mesh = hio.read_snapshot(os.path.join(out, "particles.vtu"))
n = hio.read_summary(f"{out}/particlize.json")["n_particles"]
for name in ("vp_m_per_s", "vs_m_per_s", "rho_kg_per_m3"):
    assert name in mesh.point_data, f"particles.vtu has no {name}: {sorted(mesh.point_data)}"
    assert mesh.point_data[name].shape == (n,), (name, mesh.point_data[name].shape)

# The model: rows x y vp vs rho on a regular grid.
rows = np.loadtxt(model, comments="#", delimiter=None)
xs, ys = np.unique(rows[:, 0]), np.unique(rows[:, 1])
grid = {name: np.full((len(ys), len(xs)), np.nan) for name in ("vp", "vs", "rho")}
ix, iy = np.searchsorted(xs, rows[:, 0]), np.searchsorted(ys, rows[:, 1])
for k, name in enumerate(("vp", "vs", "rho")):
    grid[name][iy, ix] = rows[:, 2 + k]
assert all(np.isfinite(g).all() for g in grid.values()), "the model does not fill its grid"


def bilinear(g, x, y):
    i = min(max(np.searchsorted(xs, x) - 1, 0), len(xs) - 2)
    j = min(max(np.searchsorted(ys, y) - 1, 0), len(ys) - 2)
    a, b = (x - xs[i]) / (xs[i + 1] - xs[i]), (y - ys[j]) / (ys[j + 1] - ys[j])
    return ((1 - a) * (1 - b) * g[j, i] + a * (1 - b) * g[j, i + 1] +
            (1 - a) * b * g[j + 1, i] + a * b * g[j + 1, i + 1])


rng = np.random.default_rng(17)
picked = rng.choice(n, size=200, replace=False)
worst = 0.0
for k in picked:
    x, y = mesh.points[k, 0], mesh.points[k, 1]
    for name, array in (("vp", "vp_m_per_s"), ("vs", "vs_m_per_s"), ("rho", "rho_kg_per_m3")):
        want, got = bilinear(grid[name], x, y), mesh.point_data[array][k]
        err = abs(got - want) / want
        worst = max(worst, err)
        assert err < 2e-14, f"particle {k} at ({x}, {y}): {array} {got}, the model's bilinear value {want}"
vs = mesh.point_data["vs_m_per_s"]
# The model is not uniform and the file shows it: the particles span the model's vs range.
assert vs.min() < 0.5 * vs.max(), (vs.min(), vs.max())
print(f"{out}/particles.vtu: {n} particles; vp, vs, rho at {len(picked)} particles match the "
      f"model's bilinear interpolation (largest relative difference {worst:.2g}); "
      f"vs {vs.min():.0f} .. {vs.max():.0f} m/s")
