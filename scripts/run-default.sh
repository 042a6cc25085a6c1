#!/bin/sh
# README command 1: install the packages, build, run the default sample (the paper's
# homogeneous model at reduced size), compare it with the exact solution and plot both.
set -eu
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
./build/cli/hpmseis run samples/fullspace_small.toml --overwrite  # again: replaces the last one
./build/cli/hpmseis exact samples/fullspace_small.toml -q
echo
echo "HPM against the exact full-space solution (before the box reflections arrive):"
./build/cli/hpmseis compare out/fullspace_small/seismograms/R45.csv \
  out/fullspace_small/exact/R45.csv --window 0,0.13
out=out/fullspace_small
./build/cli/hpmseis plot overlay $out/exact/R45.csv $out/seismograms/R45.csv --labels exact,HPM \
  --window 0,0.13 --title "vy at R45: HPM against the exact full-space solution" -o $out/R45_vy.png
./build/cli/hpmseis plot snapshot $out/snapshots/particles.pvd --time 0.08 -o $out/vy_80ms.png
echo
echo "Outputs: $(pwd)/out/fullspace_small"
echo "  run.log, summary.json, energy.csv"
echo "  seismograms/R45.csv, seismograms/Raxis.csv   (HPM; t,vx,vy,ux,uy)"
echo "  exact/R45.csv, exact/Raxis.csv               (exact solution)"
echo "  snapshots/particles.pvd                      (open in ParaView)"
echo "  R45_vy.png, vy_80ms.png                      (figures: hpmseis plot)"
