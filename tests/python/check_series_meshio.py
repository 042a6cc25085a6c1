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

Every file is read with Debian 12's meshio (python3-meshio 7.0.0, which calls itself 5.0.0,
through scripts/hpmseis_io.py), a reader independent of VTK: it reads .vtu with zlib or lzma
compression only (no .vtp, no .vti, no LZ4), which is what the series are. Cells: one vertex per
particle (HPM), (nx - 1) (ny - 1) quads on the grid (FDM), n_elements quads (FEM).
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import hpmseis_io as hio  # noqa: E402

SERIES = {"hpm": "particles", "fdm": "grid", "fem": "mesh"}
ARRAYS = ("velocity_m_per_s", "displacement_m")


def fail(message):
    print(f"check_series_meshio: FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def read_meshio(path):
    """(number of points, {array: values}, {cell type: count}) via meshio."""
    try:
        mesh = hio.read_snapshot(path)
    except Exception as e:  # meshio raises many types for a damaged file
        fail(f"{path}: meshio cannot read it: {type(e).__name__}: {e}")
    cells = {}
    for c in mesh.cells:
        cells[c.type] = cells.get(c.type, 0) + len(c.data)
    return len(mesh.points), dict(mesh.point_data), cells


def expected_cells(summary):
    method, n = summary["method"], summary["n_points"]
    if method == "hpm":
        return {"vertex": n}
    if method == "fdm":
        return {"quad": summary["fdm"]["nx"] * summary["fdm"]["ny"]}
    return {"quad": summary["n_elements"]}


def main():
    if len(sys.argv) not in (2, 3) or (len(sys.argv) == 3 and sys.argv[2] != "--killed"):
        fail("usage: check_series_meshio.py OUTDIR [--killed]")
    out, killed = sys.argv[1], len(sys.argv) == 3
    try:
        summary = hio.read_summary(out)
    except (OSError, ValueError) as e:
        fail(f"{out}/summary.json: not valid JSON: {e}")
    want_status = "running" if killed else "completed"
    if summary.get("status") != want_status:
        fail(f"summary.json: status {summary.get('status')!r}, expected {want_status!r}")
    method = summary["method"]
    name, ext = SERIES[method], ".vtu"
    n = summary["n_points"]
    snaps = f"{out}/snapshots"
    try:
        series = hio.read_series(f"{snaps}/{name}.pvd")
    except (OSError, SyntaxError) as e:  # ET.ParseError is a SyntaxError
        fail(f"{snaps}/{name}.pvd: not a readable XML file: {e}")
    files = [os.path.basename(p) for _, p in series]
    times = [t for t, _ in series]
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
        got_n, arrays, cells = read_meshio(path)
        if got_n != n:
            fail(f"{path}: {got_n} points, summary.json n_points = {n}")
        for a in ARRAYS:
            if a not in arrays:
                fail(f"{path}: no point array {a} (has {sorted(arrays)})")
            if arrays[a].shape != (n, 3):
                fail(f"{path}: {a} has shape {arrays[a].shape}, expected ({n}, 3)")
            if not np.isfinite(arrays[a]).all():
                fail(f"{path}: {a} has non-finite values")
        if cells != expected_cells(summary):
            fail(f"{path}: cells {cells}, expected {expected_cells(summary)}")
    reader = "meshio"
    peak = np.abs(arrays["velocity_m_per_s"]).max()
    note = f"; also on disk: {', '.join(unlisted)}" if unlisted else ""
    print(f"{out}: {method}, {len(files)} {ext} files read with {reader}, {n} points each, "
          f"t = {times[0]:g} .. {times[-1]:g} s, last peak |v| = {peak:.3g} m/s{note}")


main()
