#!/bin/sh
# The hodogram analysis on a real Rayleigh wave (scenes/lamb_rayleigh.toml, h = 2 m): in the
# window x/c_R + t0 +- 1.5/f0 the motion 250 m right of a vertical surface force is retrograde
# (counter-clockwise) with minor/major axes 0.681 +- 0.02, the Poisson-solid value. A y-down
# convention or a swapped component gives prograde; a wrong amplitude ratio fails the bound.
#   rayleigh_hodogram.sh HPMSEIS PYTHON SOURCE_DIR WORK
set -u
exe=$1 py=$2 src=$3 work=$4
rm -rf "$work"
unset DISPLAY
# The defaults; at h = 2 m (15 points per S wavelength) their axis ratio is 0.685.
"$exe" run "$src/tests/cli/scenes/lamb_rayleigh.toml" --out "$work" -q --set particles.spacing=2 \
  || exit 1
# c_R = 0.9194 vs = 2123.8 m/s; t0 = 1.2 / 30 Hz.
"$exe" plot hodogram "$work" --window 0.1077,0.2077 -o "$work/rayleigh.png" >"$work/hodogram.txt" || exit 1
cat "$work/hodogram.txt"
"$py" "$src/tests/python/check_png.py" any "$work/rayleigh.png" || exit 1
line=$(grep '^R250:' "$work/hodogram.txt")
echo "$line" | grep -q "counter-clockwise, retrograde" || { echo "FAIL: not retrograde"; exit 1; }
ratio=$(echo "$line" | sed -n 's/.*minor\/major axis \([0-9.]*\).*/\1/p')
awk -v r="$ratio" 'BEGIN { d = r - 0.681; if (d < 0) d = -d; if (d > 0.02) { print "FAIL: axis ratio " r ", expected 0.681 +- 0.02"; exit 1 } }'
