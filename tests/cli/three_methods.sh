#!/bin/sh
# One scene, three methods: hpm, fdm and fem write the same output layout (seismogram CSV with
# the same header, summary.json with the method, a ParaView series of their own file type that
# meshio reads, listing every file at its physical time), and `hpmseis compare` reads any pair.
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
w = sys.argv[1]

def xml_header(path):
    """The XML text before VTK's appended binary block, and the whole file."""
    data = open(path, "rb").read()
    return data.split(b"<AppendedData")[0].decode(), data
series = {"hpm": ("particles", ".vtp"), "fdm": ("grid", ".vti"), "fem": ("mesh", ".vtu")}
header = None
for m, (name, ext) in series.items():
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
        assert f.endswith(ext), f
        path = f"{w}/{m}/snapshots/{f}"
        head, data = xml_header(path)
        names = set(re.findall(r'DataArray type="Float64" Name="([^"]+)"', head))
        assert {"velocity_m_per_s", "displacement_m"} <= names, (path, names)
        assert data.rstrip().endswith(b"</VTKFile>"), path  # complete, not cut off
        if ext == ".vtp":
            assert int(re.search(r'NumberOfPoints="(\d+)"', head).group(1)) == s["n_points"], path
        if ext == ".vtu":  # meshio reads .vtu (not .vtp or .vti)
            mesh = meshio.read(path)
            assert len(mesh.points) == s["n_points"], (m, len(mesh.points), s["n_points"])
            assert "quad" in mesh.cells_dict, mesh.cells_dict.keys()
            v = mesh.point_data["velocity_m_per_s"]
    print(f"{m}: {len(sets)} snapshots {ext}, {s['n_points']} {s['points']}")
assert abs(v).max() > 0  # the last FEM snapshot holds the wave
# The grid series: vtkImageData with the grid's extent and both arrays.
s = json.load(open(f"{w}/fdm/summary.json"))
head, _ = xml_header(f"{w}/fdm/snapshots/grid_000002.vti")
ext = [int(x) for x in re.search(r'WholeExtent="([^"]+)"', head).group(1).split()]
assert ext == [0, s["fdm"]["nx"], 0, s["fdm"]["ny"], 0, 0], ext
origin = [float(x) for x in re.search(r'Origin="([^"]+)"', head).group(1).split()]
spacing = [float(x) for x in re.search(r'Spacing="([^"]+)"', head).group(1).split()]
assert origin[:2] == [0.0, -200.0] and spacing[:2] == [s["fdm"]["spacing"]] * 2, (origin, spacing)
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
