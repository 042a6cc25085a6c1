#!/usr/bin/python3
"""Reads particles.vtu (written by `hpmseis particlize`) with meshio, outside VTK, and checks
it against particlize.json: point count, the arrays and their sizes, the sum of volumes, the
material counts and the number of free-surface particles.
  check_particles_meshio.py OUTDIR
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import hpmseis_io as hio  # noqa: E402

out = sys.argv[1]
summary = hio.read_summary(f"{out}/particlize.json")
mesh = hio.read_snapshot(f"{out}/particles.vtu")  # meshio
n = summary["n_particles"]
assert mesh.points.shape == (n, 3), (mesh.points.shape, n)
assert sum(len(c.data) for c in mesh.cells if c.type == "vertex") == n, "one vertex cell per particle"
for name in ["material_index", "vp_m_per_s", "vs_m_per_s", "rho_kg_per_m3", "volume_m2", "neighbours", "free_surface", "surface_distance_m",
             "surface_normal", "cond_A"]:
    assert name in mesh.point_data, f"missing array {name}: {sorted(mesh.point_data)}"
    assert len(mesh.point_data[name]) == n, name
vol = mesh.point_data["volume_m2"]
assert abs(vol.sum() - summary["total_volume"]) <= 1e-9 * summary["total_volume"], (vol.sum(), summary["total_volume"])
assert (vol > 0).all()
mat = mesh.point_data["material_index"].astype(int)
for k, (name, count) in enumerate(summary["particles_per_material"].items()):
    assert (mat == k).sum() == count, (name, (mat == k).sum(), count)
assert int(mesh.point_data["free_surface"].sum()) == summary["n_free_surface"]
surface = mesh.point_data["free_surface"] > 0
normals = mesh.point_data["surface_normal"][surface]
assert np.allclose(np.linalg.norm(normals[:, :2], axis=1), 1.0), "unit normals on the surface"
assert mesh.point_data["cond_A"].max() <= summary["max_condition_number"] * (1 + 1e-12)
print(f"meshio read {out}/particles.vtu: {n} particles, {len(mesh.point_data)} arrays, "
      f"volumes sum to {vol.sum():.6f} m^2, {surface.sum()} on the free surface")
