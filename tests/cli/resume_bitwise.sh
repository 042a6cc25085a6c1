#!/bin/sh
# Checkpoint and resume: a run stopped by SIGTERM (checkpoint written, outputs closed,
# exit 143) and a run killed with SIGKILL (no warning; the last periodic checkpoint counts)
# each continue with `hpmseis run --resume DIR` to outputs byte-identical to an uninterrupted
# run: seismograms (CSV, SU, SAC), energy.csv and every snapshot file and .pvd.
#   resume_bitwise.sh EXE SCENE WORK [hpmseis run options...]
# The signals come while the run is stopped at a known step inside the time loop.
set -u
exe=$1; scene=$2; work=$3; shift 3
OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
export OMP_WAIT_POLICY
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }

"$exe" run "$scene" --out "$work/ref" -q "$@" || fail "the uninterrupted run failed"
[ -f "$work/ref/checkpoint/state.bin" ] && fail "a completed run left its checkpoint behind"

# Waits until process $1 is stopped (SIGSTOP) and returns 0, or returns 1 if it ended first.
wait_stopped() {
  while :; do
    state=$(sed 's/.*) //' "/proc/$1/stat" 2>/dev/null | cut -d' ' -f1)
    [ "$state" = T ] && return 0
    { [ -z "$state" ] || [ "$state" = Z ]; } && return 1
    sleep 0.01
  done
}

# Starts a run that checkpoints every 25 steps and suspends itself just before its second
# checkpoint (HPMSEIS_STOP_AT_CHECKPOINT, docs/scene.md), i.e. at step 50 with the outputs 25
# steps ahead of the checkpoint of step 25; sends signal $1 while it is stopped and lets it
# continue. The signal lands at the same step on any machine, however fast or busy.
interrupted_run() {
  sig=$1; dir=$2; shift 2
  HPMSEIS_STOP_AT_CHECKPOINT=2 "$exe" run "$scene" --out "$dir" -q "$@" \
    --set checkpoint.every_steps=25 &
  pid=$!
  wait_stopped $pid || { wait $pid; fail "the run ended (status $?) before its second checkpoint; lengthen it"; }
  [ -f "$dir/checkpoint/state.bin" ] || fail "no checkpoint when the run stopped at its second one"
  kill -"$sig" $pid
  kill -CONT $pid 2>/dev/null  # gone already after SIGKILL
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
interrupted_run TERM "$work/term" "$@"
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
# Stopped at the second checkpoint (step 50): the stop came after it, not before.
step=$(grep -o '"resumed_from_step": [0-9]*' "$work/term/summary.json" | grep -o '[0-9]*$')
[ "$step" -ge 50 ] || fail "SIGTERM: resumed from step $step, expected the stop at step 50 or after"

# SIGKILL: nothing is closed; the resumed run cuts every file back to the last checkpoint. It
# runs on one thread (the others on all cores): the results do not depend on the count.
interrupted_run KILL "$work/kill" "$@"
"$exe" run --resume "$work/kill" -q --threads 1 || fail "resume after SIGKILL (1 thread) failed"
compare "$work/kill" "SIGKILL + resume"
# Killed just before the second checkpoint: the resume started from the first (step 25) and cut
# the outputs written after it.
grep -Eq '"resumed_from_step": 25([^0-9]|$)' "$work/kill/summary.json" || fail "SIGKILL: not resumed from step 25"

# One run per directory: a resume while the run still writes is refused (exit 2, no damage).
# The run stops itself before its second checkpoint, holding the directory's lock.
HPMSEIS_STOP_AT_CHECKPOINT=2 "$exe" run "$scene" --out "$work/busy" -q "$@" \
  --set checkpoint.every_steps=25 &
pid=$!
wait_stopped $pid || fail "busy: the run ended before its second checkpoint"
"$exe" run --resume "$work/busy" -q 2>"$work/busy.err"
rc=$?
kill -TERM $pid
kill -CONT $pid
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
rm -rf "$work"  # passed: the scratch runs are not needed
