#!/bin/sh
# Full-space verification study on the paper's Fig. 2 setup (samples/paper_fig2.toml):
# HPM at h = 1 m for E_hat = 0, 0.25, 0.5, 1.0 E and at h = 0.5 m for 0.5 E, each compared with
# the exact solution on [0, 0.2] s (P and S, before the first edge reflection). Prints one JSON
# line per run: misfits of vx and vy, wall time, particle-steps per second.
#   bench/fullspace_convergence.sh [BUILD_DIR] [WORK_DIR]
set -eu
build=${1:-build}
work=${2:-out/bench_fullspace}
exe=$build/cli/hpmseis
scene=samples/paper_fig2.toml
mkdir -p "$work"
"$exe" exact "$scene" --out "$work" -q --set time.duration=0.2 --sample-interval 5e-5
run() {  # spacing e_hat
  dir="$work/h$1_e$2"
  "$exe" run "$scene" --out "$dir" -q --overwrite --set particles.spacing="$1" --set hpm.artificial_force="$2" \
    --set time.duration=0.2 --set output.snapshot_interval=0
  "$exe" compare "$dir/seismograms/R1.csv" "$work/exact/R1.csv" --window 0,0.2 --json > "$dir/compare.json"
  python3 - "$dir" "$1" "$2" <<'PY'
import json, sys
d, h, e = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
c = json.load(open(d + "/compare.json")); s = json.load(open(d + "/summary.json"))
print(json.dumps({"benchmark": "fullspace_paper_fig2", "spacing_m": h, "e_hat": e,
  "n_particles": s["n_particles"], "dt_s": s["dt"], "courant": round(s["courant"], 4),
  "misfit_vx": round(c["vx"]["relative_l2"], 5), "misfit_vy": round(c["vy"]["relative_l2"], 5),
  "shift_vy_ms": round(1e3 * c["vy"]["time_shift"], 4), "amplitude_ratio_vy": round(c["vy"]["amplitude_ratio"], 5),
  "wall_s": round(s["wall_seconds"]["total"], 2), "setup_s": round(s["wall_seconds"]["total"] - s["wall_seconds"]["time_loop"], 2),
  "particle_steps_per_s": float("%.3g" % s["particle_steps_per_second"]), "threads": s["threads"]}))
PY
}
for e in 0 0.25 0.5 1.0; do run 1.0 $e; done
run 0.5 0.5
