#!/bin/sh
# The README's DEM tour, end to end: the DEM shipped in Debian (python-matplotlib-data's .npz)
# -> a GeoTIFF (samples/terrain/make_dem.py, GDAL's Python bindings) -> `hpmseis profile` ->
# `hpmseis particlize` -> `hpmseis run` -> `hpmseis plot hodogram`, with the same commands as
# the README (in WORK instead of out/dem).
#   dem_tour.sh HPMSEIS PYTHON REPO WORK
# Checks: the GeoTIFF's profile along the Cross Mountain line equals the committed
# samples/terrain/jacksboro_crossmtn.csv (made from the .npz by make_profiles.py with numpy and a
# local metric frame) to 0.25 m in elevation and 0.01 m in length (measured: 0.165 m, 3 mm), so
# the GeoTIFF's georeference is the corrected one; the run is clean; the hodograms are valid
# PNGs and both surface receivers move retrograde (a Rayleigh wave). WORK is removed on success.
set -u
exe=$1; python=$2; repo=$3; work=$4
fail() { echo "FAIL: $*"; exit 1; }
rm -rf "$work"
OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
export OMP_WAIT_POLICY

"$repo/samples/terrain/make_dem.py" "$work/jacksboro.tif" || fail "make_dem.py failed"
"$exe" profile "$work/jacksboro.tif" --from -84.2466667,36.2033333 --to -84.18339,36.184184 \
  --step 75 --out "$work/jacksboro_crossmtn.csv" || fail "hpmseis profile failed"
"$python" - "$work/jacksboro_crossmtn.csv" "$repo/samples/terrain/jacksboro_crossmtn.csv" "$repo/scripts" <<'PY' || fail "the profile differs"
import sys
sys.path.insert(0, sys.argv[3])
import numpy as np
import hpmseis_io as hio
a, b = hio.read_table(sys.argv[1]), hio.read_table(sys.argv[2])
assert len(a["distance"]) == len(b["distance"]) == 82, (len(a["distance"]), len(b["distance"]))
dz = float(np.abs(a["elevation"] - b["elevation"]).max())
dl = abs(float(a["distance"][-1] - b["distance"][-1]))
print(f"profile of the GeoTIFF against jacksboro_crossmtn.csv: max |dz| {dz:.3f} m, length {dl * 1e3:.1f} mm apart")
assert dz < 0.25 and dl < 0.01
PY
cp "$repo/samples/terrain/jacksboro_crossmtn.toml" "$work/" || fail "cp"
"$exe" particlize "$work/jacksboro_crossmtn.toml" --out "$work/particles" -q || fail "particlize failed"
[ -s "$work/particles/particles.vtu" ] || fail "no particles.vtu"
"$exe" run "$work/jacksboro_crossmtn.toml" --out "$work/run" -q || fail "run failed"
grep -q '"run_warnings": \[\]' "$work/run/summary.json" || fail "the run warned: $(grep -A3 run_warnings "$work/run/summary.json")"
"$exe" plot hodogram "$work/run" --receivers slope,valley -o "$work/hodogram.png" > "$work/plot.txt" ||
  fail "plot hodogram failed"
cat "$work/plot.txt"
[ "$(grep -c 'counter-clockwise, retrograde' "$work/plot.txt")" -eq 2 ] || fail "the receivers do not move retrograde"
"$python" "$repo/tests/python/check_png.py" any "$work/hodogram.png" || fail "hodogram.png is not a valid picture"
rm -rf "$work"
echo "DEM tour passed"
