"""Readers for the files hpmseis writes: seismograms, snapshot series and summaries.

One module for the project's own Python scripts (bench/, samples/, tests/python) and for users:

    import sys; sys.path.insert(0, "scripts")     # or copy this file next to your script
    import hpmseis_io as hio
    s = hio.read_seismogram("out/run/seismograms/R1.csv")
    s.t, s["vy"], s.columns, s.header["receiver"], s.position("used_position_m")
    summary = hio.read_summary("out/run")         # summary.json (a run's, or particlize's)
    for t, path in hio.read_series("out/run/snapshots/particles.pvd"):
        mesh = hio.read_snapshot(path)           # a meshio.Mesh: points, point_data, cells

A seismogram CSV is '#' comment lines ("# key: value"), one header line ("t,vx,vy,ux,uy", more
columns when the scene asks for receiver quantities), then one row per sample. Without this
module: pandas.read_csv(path, comment="#") or numpy.genfromtxt(path, delimiter=",",
comments="#", names=True).

Summaries and series need the standard library only; seismograms and tables need numpy,
read_snapshot meshio (Debian: python3-numpy, python3-meshio).
"""
import json
import os
import xml.etree.ElementTree as ET


class Seismogram:
    """One receiver's trace: the columns as float arrays, the comment lines as a header."""

    def __init__(self, path, header, comments, columns, data):
        self.path = path
        self.header = header        # {"receiver": "R1", "method": "hpm", ...} from "# key: value"
        self.comments = comments    # every comment line, without the leading "#"
        self.columns = columns      # ["t", "vx", "vy", "ux", "uy", ...]
        self.data = data            # n_samples x n_columns

    def __getitem__(self, name):
        if name not in self.columns:
            raise KeyError(f"{self.path}: no column '{name}' (has {', '.join(self.columns)})")
        return self.data[:, self.columns.index(name)]

    def __contains__(self, name):
        return name in self.columns

    def __len__(self):
        return len(self.data)

    @property
    def t(self):
        return self["t"]

    def position(self, key):
        """A "# key: x, y" comment as (x, y) in m, e.g. used_position_m, source_position_m."""
        value = self.header.get(key)
        if value is None:
            return None
        x, y = (float(v) for v in value.split(","))
        return x, y


def read_seismogram(path, min_samples=1):
    """Reads seismograms/NAME.csv (or an `hpmseis exact` trace). Raises ValueError for a file
    that is not one (no header line, rows of the wrong length, fewer than min_samples rows)."""
    return read_table(path, min_samples)


def read_table(path, min_samples=1):
    """Any of hpmseis's CSV files ('#' comments, a header line of column names, rows of
    numbers): seismograms, energy.csv, terrain profiles (distance,elevation)."""
    import numpy as np
    header, comments, columns, rows = {}, [], None, []
    with open(path) as f:
        for number, line in enumerate(f, 1):
            line = line.strip()
            if not line:
                continue
            if line.startswith("#"):
                text = line[1:].strip()
                comments.append(text)
                key, sep, value = text.partition(":")
                if sep and " " not in key.strip():
                    header.setdefault(key.strip(), value.strip())
                continue
            if columns is None:
                columns = [c.strip() for c in line.split(",")]
                continue
            values = line.split(",")
            if len(values) != len(columns):
                raise ValueError(f"{path}:{number}: {len(values)} values, the header has "
                                 f"{len(columns)} columns")
            rows.append([float(v) for v in values])
    if columns is None:
        raise ValueError(f"{path}: no header line (t,vx,vy,...)")
    if len(rows) < min_samples:
        raise ValueError(f"{path}: {len(rows)} rows of numbers, expected at least {min_samples}")
    data = np.array(rows, dtype=float).reshape(len(rows), len(columns))
    return Seismogram(path, header, comments, columns, data)


def read_seismograms(run_dir, time_dispersion_removed=False):
    """Every seismograms/NAME.csv of a run directory, by receiver name (the file name); with
    time_dispersion_removed, the NAME.tdc.csv files instead (output.remove_time_dispersion)."""
    d = os.path.join(run_dir, "seismograms")
    tail = ".tdc.csv" if time_dispersion_removed else ".csv"
    return {f[:-len(tail)]: read_seismogram(os.path.join(d, f))
            for f in sorted(os.listdir(d))
            if f.endswith(tail) and (time_dispersion_removed or not f.endswith(".tdc.csv"))}


def read_summary(path):
    """summary.json as a dict; `path` is the file or the directory holding it."""
    if os.path.isdir(path):
        path = os.path.join(path, "summary.json")
    with open(path) as f:
        return json.load(f)


SERIES_NAMES = ("particles", "grid", "mesh")  # HPM, FDM, FEM: snapshots/NAME.pvd


def series_path(run_dir):
    """The .pvd of a run directory (snapshots/particles.pvd, grid.pvd or mesh.pvd), or None."""
    for name in SERIES_NAMES:
        p = os.path.join(run_dir, "snapshots", name + ".pvd")
        if os.path.exists(p):
            return p
    return None


def read_series(pvd):
    """[(time in s, path of the snapshot file)] in the order the .pvd lists them."""
    root = ET.parse(pvd).getroot()
    base = os.path.dirname(pvd)
    return [(float(d.get("timestep")), os.path.join(base, d.get("file")))
            for d in root.findall("./Collection/DataSet")]


def read_snapshot(path):
    """One snapshot (.vtu) as a meshio.Mesh: points (n x 3, m), point_data arrays named with
    their units (velocity_m_per_s n x 3, ...), cells (vertex per particle, or quads)."""
    import meshio
    return meshio.read(path)


def read_energy(path):
    """energy.csv as {column: array} (t, kinetic, elastic, ..., balance; J per m)."""
    s = read_table(path)
    return {c: s[c] for c in s.columns}
