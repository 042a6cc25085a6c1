#!/usr/bin/python3
"""Provenance plots for the profiles of make_profiles.py (needs matplotlib).

    /usr/bin/python3 samples/terrain/plot_profiles.py

For each profile writes <name>.png: left, the whole DEM (hillshade + colour,
longitude/latitude axes from the corrected georeference) with the profile
line; right, the profile read back from the CSV file that make_profiles.py
wrote (so the plot shows exactly what the simulator gets), at true scale
(no vertical exaggeration) and with 5x exaggeration.  Not needed to
regenerate the CSV files.
"""

import os
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import LightSource  # noqa: E402

sys.dont_write_bytecode = True  # no __pycache__ next to the samples
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
import make_profiles as mp  # noqa: E402
import hpmseis_io as hio  # noqa: E402  the project's reader of its CSV files


def read_csv(path):
    d = hio.read_table(path)
    assert d.columns == ["distance", "elevation"], d.columns
    return d["distance"], d["elevation"]


def main():
    dem = mp.Dem(mp.DEM_PATH)
    lat_c = 0.5 * (dem.north + dem.south)
    mlon, mlat = mp.metres_per_degree(lat_c)
    ls = LightSource(azdeg=315, altdeg=45)
    rgb = ls.shade(dem.z, cmap=plt.cm.terrain, vert_exag=1.0, blend_mode="overlay",
                   dx=dem.dlon * mlon, dy=dem.dlat * mlat, vmin=150, vmax=1150)
    extent = (dem.west, dem.east, dem.south, dem.north)  # outer cell edges
    for prof in mp.PROFILES:
        res = mp.extract(dem, prof)
        s, z = read_csv(os.path.join(mp.HERE, prof["name"] + ".csv"))
        lat0, lon0 = dem.latlon(res["r"][0], res["c"][0])
        lat1, lon1 = dem.latlon(res["r"][-1], res["c"][-1])

        zlo, zhi = z.min() - 50.0, z.max() + 50.0
        # Height ratio of the two profile panels = 1 : 5 (true scale : 5x).
        fig = plt.figure(figsize=(15, 6.5))
        gs = fig.add_gridspec(2, 2, width_ratios=[1.0, 1.5], height_ratios=[1.0, 3.2],
                              hspace=0.45, wspace=0.15)
        ax = fig.add_subplot(gs[:, 0])
        ax.imshow(rgb, extent=extent, origin="upper", interpolation="nearest")
        ax.set_aspect(1.0 / np.cos(np.radians(lat_c)))  # equal metres on both axes
        ax.plot([lon0, lon1], [lat0, lat1], "r-", lw=2)
        for lo, la, lab, ha in [(lon0, lat0, "A ", "right"), (lon1, lat1, " B", "left")]:
            ax.plot(lo, la, "o", color="r", mec="k", ms=5)
            ax.text(lo, la, lab, color="k", fontsize=11, fontweight="bold", va="center", ha=ha,
                    bbox=dict(boxstyle="round,pad=0.1", fc="w", ec="none", alpha=0.7))
        for name, la, lo in [(n, a, o) for n, a, o, _h in mp.LANDMARKS] + [
                ("Norris Dam", mp.NORRIS_DAM[0], mp.NORRIS_DAM[1])]:
            ax.plot(lo, la, "k^", ms=6)
            right = lo > dem.east - 0.08          # keep labels inside the map
            ax.text(lo, la, (name + "  ") if right else ("  " + name), fontsize=7,
                    va="bottom", ha="right" if right else "left")
        ax.set_xlabel("longitude (deg E)")
        ax.set_ylabel("latitude (deg N, corrected georeference)")
        ax.set_title("jacksboro_fault_dem.npz (python-matplotlib-data), 3\" grid;\n"
                     "profile A-B in red, landmarks used to check the georeference", fontsize=9)

        for i, (ve, label) in enumerate([(1.0, "true scale"), (5.0, "vertical exaggeration 5x")]):
            a = fig.add_subplot(gs[i, 1])
            a.fill_between(s, z, zlo, color="0.85")
            a.plot(s, z, "k-", lw=1)
            if i == 1:
                a.plot(s, z, "r.", ms=3, label="CSV samples (every %.0f m)" % mp.STEP_M)
                a.legend(loc="lower left", fontsize=8)
            a.set_xlim(0, s[-1])
            a.set_ylim(zlo, zhi)
            a.set_aspect(ve, adjustable="box", anchor="W")
            a.set_ylabel("elevation (m)")
            a.set_title(label, fontsize=9)
            a.text(0, 1.02, "A", transform=a.transAxes, va="bottom", ha="center", fontweight="bold")
            a.text(1.0, 1.02, "B", transform=a.transAxes, va="bottom", ha="center", fontweight="bold")
            a.grid(True, lw=0.3)
        a.set_xlabel("distance along profile from A (m)")
        fig.suptitle("%s.csv: %s\nlength %.0f m, %d points, elevation %.0f-%.0f m, relief %.0f m, "
                     "max slope %.1f deg (between samples %.0f m apart)"
                     % (prof["name"], prof["title"], res["length"], len(s), res["zmin"],
                        res["zmax"], res["relief"], res["max_slope"], mp.STEP_M),
                     fontsize=10, x=0.62, y=0.98)
        out = os.path.join(mp.HERE, prof["name"] + ".png")
        fig.savefig(out, dpi=100, bbox_inches="tight", metadata={"Software": None})
        plt.close(fig)
        print("wrote " + os.path.relpath(out, os.getcwd()))


if __name__ == "__main__":
    main()
