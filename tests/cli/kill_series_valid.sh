#!/bin/sh
# A run killed with SIGKILL leaves valid outputs: the .pvd parses and lists only complete files
# (no .tmp), each loads with meshio (check_series_meshio.py --killed) and in ParaView
# (pvbatch, when installed), the seismograms parse, summary.json is valid JSON saying "running".
#   kill_series_valid.sh EXE SCENE WORK METHOD PYTHON TESTS_PYTHON_DIR
# The kill comes once 2 snapshots are listed, at the moment a .tmp file (a snapshot or the .pvd
# being written) is seen, so it usually lands inside a write. The run is far longer than any
# machine needs to get there (it would take minutes here): its end can never come first.
set -u
exe=$1; scene=$2; work=$3; method=$4; python=$5; pydir=$6
case $method in
  hpm) name=particles; every=0.5 ;;   # ~0.1 s of wall time between snapshots here
  fdm) name=grid; every=0.5 ;;
  fem) name=mesh; every=0.25 ;;
  *) echo "unknown method $method"; exit 2 ;;
esac
duration=1000
# Snapshots ~0.1 s apart (every few steps would write ~100 MB/s here: stepping 10^4 points
# takes 0.1 ms, a snapshot 5-20 ms).
# Passive OpenMP waits: spinning threads crawl when other jobs share the cores.
OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
export OMP_WAIT_POLICY
rm -rf "$work"
mkdir -p "$work"
"$exe" run "$scene" --method "$method" --out "$work" -q --set particles.spacing=2 \
  --set fdm.spacing=2 --set fem.element_size=2 --set time.duration=$duration \
  --set output.snapshot_interval=$every 2>"$work.err" &
pid=$!
trap 'kill -9 $pid 2>/dev/null' EXIT
"$python" - "$work/snapshots" "$name" "$pid" <<'PY'
import glob, os, re, signal, sys, time
snaps, name, pid = sys.argv[1], sys.argv[2], int(sys.argv[3])
t0 = time.monotonic()

def listed():
    try:
        return len(re.findall(r"<DataSet ", open(f"{snaps}/{name}.pvd").read()))
    except OSError:
        return 0

def finished():  # the run is our shell's child: exited = zombie until the shell waits
    try:
        return open(f"/proc/{pid}/stat").read().split(")")[1].split()[0] in "ZX"
    except OSError:
        return True

while listed() < 2:
    if finished():
        sys.exit(f"the run ended after {time.monotonic() - t0:.1f} s, before the kill")
    time.sleep(0.02)
# Up to 1 s more for a write in progress, then kill regardless.
deadline, tmp = time.monotonic() + 1.0, []
while time.monotonic() < deadline and not tmp:
    tmp = glob.glob(f"{snaps}/*.tmp")
    if not tmp:
        time.sleep(0.0005)
os.kill(pid, signal.SIGKILL)
where = f"while {os.path.basename(tmp[0])} existed" if tmp else "between writes"
print(f"killed after {time.monotonic() - t0:.2f} s, {listed()} snapshots listed, {where}")
PY
watch=$?
wait $pid 2>/dev/null  # quiet: no "Killed" line
status=$?
trap - EXIT
fail=0
[ "$watch" -eq 0 ] || { echo "the watcher failed"; fail=1; }
[ "$status" -eq 137 ] || { echo "exit status $status, expected 137 (SIGKILL)"; cat "$work.err"; fail=1; }
[ "$fail" -eq 0 ] || exit 1
# The .pvd, every file it lists (.vtu), summary.json: meshio.
"$python" "$pydir/check_series_meshio.py" "$work" --killed || fail=1
# The seismograms are complete, parseable files (compare reads them strictly).
for csv in "$work"/seismograms/*.csv; do
  "$exe" compare "$csv" "$csv" --window 0,0.001 --max-shift 0 >/dev/null ||
    { echo "seismogram $csv unreadable"; fail=1; }
done
# ParaView loads the series as it is: every listed step, finite, non-zero at the last.
steps=$(grep -c '<DataSet ' "$work/snapshots/$name.pvd")
"$pydir/run_pvbatch.sh" "$pydir/pvbatch_series.py" "$work/snapshots/$name.pvd" --steps "$steps" --nonzero
pv=$?
if [ "$pv" -eq 77 ]; then
  echo "(ParaView is not installed: the series was checked with meshio only)"
elif [ "$pv" -ne 0 ]; then
  fail=1
fi
[ "$fail" -eq 0 ] && rm -rf "$work" "$work.err"  # passed: the scratch run is not needed
exit $fail
