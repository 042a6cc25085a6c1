#!/bin/sh
# One scene, three methods: hpm, fdm and fem write the same output layout (seismogram CSV with
# the same header, summary.json with the method, a ParaView series of .vtu files that meshio
# reads, listing every file at its physical time), and `hpmseis compare` reads any pair.
# The small scene (f0 100 Hz, h = 1 m: 9 points per S wavelength) is coarse, so the methods
# are only required to agree in the body-wave window to 15 % (measured 3-9 %); the accuracy of each method is
# measured in the verification tests.
set -eu
exe=$1; scene=$2; work=$3; python=$4
rm -rf "$work"; mkdir -p "$work"
for m in hpm fdm fem; do
  "$exe" run "$scene" --method $m --out "$work/$m" -q --set output.snapshot_interval=0.01
done
"$python" - "$work" <<'PY'
import json, os, sys, xml.etree.ElementTree as ET
import re
import meshio
import numpy as np
w = sys.argv[1]

def xml_header(path):
    """The XML text before VTK's appended binary block, and the whole file."""
    data = open(path, "rb").read()
    return data.split(b"<AppendedData")[0].decode(), data
series = {"hpm": ("particles", "vertex"), "fdm": ("grid", "quad"), "fem": ("mesh", "quad")}
header = None
for m, (name, cell) in series.items():
    s = json.load(open(f"{w}/{m}/summary.json"))
    assert s["method"] == m and s["status"] == "completed", (m, s["method"], s["status"])
    lines = [l for l in open(f"{w}/{m}/seismograms/A.csv") if not l.startswith("#")]
    assert header is None or lines[0] == header, (m, lines[0])
    header = lines[0]
    comments = [l for l in open(f"{w}/{m}/seismograms/A.csv") if l.startswith("#")]
    assert any(l.strip() == f"# method: {m}" for l in comments), comments
    pvd = ET.parse(f"{w}/{m}/snapshots/{name}.pvd").getroot()
    sets = pvd.findall("./Collection/DataSet")
    # Every 0.01 s rounded to whole steps: t = k * round(0.01 / dt) * dt up to 0.03 s.
    every = round(0.01 / s["dt"]) * s["dt"]
    times = [float(d.get("timestep")) for d in sets]
    assert len(sets) == s["snapshots"] == int(0.03 / every + 1e-9) + 1, (m, len(sets), s["snapshots"])
    assert all(abs(t - k * every) < 1e-9 for k, t in enumerate(times)), (m, times)
    for d in sets:
        f = d.get("file")
        assert f.endswith(".vtu"), f
        path = f"{w}/{m}/snapshots/{f}"
        head, data = xml_header(path)
        names = set(re.findall(r'DataArray type="Float64" Name="([^"]+)"', head))
        assert {"velocity_m_per_s", "displacement_m"} <= names, (path, names)
        assert data.rstrip().endswith(b"</VTKFile>"), path  # complete, not cut off
        mesh = meshio.read(path)
        assert len(mesh.points) == s["n_points"], (m, len(mesh.points), s["n_points"])
        assert list(mesh.cells_dict) == [cell], (m, list(mesh.cells_dict))
        v = mesh.point_data["velocity_m_per_s"]
    assert abs(v).max() > 0, (m, "the last snapshot holds no wave")
    print(f"{m}: {len(sets)} snapshots .vtu ({cell} cells), {s['n_points']} {s['points']}")
# The grid series: the grid's nodes, origin and spacing; one quad per grid cell.
s = json.load(open(f"{w}/fdm/summary.json"))
mesh = meshio.read(f"{w}/fdm/snapshots/grid_000002.vtu")
nx, ny, h = s["fdm"]["nx"], s["fdm"]["ny"], s["fdm"]["spacing"]
assert len(mesh.cells_dict["quad"]) == nx * ny, (len(mesh.cells_dict["quad"]), nx, ny)
x, y = mesh.points[:, 0], mesh.points[:, 1]
assert (x.min(), x.max(), y.min(), y.max()) == (0.0, nx * h, -200.0, -200.0 + ny * h), (x.min(), y.min())
q = mesh.cells_dict["quad"][nx + 1]  # cell (1, 1): corners counter-clockwise, one spacing apart
assert np.allclose(x[q] - x[q[0]], [0, h, h, 0]) and np.allclose(y[q] - y[q[0]], [0, 0, h, h]), mesh.points[q]
PY
# Any pair compares (body waves at receiver A, before any edge reflection).
for pair in "hpm fdm" "fem fdm" "hpm fem"; do
  set -- $pair
  "$exe" compare "$work/$1/seismograms/A.csv" "$work/$2/seismograms/A.csv" --window 0.005,0.03 --json > "$work/$1_$2.json"
  "$python" - "$work/$1_$2.json" "$1" "$2" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
for c in ("vx", "vy"):
    m = r[c]["relative_l2"]
    print(f"{sys.argv[2]} vs {sys.argv[3]} {c}: relative L2 {m:.4f}")
    assert m < 0.15, (sys.argv[2], sys.argv[3], c, m)
PY
done
