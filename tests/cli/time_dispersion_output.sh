#!/bin/sh
# output.remove_time_dispersion (docs/postproc.md): every seismogram NAME.csv gets a
# NAME.tdc.csv with the same header, columns and sample times, a note saying what was done,
# values that differ from the raw ones (and not otherwise), and the run's summary.json and
# run.log say so; without the option no .tdc.csv is written, and a new run without it removes
# an older run's .tdc.csv.
# With PYTHON and SCRIPTS (the folder of hpmseis_io.py): read_seismograms gives the raw files by
# receiver name, and the corrected ones with time_dispersion_removed=True.
#   time_dispersion_output.sh EXE SCENE WORK [PYTHON SCRIPTS]
set -u
exe=$1; scene=$2; work=$3; python=${4:-}; scripts=${5:-}
OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
export OMP_WAIT_POLICY
rm -rf "$work"
fail() { echo "FAIL: $*"; exit 1; }

"$exe" run "$scene" --out "$work" -q --set output.remove_time_dispersion=true ||
  fail "the run failed"
n=0
for raw in "$work"/seismograms/*.csv; do
  case "$raw" in *.tdc.csv) continue ;; esac
  name=$(basename "$raw" .csv)
  tdc="$work/seismograms/$name.tdc.csv"
  [ -f "$tdc" ] || fail "$name: no $name.tdc.csv"
  # Same comment lines (plus the note), header and sample times.
  grep '^#' "$raw" > "$work/raw_comments"
  grep '^#' "$tdc" | grep -v '^# time_dispersion: removed; Stormer-Verlet time dispersion removed' > "$work/tdc_comments"
  cmp -s "$work/raw_comments" "$work/tdc_comments" || fail "$name: the comments differ beyond the note"
  grep -q "^# time_dispersion: removed; .*the raw trace is $name.csv" "$tdc" || fail "$name: no note"
  [ "$(grep -v '^#' "$raw" | head -n1)" = "$(grep -v '^#' "$tdc" | head -n1)" ] || fail "$name: header differs"
  [ "$(grep -vc '^#' "$raw")" -eq "$(grep -vc '^#' "$tdc")" ] || fail "$name: row count differs"
  grep -v '^#' "$raw" | cut -d, -f1 > "$work/raw_t"
  grep -v '^#' "$tdc" | cut -d, -f1 > "$work/tdc_t"
  cmp -s "$work/raw_t" "$work/tdc_t" || fail "$name: sample times differ"
  # Every column changed somewhere (a copy of the raw file, or a column left out, fails).
  cols=$(grep -v '^#' "$raw" | head -n1 | tr ',' ' ' | wc -w)
  c=2
  while [ $c -le "$cols" ]; do
    grep -v '^#' "$raw" | cut -d, -f$c > "$work/raw_c"
    grep -v '^#' "$tdc" | cut -d, -f$c > "$work/tdc_c"
    cmp -s "$work/raw_c" "$work/tdc_c" && fail "$name: column $c is unchanged"
    c=$((c + 1))
  done
  n=$((n + 1))
done
[ "$n" -gt 0 ] || fail "no seismograms"
grep -q '"time_dispersion_removed"' "$work/summary.json" || fail "summary.json lacks time_dispersion_removed"
grep -q "\"files\": $n" "$work/summary.json" || fail "summary.json does not count $n files"
grep -q "^time dispersion removed from $n seismograms (NAME.tdc.csv" "$work/run.log" || fail "run.log does not say so"
grep -q "^  output .*; at the end also NAME.tdc.csv, without Verlet's time dispersion" "$work/run.log" ||
  fail "the banner does not announce it"
if [ -n "$python" ]; then
  "$python" - "$scripts" "$work" "$n" <<'EOF' || fail "hpmseis_io.read_seismograms"
import sys
sys.path.insert(0, sys.argv[1])
import hpmseis_io as hio
raw = hio.read_seismograms(sys.argv[2])
tdc = hio.read_seismograms(sys.argv[2], time_dispersion_removed=True)
n = int(sys.argv[3])
assert len(raw) == n and len(tdc) == n, (sorted(raw), sorted(tdc))
assert sorted(raw) == sorted(tdc) and not any(k.endswith(".tdc") for k in raw), sorted(raw)
for k in raw:
    assert raw[k].path.endswith(k + ".csv") and tdc[k].path.endswith(k + ".tdc.csv")
    assert "time_dispersion" in " ".join(tdc[k].comments)
EOF
fi

# Without the option, over the same directory (--overwrite): no .tdc.csv (an older run's
# are removed).
"$exe" run "$scene" --out "$work" -q --overwrite || fail "the run without the option failed"
ls "$work"/seismograms/*.tdc.csv >/dev/null 2>&1 && fail "a run without the option left .tdc.csv files"
grep -q '"time_dispersion_removed"' "$work/summary.json" && fail "summary.json names a correction not done"
grep -q "NAME.tdc.csv" "$work/run.log" && fail "run.log announces a correction not done"
echo "ok: $n corrected seismograms"
