#!/bin/sh
# Long runs: 10^5 steps of `hpmseis run` at the default dt (0.8 of the start-up
# estimate) on the paper's homogeneous model and on the Fig. 7 hill, every boundary free (no
# sponge, so the energy stays in the model), reporting the energy-balance drift after the
# source has stopped. By default at h = 5 m (1e5 steps at the samples' h = 1 m take 10-20
# minutes per model on 2 cores) with the Ricker wavelet scaled to 10 Hz (t0 = 0.12 s), which
# keeps ~18 particles per S wavelength at 2.5 f0 as the samples do.
#   bench/long_run.sh HPMSEIS OUTDIR [STEPS [SAFETY]]
# SAFETY (default 0.8, the default dt) is dt / stability limit. The third run, hill_sponge, keeps
# the sample's absorbing sides (a 100 m sponge): its energy leaves the model, but the balance
# counts the sponge's loss, so it must stay on the plateau too.
# MODELS (default "homogeneous hill hill_sponge", the paper's operator) may also name
# hill_default and homogeneous_default: the default operator on samples/paper_fig7 (every side
# free) and samples/fullspace_small.
# For each model: OUTDIR/<name>/ holds the run (energy.csv, summary.json); one JSON line per
# model on stdout: steps, particles, dt, wall time, E = the largest total energy after the
# source, max |balance - plateau| / E in the first and in the last 10 % of the run after the
# source (plateau = the balance's mean over the first window), the change of the balance's
# mean from the first to the last window / E (the secular drift), and max |balance| / E.
set -eu
[ $# -ge 2 ] || { echo "usage: long_run.sh HPMSEIS OUTDIR [STEPS]" >&2; exit 2; }
exe=$1 out=$2 steps=${3:-100000} safety=${4:-0.8}
here=$(CDPATH='' cd -- "$(dirname -- "$0")" && pwd)
samples=$here/../samples/paper
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
mkdir -p "$out"

# H (spacing, m; default 5) and F0 (Ricker frequency, Hz; default 10) from the environment:
# H=1 F0=50 is the samples' own setting. MODELS picks the runs (default all three).
h=${H:-5} f0=${F0:-10}
t0=$(python3 -c "import sys; print(1.2 / float(sys.argv[1]))" "$f0")
dts=$(python3 -c "import sys; print(0.05 / float(sys.argv[1]))" "$f0")
common="--set particles.spacing=$h --set source.0.f0=$f0 --set source.0.t0=$t0
        --set output.snapshot_interval=0 --set output.sample_interval=$dts"

run_one() {  # name scene extra-overrides...
  name=$1 scene=$2
  shift 2
  # A short run gives the stability limit; the long run's duration is STEPS steps of SAFETY
  # times the limit (a hair shorter so that rounding up gives exactly STEPS).
  "$exe" run "$scene" --method hpm --out "$out/$name.probe" --overwrite $common "$@" \
    --set time.duration=0.01 >"$out/$name.probe.log" 2>&1
  limit=$(python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['dt_limit'])" \
          "$out/$name.probe/summary.json")
  duration=$(python3 -c "import sys; print(repr(float(sys.argv[3]) * float(sys.argv[1]) * int(sys.argv[2]) * (1 - 1e-9)))" \
             "$limit" "$steps" "$safety")
  start=$(date +%s)
  "$exe" run "$scene" --method hpm --out "$out/$name" --overwrite $common "$@" \
    --set time.safety="$safety" --set time.duration="$duration" >"$out/$name.log" 2>&1
  wall=$(( $(date +%s) - start ))
  python3 - "$out/$name" "$name" "$wall" "$t0" <<'PY'
import csv, json, sys
d, name, wall, t0 = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4])
s = json.load(open(d + "/summary.json"))
rows = list(csv.DictReader(l for l in open(d + "/energy.csv") if not l.startswith("#")))
t = [float(r["t"]) for r in rows]
bal = [float(r["balance"]) for r in rows]
tot = [float(r["total"]) for r in rows]
t_src = 2.5 * t0              # the Ricker wavelet (t0 = 1.2 / f0) is over after 2 t0 (+ margin)
after = [k for k in range(len(t)) if t[k] >= t_src]
e_ref = max(tot[k] for k in after)
n = len(after)
first, last = after[: n // 10], after[-(n // 10):]
plateau = sum(bal[k] for k in first) / len(first)
dev = lambda w: max(abs(bal[k] - plateau) for k in w) / e_ref
mean = lambda w: sum(bal[k] for k in w) / len(w)
print(json.dumps({
    "benchmark": "long_run", "model": name, "steps": s.get("n_steps"), "spacing": s.get("spacing"),
    "particles": s.get("n_points"), "dt": s.get("dt"), "courant": s.get("courant"),
    "duration": t[-1], "wall_seconds": wall, "energy_after_source": e_ref,
    "energy_final": tot[-1], "balance_plateau_rel": plateau / e_ref,
    "dev_first_10pct": dev(first), "dev_last_10pct": dev(last),
    "mean_shift_last_minus_first": (mean(last) - mean(first)) / e_ref,
    "max_abs_balance_rel": max(abs(bal[k]) for k in after) / e_ref,
    "energy_drift_summary": s.get("energy_drift")}))
PY
}

for m in ${MODELS:-homogeneous hill hill_sponge}; do
  case $m in
    homogeneous) run_one homogeneous "$samples/paper_homogeneous.toml" ;;
    hill) run_one hill "$samples/paper_hill.toml" --set 'boundary.absorbing=[]' ;;
    hill_sponge) run_one hill_sponge "$samples/paper_hill.toml" --set boundary.width=100 ;;
    # The defaults (dispersion-free stabiliser, consistent free surface on the fitted hill of
    # Fig. 7), every side free as for "hill"; a homogeneous box with the defaults.
    hill_default) run_one hill_default "$here/../samples/paper_fig7/paper_fig7.toml" \
        --set "boundary.absorbing=[]" ;;
    homogeneous_default) run_one homogeneous_default "$here/../samples/fullspace_small.toml" ;;
    *) echo "unknown model $m" >&2; exit 2 ;;
  esac
done
