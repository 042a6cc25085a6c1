"""Loads a ParaView time series (.pvd) the way a user does, with paraview.simple under pvbatch,
and checks it; run it through run_pvbatch.sh (which finds pvbatch and an X server).
  pvbatch pvbatch_series.py SERIES.pvd --steps N [--times T0,T1,... [--time-tol DT]]
      [--array velocity_m_per_s] [--component Y] [--points N] [--nonzero] [--peak LO,HI]
      [--screenshot OUT.png [--size 640x480]]
Checks: the reader sees N time steps at the .pvd's timestep values (and at --times, within
--time-tol); every step loads (same point count, --points if given) with the array present and
all its values finite; at the last step the component's range is finite and, with --nonzero,
not zero, and with --peak, its largest magnitude lies in [LO, HI]. --screenshot saves the last
step coloured by the component and reads the PNG back: the requested size, more than one colour. Exits non-zero with a message on the first failure.
"""
import argparse
import math
import os
import struct
import sys
import xml.etree.ElementTree as ET

from paraview import simple
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkDataObject
from vtkmodules.vtkIOImage import vtkPNGReader
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import hpmseis_io as hio  # noqa: E402  the project's reader of .pvd series

COMPONENTS = {"X": 0, "Y": 1, "Z": 2, "Magnitude": -1}


def fail(message):
    print(f"pvbatch_series: FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("pvd")
    p.add_argument("--steps", type=int, required=True, help="expected number of time steps")
    p.add_argument("--times", help="expected times, comma-separated (s)")
    p.add_argument("--time-tol", type=float, default=1e-9, help="tolerance for --times (s)")
    p.add_argument("--array", default="velocity_m_per_s")
    p.add_argument("--component", default="Y", choices=sorted(COMPONENTS))
    p.add_argument("--points", type=int, help="expected number of points")
    p.add_argument("--nonzero", action="store_true", help="the last step's component is not all 0")
    p.add_argument("--peak", help="LO,HI: bounds of the last step's max |component|")
    p.add_argument("--screenshot", help="PNG to write")
    p.add_argument("--size", default="640x480", help="screenshot size WxH")
    return p.parse_args()


def pvd_times(path):
    try:
        return [t for t, _ in hio.read_series(path)]
    except (OSError, ET.ParseError) as e:
        fail(f"{path}: not a readable XML file: {e}")


def datasets(data):
    """The leaf datasets (the PVD reader gives a dataset, or a composite for multi-part)."""
    if data is None:
        return []
    if data.IsA("vtkCompositeDataSet"):
        it = data.NewIterator()
        it.InitTraversal()
        out = []
        while not it.IsDoneWithTraversal():
            out.append(it.GetCurrentDataObject())
            it.GoToNextItem()
        return out
    return [data]


def check_step(reader, t, args, k):
    """Loads step k at time t; returns (number of points, the array's values)."""
    reader.UpdatePipeline(time=t)
    data = reader.GetClientSideObject().GetOutputDataObject(0)
    got_t = data.GetInformation().Get(vtkDataObject.DATA_TIME_STEP()) if data else None
    if got_t is None or abs(got_t - t) > 1e-12 * max(1.0, abs(t)):
        fail(f"step {k}: asked for t = {t!r}, the reader delivered t = {got_t!r}")
    parts = datasets(data)
    n = sum(d.GetNumberOfPoints() for d in parts)
    if n == 0:
        fail(f"step {k} (t = {t:g} s): no points loaded (missing or unreadable file?)")
    values = []
    for d in parts:
        a = d.GetPointData().GetArray(args.array)
        if a is None:
            names = [d.GetPointData().GetArrayName(i) for i in range(d.GetPointData().GetNumberOfArrays())]
            fail(f"step {k} (t = {t:g} s): no point array '{args.array}' (has {names})")
        values.append(vtk_to_numpy(a).reshape(d.GetNumberOfPoints(), -1))
    values = np.concatenate(values)
    if not np.isfinite(values).all():
        fail(f"step {k} (t = {t:g} s): '{args.array}' has {np.count_nonzero(~np.isfinite(values))} "
             "non-finite values")
    return n, values


def check_png(path, width, height):
    if not os.path.isfile(path) or os.path.getsize(path) == 0:
        fail(f"{path}: the screenshot was not written")
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        fail(f"{path}: not a PNG file")
    w, h = struct.unpack(">II", head[16:24])
    if (w, h) != (width, height):
        fail(f"{path}: {w} x {h} pixels, asked for {width} x {height}")
    r = vtkPNGReader()
    r.SetFileName(path)
    r.Update()
    img = r.GetOutput()
    pixels = vtk_to_numpy(img.GetPointData().GetScalars())
    if pixels.shape[0] != width * height:
        fail(f"{path}: vtkPNGReader read {pixels.shape[0]} pixels, expected {width * height}")
    rgb = pixels[:, :3]
    colours = np.unique(rgb, axis=0)
    if len(colours) < 2:
        fail(f"{path}: a single colour {colours[0].tolist()}, nothing was drawn")
    background = rgb[0]  # a corner pixel
    drawn = np.count_nonzero((rgb != background).any(axis=1)) / len(rgb)
    return len(colours), drawn


def main():
    args = parse_args()
    if not os.path.isfile(args.pvd):
        fail(f"{args.pvd}: no such file")
    listed = pvd_times(args.pvd)
    reader = simple.PVDReader(FileName=args.pvd)
    reader.UpdatePipelineInformation()
    tv = reader.TimestepValues  # a bare float for a one-step series
    times = [float(tv)] if isinstance(tv, (int, float)) else [float(t) for t in tv]
    if len(times) != args.steps:
        fail(f"{args.pvd}: the reader sees {len(times)} time steps, expected {args.steps}")
    if len(listed) != args.steps:
        fail(f"{args.pvd}: lists {len(listed)} data sets, expected {args.steps}")
    for k, (t, want) in enumerate(zip(times, listed)):
        if abs(t - want) > 1e-12 * max(1.0, abs(want)):
            fail(f"step {k}: the reader's time {t!r} s differs from the .pvd's timestep {want!r}")
    if args.times:
        expected = [float(x) for x in args.times.split(",")]
        if len(expected) != len(times):
            fail(f"--times gives {len(expected)} values, the series has {len(times)} steps")
        for k, (t, want) in enumerate(zip(times, expected)):
            if abs(t - want) > args.time_tol:
                fail(f"step {k}: t = {t!r} s, expected {want} +- {args.time_tol} s")

    n0 = None
    for k, t in enumerate(times):
        n, values = check_step(reader, t, args, k)
        if args.points is not None and n != args.points:
            fail(f"step {k} (t = {t:g} s): {n} points, expected {args.points}")
        if n0 is not None and n != n0:
            fail(f"step {k} (t = {t:g} s): {n} points, step 0 has {n0}")
        n0 = n
    # The last step is loaded: its range as ParaView's information reports it, and from the data.
    comp = COMPONENTS[args.component]
    info = reader.GetPointDataInformation().GetArray(args.array)
    if info is None:
        fail(f"GetPointDataInformation has no array '{args.array}'")
    lo, hi = info.GetRange(comp)
    column = np.linalg.norm(values, axis=1) if comp < 0 else values[:, comp]
    if not (math.isfinite(lo) and math.isfinite(hi)):
        fail(f"last step: range of {args.array} {args.component} is [{lo}, {hi}]")
    if abs(lo - column.min()) > 1e-12 * max(abs(lo), 1e-300) or \
       abs(hi - column.max()) > 1e-12 * max(abs(hi), 1e-300):
        fail(f"last step: ParaView's range [{lo}, {hi}] differs from the data's "
             f"[{column.min()}, {column.max()}]")
    if args.nonzero and lo == 0 and hi == 0:
        fail(f"last step (t = {times[-1]:g} s): {args.array} {args.component} is zero everywhere")
    if args.peak:
        peak_lo, peak_hi = (float(x) for x in args.peak.split(","))
        peak = max(abs(lo), abs(hi))
        if not peak_lo <= peak <= peak_hi:
            fail(f"last step (t = {times[-1]:g} s): max |{args.array} {args.component}| = {peak:.6g}, "
                 f"expected in [{peak_lo:g}, {peak_hi:g}]")
    print(f"{args.pvd}: {len(times)} steps at t = {', '.join(f'{t:.6g}' for t in times)} s, "
          f"{n0} points; last step {args.array} {args.component} in [{lo:.6g}, {hi:.6g}]")

    if args.screenshot:
        width, height = (int(x) for x in args.size.lower().split("x"))
        view = simple.CreateView("RenderView")
        view.ViewSize = [width, height]
        view.OrientationAxesVisibility = 0
        view.ViewTime = times[-1]
        display = simple.Show(reader, view)
        if reader.GetDataInformation().DataInformation.GetNumberOfCells() == n0:
            # Vertices (particles): points as large as the spacing, so the field looks filled.
            display.SetRepresentationType("Points")
            bounds = reader.GetDataInformation().GetBounds()
            spacing = math.sqrt((bounds[1] - bounds[0]) * (bounds[3] - bounds[2]) / n0)
            display.PointSize = max(1.0, math.ceil(1.2 * spacing * height / (bounds[3] - bounds[2])))
        else:
            display.SetRepresentationType("Surface")  # an image would default to an outline
        simple.ColorBy(display, ("POINTS", args.array, args.component))
        lut = simple.GetColorTransferFunction(args.array)
        lut.ApplyPreset("Cool to Warm", True)
        lut.AutomaticRescaleRangeMode = "Never"
        a = max(abs(lo), abs(hi)) or 1.0
        lut.RescaleTransferFunction(-a if comp >= 0 else 0.0, a)  # symmetric: white is 0
        display.Ambient, display.Diffuse = 1.0, 0.0  # unlit: the colour map's own colours
        display.SetScalarBarVisibility(view, True)
        view.InteractionMode = "2D"
        view.CameraPosition = [0, 0, 1]
        view.CameraFocalPoint = [0, 0, 0]
        view.CameraViewUp = [0, 1, 0]
        view.ResetCamera()
        simple.Render(view)
        simple.SaveScreenshot(args.screenshot, view, ImageResolution=[width, height])
        colours, drawn = check_png(args.screenshot, width, height)
        print(f"{args.screenshot}: {width} x {height}, {colours} colours, "
              f"{100 * drawn:.0f} % of the pixels differ from the background")


main()
