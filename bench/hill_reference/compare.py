#!/usr/bin/env python3
"""Relative L2 misfit (vx and vy together) of an hpmseis run of hill.toml against SPECFEM2D
traces t,vx,vy named specfem2d_*_ppwNN_xXXX.csv (t = hpmseis time - t0), over the reference's
window up to 0.30 s. Prints one JSON object per run directory: "xXXX" against the 20-ppw run,
and, where the folder also holds the 12-ppw run, "xXXX_ext" against the Richardson
extrapolation of the two, S20 + (S20 - S12) / ((20/12)^2 - 1) = S20 + 0.5625 (S20 - S12):
SPECFEM2D's error is that of its second-order Newmark time scheme (the arrival shifts of its
8-, 12- and 20-ppw runs converge at order 2.1), which the 20-ppw run alone still has (its
Rayleigh wave about 0.01 ms early at the far side). The extrapolation from the 8- and 12-ppw runs
differs from it by 0.11-0.32 %, so its own error is about 0.1 %.

    compare.py REFERENCE_DIR RUN_DIR [RUN_DIR ...]   (REFERENCE_DIR: the folder of the traces)
"""
import glob
import json
import math
import os
import sys

T0 = 0.024
RECEIVERS = ["x350", "x450", "x500", "x550", "x650", "x750", "x850"]


def read(path):
    rows = [l for l in open(path) if not l.startswith("#") and l.strip()]
    head = rows[0].strip().split(",")
    cols = {k: [] for k in head}
    for l in rows[1:]:
        for k, v in zip(head, l.split(",")):
            cols[k].append(float(v))
    return cols


def interp(t, ts, vs):
    out, j = [], 0
    for x in t:
        while j + 1 < len(ts) and ts[j + 1] < x:
            j += 1
        if x <= ts[0]:
            out.append(vs[0])
        elif j + 1 >= len(ts):
            out.append(vs[-1])
        else:
            w = (x - ts[j]) / (ts[j + 1] - ts[j])
            out.append((1 - w) * vs[j] + w * vs[j + 1])
    return out


def extrapolated(fine, coarse):
    """S20 + 0.5625 (S20 - S12) on the 20-ppw run's samples."""
    out = {"t": fine["t"]}
    for c in ("vx", "vy"):
        cs = interp(fine["t"], coarse["t"], coarse[c])
        out[c] = [a + 0.5625 * (a - b) for a, b in zip(fine[c], cs)]
    return out


def misfit(ref, run):
    keep = [i for i, t in enumerate(ref["t"]) if t <= 0.30]
    t = [ref["t"][i] for i in keep]
    ts = [x - T0 for x in run["t"]]
    num = den = 0.0
    for c in ("vx", "vy"):
        h = interp(t, ts, run[c])
        r = [ref[c][i] for i in keep]
        num += sum((a - b) ** 2 for a, b in zip(h, r))
        den += sum(b * b for b in r)
    return 100.0 * math.sqrt(num / den)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    refdir = sys.argv[1]
    for run in sys.argv[2:]:
        out = {"run": os.path.basename(os.path.normpath(run))}
        summary = json.load(open(os.path.join(run, "summary.json")))
        out["wall_s"] = round(summary.get("wall_seconds", {}).get("total", float("nan")), 1)
        out["steps"] = summary.get("steps_done")
        out["particles"] = summary.get("n_particles", summary.get("particles"))
        for rec in RECEIVERS:
            refs = glob.glob(os.path.join(refdir, f"specfem2d_*ppw20_{rec}.csv"))
            if len(refs) != 1:
                sys.exit(f"compare.py: {refdir}: no single specfem2d_*ppw20_{rec}.csv")
            ref = read(refs[0])
            trace = read(os.path.join(run, "seismograms", rec + ".csv"))
            out[rec] = round(misfit(ref, trace), 3)
            coarse = glob.glob(os.path.join(refdir, f"specfem2d_*ppw12_{rec}.csv"))
            ext = extrapolated(ref, read(coarse[0])) if len(coarse) == 1 else None
            if ext:
                out[rec + "_ext"] = round(misfit(ext, trace), 3)
            tdc = os.path.join(run, "seismograms", rec + ".tdc.csv")
            if os.path.exists(tdc):
                out[rec + "_tdc"] = round(misfit(ref, read(tdc)), 3)
                if ext:
                    out[rec + "_tdc_ext"] = round(misfit(ext, read(tdc)), 3)
        print(json.dumps(out))


if __name__ == "__main__":
    main()
