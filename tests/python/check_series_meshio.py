#!/usr/bin/python3
"""Reads every snapshot a run wrote with readers outside hpmseis and checks it against the .pvd
and summary.json: each listed file loads completely, has summary.json's n_points points, the
velocity and displacement arrays as n x 3 and only finite values; FEM meshes have n_elements
quads, particle sets one vertex per particle.
  check_series_meshio.py OUTDIR [--killed]
Without --killed the run must have completed: the .pvd lists summary.json's snapshot count and
every snapshot file on disk, and no .tmp file is left. With --killed (the run was killed -9),
summary.json must say "running", the .pvd at least 2 files, and the only unlisted files allowed
are *.tmp (a write in progress) and the file after the last listed one (written, not yet listed).

Readers (Debian 12, /usr/bin/python3): meshio (python3-meshio 7.0.0, which calls itself 5.0.0)
reads .vtu, zlib or lzma compressed. It has no reader for .vtp or .vti at all (measured:
meshio.extension_to_filetypes has .vtk and .vtu only), and HPM's .vtp are LZ4-compressed anyway,
so .vtp (HPM particles) and .vti (FDM grid) are read with VTK 9.1's XML readers from
python3-vtk9 (vtkmodules), a client of the format independent of hpmseis's C++ writer code.
"""
import json
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np

SERIES = {"hpm": ("particles", ".vtp"), "fdm": ("grid", ".vti"), "fem": ("mesh", ".vtu")}
ARRAYS = ("velocity_m_per_s", "displacement_m")


def fail(message):
    print(f"check_series_meshio: FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def read_meshio(path):
    """(number of points, {array: values}, {cell type: count}) via meshio."""
    import meshio
    try:
        mesh = meshio.read(path)
    except Exception as e:  # meshio raises many types for a damaged file
        fail(f"{path}: meshio cannot read it: {type(e).__name__}: {e}")
    return len(mesh.points), dict(mesh.point_data), {c.type: len(c.data) for c in mesh.cells}


def read_vtk(path):
    """The same via VTK's XML readers; any VTK error (truncated file, bad data) is a failure."""
    from vtkmodules import vtkIOXML
    from vtkmodules.util.numpy_support import vtk_to_numpy
    reader = {".vtp": vtkIOXML.vtkXMLPolyDataReader, ".vti": vtkIOXML.vtkXMLImageDataReader,
              ".vtu": vtkIOXML.vtkXMLUnstructuredGridReader}[os.path.splitext(path)[1]]()
    errors = []
    reader.AddObserver("ErrorEvent", lambda obj, event: errors.append(event))
    reader.SetFileName(path)
    reader.Update()
    if errors:
        fail(f"{path}: VTK's {reader.GetClassName()} reported an error (truncated or damaged file)")
    data = reader.GetOutput()
    pd = data.GetPointData()
    arrays = {pd.GetArrayName(i): vtk_to_numpy(pd.GetArray(i)) for i in range(pd.GetNumberOfArrays())}
    cells = {"vertex": data.GetNumberOfVerts()} if path.endswith(".vtp") else {}
    return data.GetNumberOfPoints(), arrays, cells


def main():
    if len(sys.argv) not in (2, 3) or (len(sys.argv) == 3 and sys.argv[2] != "--killed"):
        fail("usage: check_series_meshio.py OUTDIR [--killed]")
    out, killed = sys.argv[1], len(sys.argv) == 3
    try:
        summary = json.load(open(f"{out}/summary.json"))
    except (OSError, ValueError) as e:
        fail(f"{out}/summary.json: not valid JSON: {e}")
    want_status = "running" if killed else "completed"
    if summary.get("status") != want_status:
        fail(f"summary.json: status {summary.get('status')!r}, expected {want_status!r}")
    method = summary["method"]
    name, ext = SERIES[method]
    n = summary["n_points"]
    snaps = f"{out}/snapshots"
    try:
        sets = ET.parse(f"{snaps}/{name}.pvd").getroot().findall("./Collection/DataSet")
    except (OSError, ET.ParseError) as e:
        fail(f"{snaps}/{name}.pvd: not a readable XML file: {e}")
    files = [d.get("file") for d in sets]
    times = [float(d.get("timestep")) for d in sets]
    if killed and len(files) < 2:
        fail(f"{name}.pvd lists {len(files)} files, the kill came after at least 2")
    if not killed and len(files) != summary["snapshots"]:
        fail(f"{name}.pvd lists {len(files)} files, summary.json says {summary['snapshots']} snapshots")
    if files != [f"{name}_{k:06d}{ext}" for k in range(len(files))]:
        fail(f"{name}.pvd lists {files}, expected {name}_000000{ext} ... in order")
    if any(b <= a for a, b in zip(times, times[1:])):
        fail(f"{name}.pvd: the times do not increase: {times}")
    on_disk = set(os.listdir(snaps)) - {f"{name}.pvd"}
    unlisted = sorted(on_disk - set(files))
    allowed = {f"{name}_{len(files):06d}{ext}"} if killed else set()
    extra = [f for f in unlisted if f not in allowed and not (killed and f.endswith(".tmp"))]
    if extra:
        fail(f"files on disk that {name}.pvd does not list: {extra}")

    for f in files:
        path = f"{snaps}/{f}"
        got_n, arrays, cells = read_meshio(path) if ext == ".vtu" else read_vtk(path)
        if got_n != n:
            fail(f"{path}: {got_n} points, summary.json n_points = {n}")
        for a in ARRAYS:
            if a not in arrays:
                fail(f"{path}: no point array {a} (has {sorted(arrays)})")
            if arrays[a].shape != (n, 3):
                fail(f"{path}: {a} has shape {arrays[a].shape}, expected ({n}, 3)")
            if not np.isfinite(arrays[a]).all():
                fail(f"{path}: {a} has non-finite values")
        if ext == ".vtu" and cells != {"quad": summary["n_elements"]}:
            fail(f"{path}: cells {cells}, expected {summary['n_elements']} quads")
        if ext == ".vtp" and cells["vertex"] != n:
            fail(f"{path}: {cells['vertex']} vertices, expected one per particle ({n})")
    reader = "meshio" if ext == ".vtu" else "VTK 9.1 vtkmodules"
    peak = np.abs(arrays["velocity_m_per_s"]).max()
    note = f"; also on disk: {', '.join(unlisted)}" if unlisted else ""
    print(f"{out}: {method}, {len(files)} {ext} files read with {reader}, {n} points each, "
          f"t = {times[0]:g} .. {times[-1]:g} s, last peak |v| = {peak:.3g} m/s{note}")


main()
