#!/bin/sh
# Reproduces the experiments of Takekawa, Mikada & Goto (2011), "Hamiltonian particle method
# for seismic waves" (Figs. 3-6 on the homogeneous model, Figs. 8-10 on the hill), with HPM and
# the two reference solvers of hpmseis (FDM, FEM) and the exact full-space solution, then writes
# the figures (hpmseis plot), the misfits (hpmseis compare --json) and REPORT.md (make_report.py).
#
#   sh samples/paper/run_all.sh [--quick] [--out DIR]
#
#   --quick   the same pipeline at 4-5x the spacing (h = 4 m instead of 1 m and 2 m instead of
#             0.5 m on the box, 5 m and 2.5 m on the hill; FDM grid and FEM mesh alike), for the
#             smoke test; about a minute on 2 cores. Its numbers are NOT the report's: its
#             REPORT.md goes to DIR/REPORT.md.
#   --out DIR output folder (default: out/paper, or out/paper-quick with --quick, at the top of
#             the repository). Runs go to DIR/runs/NAME, figures to DIR/figures, misfits to
#             DIR/misfits, wall times to DIR/times.tsv.
#
# The hpmseis binary is $HPMSEIS, else ../../build/cli/hpmseis relative to this script; the
# Python for make_report.py is $PYTHON, else python3 (standard library only). The full set
# (about 20 minutes on 2 cores) writes samples/paper/REPORT.md and samples/paper/figures/.
# Run it niced when the machine is shared:  nice -n 10 sh samples/paper/run_all.sh
set -eu

here=$(CDPATH='' cd -- "$(dirname -- "$0")" && pwd)
quick=0
out=""
usage() { sed -n '2,20p' "$here/run_all.sh" | sed 's/^# \{0,1\}//'; }
while [ $# -gt 0 ]; do
  case $1 in
    --quick) quick=1 ;;
    --out) [ $# -ge 2 ] || { echo "run_all.sh: --out needs a folder" >&2; exit 2; }; shift; out=$1 ;;
    --out=*) out=${1#--out=} ;;
    -h|--help) usage; exit 0 ;;
    *) echo "run_all.sh: unknown argument '$1' (use --quick, --out DIR)" >&2; exit 2 ;;
  esac
  shift
done

exe=${HPMSEIS:-$here/../../build/cli/hpmseis}
[ -x "$exe" ] || { echo "run_all.sh: no hpmseis binary at '$exe': build it or set HPMSEIS" >&2; exit 2; }
python=${PYTHON:-python3}
if [ -z "$out" ]; then
  if [ $quick -eq 1 ]; then out=$here/../../out/paper-quick; else out=$here/../../out/paper; fi
fi
mkdir -p "$out"
out=$(CDPATH='' cd -- "$out" && pwd)
runs=$out/runs figs=$out/figures mis=$out/misfits
rm -rf "$figs" "$mis"
mkdir -p "$runs" "$figs" "$mis"
hom=$here/paper_homogeneous.toml
hill=$here/paper_hill.toml
profile=$here/../paper_fig7/hill.csv

# Sizes: h1 stands for the paper's h = 1 m, h05 for its h = 0.5 m (hh1, hh05 on the hill: at
# 4 m the staircase's top row under the hill's crest lies 1.1 h from the crest receiver, which
# hpmseis refuses as outside the solid, so quick mode uses 5 m there).
if [ $quick -eq 1 ]; then h1=4 h05=2 hh1=5 hh05=2.5 mode=quick; else h1=1 h05=0.5 hh1=1 hh05=0.5 mode=full; fi
# The simulations run one after the other on all cores (OpenMP); the misfits and plots, which
# are single-threaded and mostly start-up time, run $jobs at a time. Passive OpenMP waiting:
# with active spinning a run slows down tenfold when another process shares the cores.
jobs=${PAPER_JOBS:-$(nproc 2>/dev/null || echo 2)}
: "${OMP_WAIT_POLICY:=passive}"
export OMP_WAIT_POLICY
# The media of both scenes (keep in step with the .toml files) and the Rayleigh speed of a
# Poisson solid, c_R = 0.9194 vs.
vp=4000 vs=2310 cr=2124
hill_end=0.4   # time.duration of paper_hill.toml
# Symmetric colour scales (m/s) of the snapshot figures, the same for every panel of a figure.
range_hom=3e-4 range_hill=3e-4

# Wall-clock seconds with sub-second resolution where date has %N (GNU), else whole seconds.
now() { t=$(date +%s.%N); case $t in *N*) date +%s ;; *) echo "$t" ;; esac; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }
t_start=$(now)
printf 'name\tkind\tseconds\n' >"$out/times.tsv"
log() { printf '[%s] %s\n' "$(date +%H:%M:%S)" "$*"; }

# timed NAME KIND COMMAND...: runs the command, appends its wall time to times.tsv.
# (sh has no local variables: the helpers use names starting with _.)
timed() {
  _name=$1 _kind=$2; shift 2
  _ta=$(now)
  "$@"
  _tb=$(now)
  printf '%s\t%s\t%s\n' "$_name" "$_kind" "$(elapsed "$_ta" "$_tb")" >>"$out/times.tsv"
}
# hpm NAME SCENE --set ...: an HPM run into runs/NAME (likewise fdm, fem, exact).
hpm() { _n=$1 _s=$2; shift 2; log "hpm   $_n"; timed "$_n" hpm "$exe" run "$_s" --out "$runs/$_n" -q --overwrite "$@"; }
fdm() { _n=$1 _s=$2; shift 2; log "fdm   $_n"; timed "$_n" fdm "$exe" run "$_s" --method fdm --out "$runs/$_n" -q --overwrite "$@"; }
fem() { _n=$1 _s=$2; shift 2; log "fem   $_n"; timed "$_n" fem "$exe" run "$_s" --method fem --out "$runs/$_n" -q --overwrite "$@"; }
exact() { _n=$1 _s=$2; shift 2; log "exact $_n"; timed "$_n" exact "$exe" exact "$_s" --out "$runs/$_n" -q "$@"; }
# bg COMMAND...: runs the command in the background, at most $jobs at a time; a failure is
# recorded in failed.txt and reported by drain.
_running=0
rm -f "$out/failed.txt"
bg() {
  { "$@" || echo "$*" >>"$out/failed.txt"; } &
  _running=$((_running + 1))
  if [ $_running -ge "$jobs" ]; then wait; _running=0; fi
}
drain() {
  wait; _running=0
  if [ -s "$out/failed.txt" ]; then
    echo "run_all.sh: these steps failed:" >&2; cat "$out/failed.txt" >&2; exit 1
  fi
}
# plot NAME KIND ARGS...: hpmseis plot KIND ARGS -o figures/NAME.png (in the background); its
# report to NAME.txt.
plot() {
  _n=$1 _k=$2; shift 2
  log "plot  $_n"
  bg timed "$_n" plot "$exe" plot "$_k" "$@" -o "$figs/$_n.png" >"$figs/$_n.txt"
}
# misfit CASE TRACE REF WINDOW T1 T2 COMPONENTS: relative L2 misfit (no time shift) as JSON.
printf 'case\ttrace\treference\twindow\tt1\tt2\tcomponents\tfile\n' >"$mis/index.tsv"
misfit() { bg misfit1 "$@"; }
misfit1() {
  _f=$1__$2__$3__$4.json
  "$exe" compare "$(csv "$2")" "$(csv "$3")" --window "$5,$6" \
    --components "$7" --max-shift 0 --json >"$mis/$_f"
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$1" "$2" "$3" "$4" "$5" "$6" "$7" "$_f" >>"$mis/index.tsv"
}
# tshift CASE TRACE REF WINDOW T1 T2 COMPONENTS MAXSHIFT: the same with the best time shift
# within +-MAXSHIFT s (positive: TRACE is late), listed as window WINDOW+shift.
tshift() { bg tshift1 "$@"; }
tshift1() {
  _f=$1__$2__$3__$4+shift.json
  "$exe" compare "$(csv "$2")" "$(csv "$3")" --window "$5,$6" \
    --components "$7" --max-shift "$8" --json >"$mis/$_f"
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$1" "$2" "$3" "$4+shift" "$5" "$6" "$7" "$_f" >>"$mis/index.tsv"
}
# csv RUN: the seismogram of receiver $rcv of a run or of an exact solution.
csv() { if [ -d "$runs/$1/exact" ]; then echo "$runs/$1/exact/$rcv.csv"; else echo "$runs/$1/seismograms/$rcv.csv"; fi; }
# header_xy CSV KEY: the "x y" of a '# KEY: x, y' line of a seismogram header.
header_xy() { sed -n "s/^# $2: *\([^,]*\), *\(.*\)$/\1 \2/p" "$1" | head -n 1; }
# fmt X: a time in s with 4 decimals.
fmt() { awk -v x="$1" 'BEGIN { printf "%.4f", x }'; }

qflag=""
[ $quick -eq 0 ] || qflag=" --quick"
cat >"$out/meta.env" <<EOF
mode=$mode
h1=$h1
h05=$h05
hh1=$hh1
hh05=$hh05
jobs=$jobs
hpmseis=$exe
version=$("$exe" --version 2>&1 | head -n 1)
commit=$(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo unknown)
dirty=$(git -C "$here" status --porcelain 2>/dev/null | grep -c . || true)
cores=$(nproc 2>/dev/null || getconf _NPROCESSORS_ONLN)
cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo 2>/dev/null | head -n 1)
host=$(uname -srm)
date=$(date -u '+%Y-%m-%d %H:%M UTC')
command=sh samples/paper/run_all.sh$qflag
range_hom=$range_hom
range_hill=$range_hill
EOF

# ---------------------------------------------------------------------------------------------
# Homogeneous model (paper Figs. 3-6): vy at R1, HPM for E_hat = 0 / 0.25 / 0.5 / 1.0 E, the
# 4th-order staggered FDM at the same spacing, and the exact full-space solution.
# case  f0   t0     h
#  50   50   0.024  h1    Fig. 4 (and Fig. 3: snapshots at 0.1 s, E_hat = 0 and 1.0 E)
#  100  100  0.012  h1    Fig. 5
#  100h 100  0.012  h05   Fig. 6
rcv=R1
nosnap="--set output.snapshot_interval=0"
set50="--set source.0.f0=50 --set source.0.t0=0.024"
set100="--set source.0.f0=100 --set source.0.t0=0.012"
sp() { echo "--set particles.spacing=$1 --set fdm.spacing=$1"; }
# shellcheck disable=SC2086,SC2046
{
  for e in 0 0.5 1.0; do hpm "hom50_h1_E$e" "$hom" $set50 $(sp $h1) --set hpm.artificial_force=$e; done
  hpm hom50_h1_E0.25 "$hom" $set50 $(sp $h1) --set hpm.artificial_force=0.25 $nosnap
  fdm hom50_h1_fdm "$hom" $set50 $(sp $h1) $nosnap
  exact hom50_exact "$hom" $set50
  for e in 0.25 0.5 1.0; do hpm "hom100_h1_E$e" "$hom" $set100 $(sp $h1) --set hpm.artificial_force=$e $nosnap; done
  fdm hom100_h1_fdm "$hom" $set100 $(sp $h1) $nosnap
  exact hom100_exact "$hom" $set100
  for e in 0.25 0.5 1.0; do hpm "hom100_h05_E$e" "$hom" $set100 $(sp $h05) --set hpm.artificial_force=$e $nosnap; done
  fdm hom100_h05_fdm "$hom" $set100 $(sp $h05) $nosnap
}

# Windows at R1 from its distance r to the source (read from the seismogram header):
# peaks at tP = r/vp + t0 and tS = r/vs + t0; "P" = [tP - 1.5/f0, (tP+tS)/2],
# "S" = [(tP+tS)/2, tS + 1.5/f0], "all" = [0, 0.2] (before the first reflection from a side).
# shellcheck disable=SC2046
set -- $(header_xy "$(csv hom50_h1_E0.5)" used_position_m) $(header_xy "$(csv hom50_h1_E0.5)" source_position_m)
r_hom=$(awk -v a="$1" -v b="$2" -v c="$3" -v d="$4" 'BEGIN { printf "%.3f", sqrt((a-c)^2 + (b-d)^2) }')
printf 'case\twindow\tt1\tt2\tnote\n' >"$out/windows.tsv"
for c in 50 100; do
  if [ $c = 50 ]; then f0=50 t0=0.024; else f0=100 t0=0.012; fi
  tp=$(awk -v r="$r_hom" -v v=$vp -v t=$t0 'BEGIN { print r / v + t }')
  ts=$(awk -v r="$r_hom" -v v=$vs -v t=$t0 'BEGIN { print r / v + t }')
  p1=$(fmt "$(awk -v a="$tp" -v f=$f0 'BEGIN { print a - 1.5 / f }')")
  pm=$(fmt "$(awk -v a="$tp" -v b="$ts" 'BEGIN { print (a + b) / 2 }')")
  s2=$(fmt "$(awk -v a="$ts" -v f=$f0 'BEGIN { print a + 1.5 / f }')")
  printf 'hom%s\tall\t0\t0.2\tr = %s m, reflection-free\n' $c "$r_hom" >>"$out/windows.tsv"
  printf 'hom%s\tP\t%s\t%s\ttP = %s s\n' $c "$p1" "$pm" "$(fmt "$tp")" >>"$out/windows.tsv"
  printf 'hom%s\tS\t%s\t%s\ttS = %s s\n' $c "$pm" "$s2" "$(fmt "$ts")" >>"$out/windows.tsv"
done
# win CASE WINDOW: "t1 t2" of a window.
win() { awk -F '\t' -v c="$1" -v w="$2" '$1 == c && $2 == w { print $3, $4 }' "$out/windows.tsv"; }

for c in 50_h1 100_h1 100_h05; do
  wc=hom${c%_*}
  ex=hom${c%_*}_exact
  fd=hom${c}_fdm
  list=""
  [ $c = 50_h1 ] && list="0"
  for w in all P S; do
    # shellcheck disable=SC2046
    set -- $(win "$wc" $w)
    for e in $list 0.25 0.5 1.0; do
      misfit "hom$c" "hom${c}_E$e" "$fd" $w "$1" "$2" vy
      misfit "hom$c" "hom${c}_E$e" "$ex" $w "$1" "$2" vy
    done
    misfit "hom$c" "$fd" "$ex" $w "$1" "$2" vy
  done
  # The S wave's time shift against the exact solution (within half a period).
  # shellcheck disable=SC2046
  set -- $(win "$wc" S)
  for e in $list 0.25 0.5 1.0; do
    tshift "hom$c" "hom${c}_E$e" "$ex" S "$1" "$2" vy "$(awk -v c="${c%_*}" 'BEGIN { print 0.5 / c }')"
  done
done

# Figures of the homogeneous model. Fig. 3: vy at 0.1 s, one colour scale for all panels.
for e in 0 1.0 0.5; do
  case $e in 0) fig=fig3a_snapshot_E0 ;; 1.0) fig=fig3b_snapshot_E1.0 ;; *) fig=fig3c_snapshot_E0.5 ;; esac
  plot "$fig" snapshot "$runs/hom50_h1_E$e/snapshots/particles.pvd" --time 0.1 --range $range_hom \
    --size 640x610 --title "vy (m/s) at 0.1 s, HPM, E_hat = $e E, 50 Hz, h = $h1 m"
  # The same snapshot on its own 99.5th-percentile scale: a number for the oscillations.
  bg "$exe" plot snapshot "$runs/hom50_h1_E$e/snapshots/particles.pvd" --time 0.1 --size 200x200 \
    -o "$out/scratch_$fig.png" >"$figs/${fig}_p995.txt"
done
plot fig3d_traces_E0 overlay "$(csv hom50_h1_fdm)" "$(csv hom50_h1_E0)" "$(csv hom50_h1_E0.5)" \
  --labels "FDM" "HPM E_hat=0" "HPM E_hat=0.5E" --window 0,0.2 --size 1000x650 \
  --title "vy at R1, 50 Hz, h = $h1 m: without the artificial force"
for c in 50_h1 100_h1 100_h05; do
  case $c in 50_h1) fig=fig4 f=50 h=$h1 ;; 100_h1) fig=fig5 f=100 h=$h1 ;; *) fig=fig6 f=100 h=$h05 ;; esac
  plot "${fig}_${c}_vs_fdm" overlay "$(csv hom${c}_fdm)" "$(csv hom${c}_E0.25)" "$(csv hom${c}_E0.5)" \
    "$(csv hom${c}_E1.0)" --labels "FDM" "HPM 0.25E" "HPM 0.5E" "HPM 1.0E" --window 0.05,0.2 \
    --size 1000x650 --title "vy at R1, $f Hz, h = $h m: HPM against the 4th-order FDM (dotted)"
  # (HPM first and FDM last: the overlay colours go by position, so each run keeps its colour)
  plot "${fig}_${c}_vs_exact" overlay "$(csv hom${c%_*}_exact)" "$(csv hom${c}_E0.25)" \
    "$(csv hom${c}_E0.5)" "$(csv hom${c}_E1.0)" "$(csv hom${c}_fdm)" \
    --labels "exact" "HPM 0.25E" "HPM 0.5E" "HPM 1.0E" "FDM" --window 0.05,0.2 \
    --size 1000x650 --title "vy at R1, $f Hz, h = $h m: HPM and FDM against the exact solution (dotted)"
done

drain
rm -f "$out"/scratch_*.png

# ---------------------------------------------------------------------------------------------
# Hill (paper Figs. 8-10): HPM for E_hat = 0.25 / 0.5 / 1.0 E (snapshots for 0.5 E) and the Q4
# FEM with element_size = spacing; one extra pair at half the spacing (HPM 0.5 E, FEM) checks
# how far the reference itself is converged.
rcv=behind_hill
hs() { echo "--set particles.spacing=$1 --set fem.element_size=$1"; }
# shellcheck disable=SC2086,SC2046
{
  hpm hill_h1_E0.5 "$hill" $(hs $hh1) --set hpm.artificial_force=0.5
  for e in 0.25 1.0; do hpm "hill_h1_E$e" "$hill" $(hs $hh1) --set hpm.artificial_force=$e $nosnap; done
  fem hill_h1_fem "$hill" $(hs $hh1) $nosnap
  hpm hill_h05_E0.5 "$hill" $(hs $hh05) --set hpm.artificial_force=0.5 $nosnap
  # Not in the paper: the same with particles on the curved surface itself.
  hpm hill_h1_E0.5_conf "$hill" $(hs $hh1) --set hpm.artificial_force=0.5 --set particles.surface=conforming $nosnap
  fem hill_h05_fem "$hill" $(hs $hh05) $nosnap
}

# Windows at behind_hill: r = straight source-receiver distance, L = distance along the free
# surface (the profile) from the source's x to the receiver's x; tP = r/vp + t0, tS = r/vs + t0,
# tR = L/c_R + t0. "body" (P, the waves the hill converts, S onset) = [tP - 1.5/f0, tR - 1.5/f0],
# "surface" (Rayleigh) = [tR - 1.5/f0, tR + 1.5/f0], f0 = 50 Hz, t0 = 0.024 s.
# shellcheck disable=SC2046
set -- $(header_xy "$(csv hill_h1_E0.5)" used_position_m) $(header_xy "$(csv hill_h1_E0.5)" source_position_m)
r_hill=$(awk -v a="$1" -v b="$2" -v c="$3" -v d="$4" 'BEGIN { printf "%.3f", sqrt((a-c)^2 + (b-d)^2) }')
L_hill=$(awk -F '[,[:space:]]+' -v xa="$3" -v xb="$1" '
  BEGIN { if (xa > xb) { t = xa; xa = xb; xb = t } }
  /^[[:space:]]*#/ || $1 !~ /^-?[0-9.]+$/ { next }
  { x = $1 + 0; y = $2 + 0
    if (n++) {   # the part of segment (px,py)-(x,y) inside [xa, xb]
      lo = (px > xa) ? px : xa; hi = (x < xb) ? x : xb
      if (hi > lo) L += (hi - lo) * sqrt(1 + ((y - py) / (x - px))^2) }
    px = x; py = y }
  END { printf "%.3f", L }' "$profile")
f0=50 t0=0.024
tp=$(awk -v r="$r_hill" -v v=$vp -v t=$t0 'BEGIN { print r / v + t }')
ts=$(awk -v r="$r_hill" -v v=$vs -v t=$t0 'BEGIN { print r / v + t }')
tr=$(awk -v r="$L_hill" -v v=$cr -v t=$t0 'BEGIN { print r / v + t }')
b1=$(fmt "$(awk -v a="$tp" -v f=$f0 'BEGIN { print a - 1.5 / f }')")
r1=$(fmt "$(awk -v a="$tr" -v f=$f0 'BEGIN { print a - 1.5 / f }')")
r2=$(fmt "$(awk -v a="$tr" -v f=$f0 'BEGIN { print a + 1.5 / f }')")
printf 'hill\tbody\t%s\t%s\tr = %s m; tP = %s s, tS = %s s\n' "$b1" "$r1" "$r_hill" "$(fmt "$tp")" "$(fmt "$ts")" >>"$out/windows.tsv"
printf 'hill\tsurface\t%s\t%s\tL = %s m along the surface; tR = %s s\n' "$r1" "$r2" "$L_hill" "$(fmt "$tr")" >>"$out/windows.tsv"

for w in body surface; do
  # shellcheck disable=SC2046
  set -- $(awk -F '\t' -v w=$w '$1 == "hill" && $2 == w { print $3, $4 }' "$out/windows.tsv")
  for e in 0.25 0.5 1.0; do
    misfit hill_h1 "hill_h1_E$e" hill_h1_fem $w "$1" "$2" vx,vy
  done
  misfit hill_h1 hill_h1_E0.5 hill_h05_fem $w "$1" "$2" vx,vy
  misfit hill_h1 hill_h1_fem hill_h05_fem $w "$1" "$2" vx,vy
  misfit hill_h05 hill_h05_E0.5 hill_h05_fem $w "$1" "$2" vx,vy
  misfit hill_h1 hill_h1_E0.5_conf hill_h1_fem $w "$1" "$2" vx,vy
  misfit hill_h1 hill_h1_E0.5_conf hill_h05_fem $w "$1" "$2" vx,vy
done
# The Rayleigh wave's time shift against the FEM (within half a period).
# shellcheck disable=SC2046
set -- $(awk -F '\t' '$1 == "hill" && $2 == "surface" { print $3, $4 }' "$out/windows.tsv")
for e in 0.25 0.5 1.0 0.5_conf; do tshift hill_h1 "hill_h1_E$e" hill_h1_fem surface "$1" "$2" vx,vy 0.01; done

# Fig. 8: vy snapshots of the 0.5 E run; Fig. 9: particle motion at behind_hill in the Rayleigh
# window; Fig. 10: vy and vx at behind_hill against the FEM (dotted), whole record and Rayleigh
# window; and the record section of the three surface receivers.
for t in 0.1 0.15 0.2; do
  ms=$(awk -v t=$t 'BEGIN { printf "%d", t * 1000 + 0.5 }')
  plot "fig8_hill_snapshot_${ms}ms" snapshot "$runs/hill_h1_E0.5/snapshots/particles.pvd" --time $t \
    --range $range_hill --size 900x390 --title "vy (m/s) at $ms ms, HPM 0.5E, h = $hh1 m"
done
plot fig9_hodogram_behind_hill hodogram "$runs/hill_h1_E0.5" --receivers behind_hill \
  --window "$r1,$r2" --size 900x880 --title "HPM 0.5E, behind_hill, $r1-$r2 s"
plot fig9b_hodogram_behind_hill_fem hodogram "$runs/hill_h1_fem" --receivers behind_hill \
  --window "$r1,$r2" --size 900x880 --title "FEM, behind_hill, $r1-$r2 s"
hill_traces="$(csv hill_h1_fem) $(csv hill_h1_E0.25) $(csv hill_h1_E0.5) $(csv hill_h1_E1.0)"
# shellcheck disable=SC2086,SC2046
{
  plot fig10a_hill_vy_vs_fem overlay $hill_traces --labels "FEM" "HPM 0.25E" "HPM 0.5E" "HPM 1.0E" \
    --component vy --window "$b1,$hill_end" --size 1000x650 \
    --title "vy at behind_hill: HPM against the Q4 FEM (dotted), h = $hh1 m"
  plot fig10b_hill_vx_vs_fem overlay $hill_traces --labels "FEM" "HPM 0.25E" "HPM 0.5E" "HPM 1.0E" \
    --component vx --window "$b1,$hill_end" --size 1000x650 \
    --title "vx at behind_hill: HPM against the Q4 FEM (dotted), h = $hh1 m"
  plot fig10c_hill_vy_rayleigh overlay $hill_traces --labels "FEM" "HPM 0.25E" "HPM 0.5E" "HPM 1.0E" \
    --component vy --window "$r1,$r2" --size 1000x650 \
    --title "vy at behind_hill, Rayleigh window $r1-$r2 s"
  plot fig10d_hill_convergence overlay "$(csv hill_h05_fem)" "$(csv hill_h1_fem)" "$(csv hill_h1_E0.5)" \
    "$(csv hill_h05_E0.5)" "$(csv hill_h1_E0.5_conf)" \
    --labels "FEM h/2" "FEM h" "HPM 0.5E h" "HPM 0.5E h/2" "HPM 0.5E conforming h" --component vy \
    --window "$b1,$hill_end" --size 1000x650 \
    --title "vy at behind_hill: FEM at h/2 = $hh05 m (dotted) against FEM and HPM at h and h/2"
}
plot fig7_hill_section section "$runs/hill_h1_E0.5" --component vy --speeds $vp,$vs,$cr --t0 $t0 \
  --window 0,$hill_end --size 1000x650

drain
t_end=$(now)
printf 'total_seconds=%s\n' "$(elapsed "$t_start" "$t_end")" >>"$out/meta.env"
log "all runs, misfits and figures in $(elapsed "$t_start" "$t_end") s; writing the report"
"$python" "$here/make_report.py" "$out"
