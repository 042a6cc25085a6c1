#!/bin/sh
# Rayleigh waves behind a hill against SPECFEM2D (docs/performance.md): hpmseis's defaults at
# h = 1, 0.75, 0.62 and 0.5 m (18.5 to 37 points per minimum S wavelength: the time to 2 % and
# 1 %), the default operator with Stormer-Verlet (time.scheme = "verlet") and the paper's
# configuration at 1 m and 0.5 m; the Verlet runs also without Verlet's time dispersion
# (NAME.tdc.csv).
#   bench/hill_reference/run.sh BUILD REFERENCE_DIR [WORK]
# REFERENCE_DIR holds the SPECFEM2D traces specfem2d_*_ppw20_xXXX.csv (t, vx, vy; t = hpmseis
# time - 0.024 s) and, for the extrapolated reference ("_ext", compare.py), the 12-ppw ones;
# they are not part of the repository. About 50 minutes on 2 cores.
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
verlet="--set time.scheme=verlet --set output.remove_time_dispersion=true"
run default_h1
run default_h05 --set particles.spacing=0.5
run default_h075 --set particles.spacing=0.75
run default_h062 --set particles.spacing=0.62
run verlet_h1 $verlet
run verlet_h05 $verlet --set particles.spacing=0.5
run verlet_h075 $verlet --set particles.spacing=0.75
run verlet_h062 $verlet --set particles.spacing=0.62
run paper_h1 $verlet --set particles.surface=staircase --set hpm.stabiliser=kondo
run fitted_kondo_quadratic_h1 $verlet --set hpm.stabiliser=kondo --set hpm.weight=quadratic
run fitted_kondo_quadratic_h05 $verlet --set hpm.stabiliser=kondo --set hpm.weight=quadratic --set particles.spacing=0.5
python3 "$here/compare.py" "$ref" default_h1 default_h05 default_h075 default_h062 verlet_h1 verlet_h05 verlet_h075 verlet_h062 paper_h1 fitted_kondo_quadratic_h1 fitted_kondo_quadratic_h05
