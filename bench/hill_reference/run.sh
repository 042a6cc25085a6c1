#!/bin/sh
# Rayleigh waves behind a hill against SPECFEM2D (docs/performance.md): hpmseis's defaults and
# the paper's configuration at h = 1 m and 0.5 m (18.5 and 37 points per minimum S wavelength;
# the defaults also at 0.75 and 0.62 m, for the time to 2 % and 1 %),
# each misfit raw and without Verlet's time dispersion (NAME.tdc.csv).
#   bench/hill_reference/run.sh BUILD REFERENCE_DIR [WORK]
# REFERENCE_DIR holds the SPECFEM2D traces specfem2d_*_ppw20_xXXX.csv (t, vx, vy; t = hpmseis
# time - 0.024 s); they are not part of the repository. About 30 minutes on 2 cores.
set -eu
build=$1; ref=$2; work=${3:-hill_reference_runs}
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$work"
cp "$here/hill.toml" "$work/hill.toml"
python3 "$here/make_profile.py" "$work/hill.csv"
cd "$work"
run() {  # name, then --set options
  name=$1; shift
  "$build/cli/hpmseis" run hill.toml --out "$name" -q --overwrite "$@"
}
run default_h1
run default_h05 --set particles.spacing=0.5
run default_h075 --set particles.spacing=0.75
run default_h062 --set particles.spacing=0.62
run paper_h1 --set particles.surface=staircase --set hpm.stabiliser=kondo
run fitted_kondo_quadratic_h1 --set hpm.stabiliser=kondo --set hpm.weight=quadratic
run fitted_kondo_quadratic_h05 --set hpm.stabiliser=kondo --set hpm.weight=quadratic --set particles.spacing=0.5
python3 "$here/compare.py" "$ref" default_h1 default_h05 default_h075 default_h062 paper_h1 fitted_kondo_quadratic_h1 fitted_kondo_quadratic_h05
