#!/bin/sh
# Running `hpmseis run SCENE --out DIR` again on a directory that holds a run never destroys it:
# a run stopped by SIGTERM (with its checkpoint), a completed run and a failed run are each
# refused (exit 2, one error naming what DIR holds and offering --resume / --overwrite) and left
# byte for byte as they were; --overwrite is refused too while another run writes DIR; and
# --overwrite replaces a run that nobody is writing.
#   rerun_keeps_run.sh EXE SCENE UNSTABLE_SCENE WORK
# The interrupted run is planned for 20 s of simulated time (tens of thousands of steps) and is
# stopped once its first checkpoint (every 10 steps) exists, so it cannot end on its own first.
# OMP_WAIT_POLICY is unset: hpmseis starts itself again with the passive policy, and the
# signal, the exit status and the lock's process id must still be those of the process started.
set -u
exe=$1; scene=$2; unstable=$3; work=$4
unset OMP_WAIT_POLICY
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
dir=$work/ck
long="--set time.duration=20 --set checkpoint.every_steps=10 --set particles.spacing=2"

# Waits (up to 60 s) for FILE while process PID lives.
wait_for() {
  n=0
  while [ ! -f "$1" ]; do
    sleep 0.01
    n=$((n + 1))
    [ $n -gt 6000 ] && { kill -9 "$2"; fail "no $1 after 60 s"; }
    kill -0 "$2" 2>/dev/null || fail "the run ended before writing $1"
  done
}
# Every file under DIR with its checksum (the lock file too).
fingerprint() { (cd "$1" && find . -type f | sort | xargs sha256sum); }
# Runs the command, expects exit 2, one error line matching $1, and DIR unchanged.
refused() {
  regex=$1; shift
  before=$(fingerprint "$dir")
  "$@" >"$work/out" 2>"$work/err"
  rc=$?
  [ "$rc" -eq 2 ] || fail "exit status $rc, expected 2: $(cat "$work/err")"
  [ "$(wc -l <"$work/err")" -eq 1 ] || fail "expected one error line: $(cat "$work/err")"
  grep -Eq -- "^hpmseis: error: .*$regex" "$work/err" || fail "stderr does not match /$regex/: $(cat "$work/err")"
  [ "$before" = "$(fingerprint "$dir")" ] || fail "the refused run changed $dir"
  echo "refused: $(cat "$work/err")"
}

# 1. A run stopped by SIGTERM after its first checkpoint.
"$exe" run "$scene" --out "$dir" -q $long &
pid=$!
wait_for "$dir/checkpoint/state.bin" $pid
kill -TERM $pid
wait $pid
rc=$?
[ "$rc" -eq 143 ] || fail "SIGTERM: exit status $rc, expected 143"
grep -q '"status": "interrupted"' "$dir/summary.json" || fail "summary.json is not 'interrupted'"
[ -s "$dir/seismograms/A.csv" ] || fail "no seismogram written"
refused "holds a run that stopped before its end, with a checkpoint .*checkpoint/state.bin.*hpmseis run --resume .*ck, give --overwrite" \
  "$exe" run "$scene" --out "$dir" -q $long
refused "holds a run that stopped" "$exe" run "$scene" --out "$dir" -q --method fdm

# 2. --overwrite on a directory in use: a resume of it runs (its lock holds the process id).
"$exe" run --resume "$dir" -q &
pid=$!
n=0
until [ "$(cat "$dir/checkpoint/lock" 2>/dev/null)" = "$pid" ]; do
  sleep 0.01
  n=$((n + 1))
  [ $n -gt 6000 ] && { kill -9 $pid; fail "the resume did not take the lock in 60 s"; }
  kill -0 $pid 2>/dev/null || fail "the resume ended early"
done
"$exe" run "$scene" --out "$dir" -q --overwrite 2>"$work/err"
rc=$?
kill -TERM $pid
wait $pid
rc_resume=$?
[ "$rc" -eq 2 ] || fail "--overwrite of a directory in use: exit status $rc, expected 2"
grep -q "is in use by process $pid" "$work/err" || fail "busy: $(cat "$work/err")"
[ "$rc_resume" -eq 143 ] || fail "the resume stopped by SIGTERM: exit status $rc_resume, expected 143"
[ -f "$dir/checkpoint/state.bin" ] || fail "the checkpoint is gone after the refused --overwrite"
echo "--overwrite refused while a resume writes the directory"

# 3. --overwrite replaces the stopped run: a short run completes in its place.
"$exe" run "$scene" --out "$dir" -q --overwrite --set time.duration=0.01 || fail "--overwrite failed"
grep -q '"status": "completed"' "$dir/summary.json" || fail "--overwrite: summary.json is not 'completed'"
[ -e "$dir/checkpoint/state.bin" ] && fail "--overwrite left the old checkpoint"
grep -q "INTERRUPTED" "$dir/run.log" && fail "--overwrite kept the old run.log"
rows=$(grep -vc '^#' "$dir/seismograms/A.csv")
steps=$(sed -n 's/^ *"steps_done": \([0-9]*\),*$/\1/p' "$dir/summary.json")
[ -n "$steps" ] && [ "$rows" -eq $((steps + 2)) ] ||
  fail "--overwrite: A.csv has $rows lines, expected the header and the $((steps + 1)) samples of the new run"
echo "--overwrite replaced the stopped run"

# 4. A completed run is refused (and offered an extension), also with another scene.
refused "holds a completed run .*--overwrite.*hpmseis run --resume .*ck --set time.duration=T" \
  "$exe" run "$scene" --out "$dir" -q --set time.duration=0.01
refused "holds a completed run" "$exe" run "$unstable" --out "$dir" -q

# 5. A failed run (blow-up, exit 3) is refused.
"$exe" run "$unstable" --out "$work/failed" -q 2>/dev/null
rc=$?
[ "$rc" -eq 3 ] || fail "the unstable scene: exit status $rc, expected 3"
dir=$work/failed
refused "holds a run that failed" "$exe" run "$unstable" --out "$dir" -q
"$exe" run "$unstable" --out "$dir" -q --overwrite 2>/dev/null
[ $? -eq 3 ] || fail "--overwrite of a failed run: the rerun should fail again with 3"
echo "all refusals left the directories unchanged"
