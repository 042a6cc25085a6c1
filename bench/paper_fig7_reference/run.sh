#!/bin/sh
# The paper's hill (samples/paper_fig7) at behind_hill, Rayleigh window, against a reference
# converged by refinement: the default operator with Stormer-Verlet at h = 0.25 m (74 points per
# minimum S wavelength). Runs the defaults (fourth-order time scheme) at 1 and 0.5 m, the
# default operator with Verlet at 1, 0.5 and 0.25 m, and the paper's configuration at 1 m, and
# prints one JSON object per run: misfits (relative L2, vx and vy) against the 0.25-m run in
# the window L/c_R + t0 +- 1.5/f0 = 0.2853 ... 0.3453 s (L = 618.6 m along the surface), and
# for the 0.5-m Verlet run the estimate of the reference's own error (the 0.5 m - 0.25 m misfit
# divided by 2^p - 1 with p the observed order between 1, 0.5 and 0.25 m).
#   bench/paper_fig7_reference/run.sh BUILD [WORK]
# About 45 minutes on 2 cores (the 0.25-m run has 1.2e7 particles and needs about 5 GB).
set -eu
build=$1; work=${2:-paper_fig7_reference_runs}
here=$(cd "$(dirname "$0")" && pwd)
sample="$here/../../samples/paper_fig7"
mkdir -p "$work"
cp "$sample/paper_fig7.toml" "$sample/hill.csv" "$work/"
cd "$work"
run() {  # name, then --set options
  name=$1; shift
  "$build/cli/hpmseis" run paper_fig7.toml --out "$name" -q --overwrite \
    --set output.snapshot_interval=0 "$@"
  python3 -c "import json; print(round(json.load(open('$name/summary.json'))['wall_seconds']['total'], 1))" \
    >"$name/wall_s" 2>/dev/null || echo "null" >"$name/wall_s"
}
run default_h1
run default_h05 --set particles.spacing=0.5
run verlet_h1 --set time.scheme=verlet
run verlet_h05 --set time.scheme=verlet --set particles.spacing=0.5
run verlet_h025 --set time.scheme=verlet --set particles.spacing=0.25
run paper_h1 --set time.scheme=verlet --set particles.surface=staircase --set hpm.stabiliser=kondo
runs="default_h1 default_h05 verlet_h1 verlet_h05 paper_h1"
for r in $runs; do
  "$build/cli/hpmseis" compare "$r/seismograms/behind_hill.csv" \
    verlet_h025/seismograms/behind_hill.csv --window 0.2853,0.3453 --json >"$r/misfit.json"
done
"$build/cli/hpmseis" compare verlet_h1/seismograms/behind_hill.csv \
  verlet_h05/seismograms/behind_hill.csv --window 0.2853,0.3453 --json >verlet_h1/misfit_h05.json
RUNS="$runs" python3 - <<'PY'
import json, math, os
runs = os.environ["RUNS"].split()
m = {r: json.load(open(r + "/misfit.json")) for r in runs}
m12 = json.load(open("verlet_h1/misfit_h05.json"))
for r in runs:
    wall = open(r + "/wall_s").read().strip()
    out = {"run": r, "wall_s": None if wall == "null" else float(wall)}
    for c in ("vx", "vy"):
        out[c] = round(100 * m[r][c]["relative_l2"], 3)
    if r == "verlet_h05":
        for c in ("vx", "vy"):
            # e(h) ~ C h^p: |u1 - u05| / |u05 - u025| = 2^p
            p = math.log2(m12[c]["relative_l2"] / m[r][c]["relative_l2"])
            out["order_" + c] = round(p, 2)
            out["reference_error_" + c] = round(100 * m[r][c]["relative_l2"] / (2 ** p - 1), 3)
    print(json.dumps(out))
PY
