#!/bin/sh
# Checkpoint and resume (issue 8): a run stopped by SIGTERM (checkpoint written, outputs closed,
# exit 143) and a run killed with SIGKILL (no warning; the last periodic checkpoint counts)
# each continue with `hpmseis run --resume DIR` to outputs byte-identical to an uninterrupted
# run: seismograms (CSV, SU, SAC), energy.csv and every snapshot file and .pvd.
#   resume_bitwise.sh EXE SCENE WORK [hpmseis run options...]
# The signals come once the first checkpoint exists, so they land inside the time loop.
set -u
exe=$1; scene=$2; work=$3; shift 3
OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
export OMP_WAIT_POLICY
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

"$exe" run "$scene" --out "$work/ref" -q "$@" || fail "the uninterrupted run failed"
[ -f "$work/ref/checkpoint/state.bin" ] && fail "a completed run left its checkpoint behind"

# Starts a checkpointing run, waits for its first checkpoint plus $2 s, sends signal $1.
interrupted_run() {
  sig=$1; extra=$2; dir=$3; shift 3
  "$exe" run "$scene" --out "$dir" -q "$@" --set checkpoint.every_steps=25 &
  pid=$!
  n=0
  while [ ! -f "$dir/checkpoint/state.bin" ]; do
    sleep 0.01
    n=$((n + 1))
    [ $n -gt 6000 ] && { kill -9 $pid; fail "no checkpoint after 60 s"; }
    kill -0 $pid 2>/dev/null || fail "the run ended before its first checkpoint; lengthen it"
  done
  sleep "$extra"
  kill -"$sig" $pid 2>/dev/null || fail "the run ended before the $sig; lengthen it"
  wait $pid
  rc=$?
}

compare() {
  dir=$1; what=$2
  count=0
  for f in $(cd "$work/ref" && find . -type f ! -name run.log ! -name summary.json ! -path './checkpoint/*' | sort); do
    cmp -s "$work/ref/$f" "$dir/$f" || fail "$what: $f differs from the uninterrupted run"
    count=$((count + 1))
  done
  extra=$(cd "$dir" && find . -type f ! -name run.log ! -name summary.json ! -path './checkpoint/*' | wc -l)
  [ "$extra" -eq "$count" ] || fail "$what: $extra output files, the uninterrupted run has $count"
  grep -q '"status": "completed"' "$dir/summary.json" || fail "$what: summary.json is not completed"
  grep -q '"resumed_from_step"' "$dir/summary.json" || fail "$what: summary.json lacks resumed_from_step"
  [ -e "$dir/checkpoint/state.bin" ] && fail "$what: the checkpoint is still there after completion"
  echo "$what: $count files identical ($(grep -o '"resumed_from_step": [0-9]*' "$dir/summary.json"))"
}

# SIGTERM: exit 143, an "interrupted" summary naming the checkpoint, closed valid outputs.
interrupted_run TERM 0.05 "$work/term" "$@"
[ "$rc" -eq 143 ] || fail "SIGTERM: exit status $rc, expected 143"
grep -q '"status": "interrupted"' "$work/term/summary.json" || fail "SIGTERM: summary.json not 'interrupted'"
grep -q '"signal": "SIGTERM"' "$work/term/summary.json" || fail "SIGTERM: summary.json lacks the signal"
grep -q "INTERRUPTED    by SIGTERM" "$work/term/run.log" || fail "SIGTERM: run.log does not say so"
grep -q -- "--resume $work/term" "$work/term/run.log" || fail "SIGTERM: run.log does not say how to resume"
# Closed validly: the SU / SAC files of the samples so far exist, the .pvd lists written files.
for f in $(cd "$work/ref" && find . -name '*.su' -o -name '*.sac'); do
  [ -s "$work/term/$f" ] || fail "SIGTERM: $f was not written on the way out"
done
for pvd in "$work"/term/snapshots/*.pvd; do
  [ -f "$pvd" ] || continue
  for f in $(grep -o 'file="[^"]*"' "$pvd" | sed 's/file="//; s/"//'); do
    [ -s "$work/term/snapshots/$f" ] || fail "SIGTERM: $pvd lists $f, which is missing"
  done
done
"$exe" run --resume "$work/term" -q || fail "resume after SIGTERM failed"
compare "$work/term" "SIGTERM + resume"

# SIGKILL: nothing is closed; the resumed run cuts every file back to the last checkpoint. It
# runs on one thread (the others on all cores): the results do not depend on the count.
interrupted_run KILL 0.1 "$work/kill" "$@"
"$exe" run --resume "$work/kill" -q --threads 1 || fail "resume after SIGKILL (1 thread) failed"
compare "$work/kill" "SIGKILL + resume"

# One run per directory: a resume while the run still writes is refused (exit 2, no damage).
"$exe" run "$scene" --out "$work/busy" -q "$@" --set checkpoint.every_steps=25 --set time.duration=2 &
pid=$!
while [ ! -f "$work/busy/checkpoint/state.bin" ]; do
  sleep 0.01
  kill -0 $pid 2>/dev/null || fail "busy: the run ended before its first checkpoint"
done
"$exe" run --resume "$work/busy" -q 2>"$work/busy.err"
rc=$?
kill -TERM $pid 2>/dev/null
wait $pid
[ "$rc" -eq 2 ] || fail "a resume of a directory in use: exit status $rc, expected 2"
grep -q "is in use by process $pid" "$work/busy.err" || fail "busy: $(cat "$work/busy.err")"
# Outputs changed since the checkpoint: one clear error, nothing touched.
rm -f "$work/busy/energy.csv"
"$exe" run --resume "$work/busy" -q 2>"$work/busy.err"
rc=$?
[ "$rc" -eq 2 ] || fail "a resume with energy.csv deleted: exit status $rc, expected 2"
grep -q "energy.csv is missing since the checkpoint" "$work/busy.err" || fail "changed outputs: $(cat "$work/busy.err")"
echo "busy directory and changed outputs refused"
