#!/bin/sh
# hpm.active_region (skip particles whose two neighbour rings are still at rest) must not change
# a single bit: every seismogram, the energy history and every snapshot equal those of a run
# that updates every particle, and the run must really have skipped something.
#   active_region_bitwise.sh HPMSEIS SCENE WORK [--set ...]
set -eu
exe=$1
scene=$2
work=$3
shift 3
rm -rf "$work"
"$exe" run "$scene" --out "$work/on" -q --set hpm.active_region=true "$@"
"$exe" run "$scene" --out "$work/off" -q --set hpm.active_region=false "$@"
n=0
for f in $(cd "$work/off" && find seismograms snapshots -type f | sort) energy.csv; do
  cmp "$work/on/$f" "$work/off/$f"
  n=$((n + 1))
done
[ -e "$work/on/snapshots" ] || { echo "no snapshots were written"; exit 1; }
fraction=$(sed -n 's/.*"updated_fraction": \([0-9.eE+-]*\).*/\1/p' "$work/on/summary.json")
[ -n "$fraction" ] || { echo "summary.json lacks active_region.updated_fraction"; exit 1; }
if grep -q '"updated_fraction"' "$work/off/summary.json"; then
  echo "the run without the active region reports skipped particle-steps"; exit 1
fi
grep -q '"active_region": false' "$work/off/summary.json" || {
  echo "summary.json of the run without the active region lacks hpm.active_region = false"; exit 1; }
awk -v f="$fraction" 'BEGIN { exit !(f > 0 && f < 0.95) }' || {
  echo "updated fraction $fraction: the test run skipped (almost) nothing"; exit 1; }
echo "identical: $n files with and without the active region (computed $fraction of the particle-steps)"
