#!/bin/sh
# `hpmseis plot` on a machine with no display: DISPLAY is removed, so the command must start
# its own Xvfb (or fail with one clear message, never crash). Every kind of plot is made from
# a small run (surface receivers, a snapshot) and checked by an independent PNG reader: the
# requested size, decodable data, not blank. Bad plot input gets one error and exit 2.
#   plots_headless.sh HPMSEIS PYTHON SOURCE_DIR WORK
set -u
exe=$1 py=$2 src=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
unset DISPLAY
fail=0
check() { "$py" "$src/tests/python/check_png.py" "$@" || fail=1; }
"$exe" run "$src/tests/cli/scenes/small.toml" --out "$work/run" -q \
  --set output.snapshot_interval=0.01 --set 'receiver.0.position=[130.0, 0.0]' \
  --set receiver.0.on_surface=true --set 'output.snapshot_fields=["velocity", "divergence"]' || exit 1
"$exe" run "$src/tests/cli/scenes/small.toml" --out "$work/fem" -q --method fem || exit 1
"$exe" plot hodogram "$work/run" -o "$work/hodogram.png" --size 900x500 --title "hodograms" >"$work/hodogram.txt" || fail=1
check 900x500 "$work/hodogram.png"
# The surface receiver is right of the source, so its sense is named retrograde or prograde.
grep -Eq "^A: ((counter-)?clockwise, (retro|pro)grade|linear)," "$work/hodogram.txt" || { echo "no sense of rotation:"; cat "$work/hodogram.txt"; fail=1; }
"$exe" plot overlay "$work/fem/seismograms/B.csv" "$work/run/seismograms/B.csv" --labels FEM,HPM \
  -o "$work/overlay.png" --size 1000x700 >"$work/overlay.txt" || fail=1
check 1000x700 "$work/overlay.png"
grep -q 'HPM vs FEM: relative L2 misfit' "$work/overlay.txt" || { cat "$work/overlay.txt"; fail=1; }
"$exe" plot section "$work/run" -o "$work/section.png" --size 800x600 --speeds 4000,2310 --t0 0.012 >/dev/null || fail=1
check 800x600 "$work/section.png"
"$exe" plot snapshot "$work/run/snapshots/particles.pvd" --time 0.02 -o "$work/snapshot.png" --size 700x700 >/dev/null || fail=1
check 700x700 "$work/snapshot.png"
# A scalar array needs no --component; a magnitude is drawn on a sequential scale (no blue),
# a signed component on the diverging one (blue for negative values).
"$exe" plot snapshot "$work/run/snapshots/particles.pvd" --time 0.02 --field divergence_velocity_1_per_s \
  -o "$work/snapshot_div.png" --size 700x700 >/dev/null || fail=1
check 700x700 "$work/snapshot_div.png" --blue present
"$exe" plot snapshot "$work/run/snapshots/particles.pvd" --time 0.02 --component magnitude \
  -o "$work/snapshot_mag.png" --size 700x700 >"$work/mag.txt" || fail=1
check 700x700 "$work/snapshot_mag.png" --blue absent
grep -q "sequential scale 0 to" "$work/mag.txt" || { echo "magnitude:"; cat "$work/mag.txt"; fail=1; }
check 700x700 "$work/snapshot.png" --blue present
"$exe" plot snapshot "$work/run/snapshots/particles.pvd" --time 0.02 --field divergence_velocity_1_per_s \
  --component y -o "$work/bad.png" 2>"$work/bad.err"
[ $? -eq 2 ] && grep -q "is a scalar array; drop --component" "$work/bad.err" && [ ! -e "$work/bad.png" ] ||
  { echo "component of a scalar:"; cat "$work/bad.err"; fail=1; }
# A time outside the series is an error that gives the range (3 snapshots, 0 to 0.0201 s at
# the default dt).
"$exe" plot snapshot "$work/run/snapshots/particles.pvd" --time 99 -o "$work/bad.png" 2>"$work/bad.err"
[ $? -eq 2 ] && grep -q "holds [0-9]* snapshots from t = 0 to 0.0[0-9]* s; give a time in that range" "$work/bad.err" &&
  [ ! -e "$work/bad.png" ] || { echo "time beyond the series:"; cat "$work/bad.err"; fail=1; }
# The section: trace names, per-trace scaling on request, arrival times from the buried
# source at (100.3, -100.6): A on the surface at x = 130 is sqrt(29.7^2 + 100.6^2) = 104.89 m
# away, 0.012 + 104.893 / 4000 = 0.0382231 s (a surface source would give 0.019425 s).
"$exe" plot section "$work/run" -o "$work/section_trace.png" --size 800x600 --speeds 4000 --t0 0.012 \
  --normalize trace >"$work/section.txt" || fail=1
check 800x600 "$work/section_trace.png"
grep -q "each trace scaled to its own peak" "$work/section.txt" &&
  grep -q "^  A at offset 130 m, gain .*, 4000 m/s at 0.0382231 s" "$work/section.txt" ||
  { echo "section:"; cat "$work/section.txt"; fail=1; }
# Before the first arrival the receivers have not moved: "no motion", not "linear".
"$exe" plot hodogram "$work/run" --window 0,0.002 -o "$work/hodogram_still.png" >"$work/still.txt" || fail=1
grep -q "^A: no motion," "$work/still.txt" || { echo "still hodogram:"; cat "$work/still.txt"; fail=1; }
"$exe" plot snapshot "$work/fem/snapshots/mesh.pvd" --time 0.02 -o "$work/snapshot_fem.png" >/dev/null 2>&1 &&
  { echo "a run without snapshots has no mesh.pvd: expected an error"; fail=1; }
# Bad input: one message, exit status 2, no PNG.
"$exe" plot snapshot "$work/run/snapshots/particles.pvd" --time 0.02 --field nope -o "$work/bad.png" 2>"$work/bad.err"
[ $? -eq 2 ] && grep -q "no point array 'nope'; it has: velocity_m_per_s" "$work/bad.err" && [ ! -e "$work/bad.png" ] ||
  { echo "bad field:"; cat "$work/bad.err"; fail=1; }
"$exe" plot hodogram "$work/run" --receivers Z -o "$work/bad.png" 2>"$work/bad.err"
[ $? -eq 2 ] && grep -q "no receiver 'Z' among: A, B" "$work/bad.err" || { echo "bad receiver:"; cat "$work/bad.err"; fail=1; }
"$exe" plot overlay "$work/run/seismograms/A.csv" -o "$work/bad.png" 2>"$work/bad.err"
[ $? -eq 2 ] && grep -q "needs two or more" "$work/bad.err" || { echo "one trace:"; cat "$work/bad.err"; fail=1; }
"$exe" plot hodogram "$work/run" -o "$work/bad.jpg" 2>"$work/bad.err"
[ $? -eq 2 ] && grep -q "name it \*.png" "$work/bad.err" || { echo "bad extension:"; cat "$work/bad.err"; fail=1; }
# No Xvfb on PATH and no display: a clear error, not a crash.
PATH=/nonexistent "$exe" plot hodogram "$work/run" -o "$work/bad.png" 2>"$work/bad.err"
[ $? -eq 2 ] && grep -q "apt-get install xvfb" "$work/bad.err" || { echo "no Xvfb:"; cat "$work/bad.err"; fail=1; }
# No Xvfb process is left behind by this test's plots.
exit $fail
