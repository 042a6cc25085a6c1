#!/bin/sh
# Continuing a run to another end time: `hpmseis run --resume DIR --set time.duration=T` on a
# completed run (from DIR/checkpoint/final.bin) and on a run stopped by SIGTERM (from its
# checkpoint) gives outputs byte-identical to a run made with duration T from the start with the
# same dt (the default dt depends on the duration, so the continued run keeps the dt it had and
# the reference sets it: time.dt = the first run's duration / n_steps, to the last bit):
# seismograms (CSV, SU, SAC), energy.csv and every snapshot file and the .pvd. Then what is
# refused: other --set keys, a plain --resume of a completed run, an end before the state, an
# interval cut to a run's length, and a completed run that kept no final state. A continued
# run that is stopped resumes plainly to its new end with the kept dt.
#   extend_bitwise.sh EXE SCENE PYTHON WORK [hpmseis run options...]
set -u
exe=$1; scene=$2; python=$3; work=$4; shift 4
OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive}
export OMP_WAIT_POLICY
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
t1=0.2
t2=0.5

# (summary.json prints 12 digits: enough to tell that dt is kept, not to set it.)
# dt of the run in DIR (default dt: its duration / n_steps, exact as a double) for --set.
dt_of() {
  "$python" -c "import json,sys; j=json.load(open(sys.argv[1]+'/summary.json')); print(repr($2 / j['n_steps']))" "$1"
}
compare() {
  ref=$1; dir=$2; what=$3
  count=0
  for f in $(cd "$ref" && find . -type f ! -name run.log ! -name summary.json ! -path './checkpoint/*' | sort); do
    cmp -s "$ref/$f" "$dir/$f" || fail "$what: $f differs from the run made with that duration"
    count=$((count + 1))
  done
  extra=$(cd "$dir" && find . -type f ! -name run.log ! -name summary.json ! -path './checkpoint/*' | wc -l)
  [ "$extra" -eq "$count" ] || fail "$what: $extra output files, the reference has $count"
  ref_end=$(grep -o '"end_time": [0-9.e-]*' "$ref/summary.json")
  [ "$ref_end" = "$(grep -o '"end_time": [0-9.e-]*' "$dir/summary.json")" ] || fail "$what: another end time"
  grep -q '"status": "completed"' "$dir/summary.json" || fail "$what: summary.json is not completed"
  grep -q '"resumed_from_step"' "$dir/summary.json" || fail "$what: summary.json lacks resumed_from_step"
  [ -f "$dir/checkpoint/final.bin" ] || fail "$what: no final state kept for a further extension"
  [ -e "$dir/checkpoint/state.bin" ] && fail "$what: the checkpoint is still there after completion"
  echo "$what: $count files identical to the run made with that duration and dt from the start"
}
same_dt() {
  a=$("$python" -c "import json,sys; print(repr(json.load(open(sys.argv[1]))['dt']))" "$1")
  b=$("$python" -c "import json,sys; print(repr(json.load(open(sys.argv[1]))['dt']))" "$2/summary.json")
  [ "$a" = "$b" ] || fail "dt $b of the continued run is not the first run's $a"
}

# 1. A completed run of t1, continued to t2.
"$exe" run "$scene" --out "$work/done" -q "$@" --set time.duration=$t1 || fail "the first run failed"
[ -f "$work/done/checkpoint/final.bin" ] || fail "a completed run kept no final state"
[ -e "$work/done/checkpoint/state.bin" ] && fail "a completed run left its checkpoint"
cp "$work/done/summary.json" "$work/done.summary.json"
"$exe" run "$scene" --out "$work/ref1" -q "$@" --set time.duration=$t2 \
  --set time.dt="$(dt_of "$work/done" $t1)" || fail "the reference run failed"
"$exe" run --resume "$work/done" -q --set time.duration=$t2 || fail "continuing the completed run failed"
compare "$work/ref1" "$work/done" "completed run continued"
same_dt "$work/done.summary.json" "$work/done"
grep -q "continued    from step" "$work/done/run.log" || fail "run.log does not say the run was continued"
grep -q '"continued_from_n_steps"' "$work/done/summary.json" || fail "summary.json lacks continued_from_n_steps"

# 2. A run planned for 10 s, stopped by SIGTERM after its first checkpoint (every 10 steps: it
# cannot end first), continued to t2 instead.
"$exe" run "$scene" --out "$work/stopped" -q "$@" --set time.duration=10 --set checkpoint.every_steps=10 &
pid=$!
n=0
while [ ! -f "$work/stopped/checkpoint/state.bin" ]; do
  sleep 0.01
  n=$((n + 1))
  [ $n -gt 6000 ] && { kill -9 $pid; fail "no checkpoint after 60 s"; }
  kill -0 $pid 2>/dev/null || fail "the 10 s run ended before its first checkpoint"
done
kill -TERM $pid
wait $pid
[ $? -eq 143 ] || fail "the stopped run: exit status, expected 143"
dt2=$(dt_of "$work/stopped" 10)
"$exe" run "$scene" --out "$work/ref2" -q "$@" --set time.duration=$t2 --set time.dt="$dt2" ||
  fail "the second reference run failed"
"$exe" run --resume "$work/stopped" -q --set time.duration=$t2 --threads 1 || fail "continuing the stopped run failed"
compare "$work/ref2" "$work/stopped" "stopped run continued to another end"

# 2b. That run continued again, to t3 = 2 s (about 3000 steps more), stopped by SIGTERM after its
# first checkpoint, and resumed plainly: it keeps dt and its new end through the stop.
t3=2
"$exe" run --resume "$work/stopped" -q --set time.duration=$t3 &
pid=$!
n=0
while [ ! -f "$work/stopped/checkpoint/state.bin" ]; do
  sleep 0.01
  n=$((n + 1))
  [ $n -gt 6000 ] && { kill -9 $pid; fail "no checkpoint of the continued run after 60 s"; }
  kill -0 $pid 2>/dev/null || fail "the continued run ended before its first checkpoint"
done
kill -TERM $pid
wait $pid
[ $? -eq 143 ] || fail "the continued run stopped by SIGTERM: exit status, expected 143"
"$exe" run --resume "$work/stopped" -q || fail "resuming the stopped continued run failed"
"$exe" run "$scene" --out "$work/ref3" -q "$@" --set time.duration=$t3 --set time.dt="$dt2" ||
  fail "the third reference run failed"
compare "$work/ref3" "$work/stopped" "continued run stopped and resumed"

# 3. Refusals: exit 2, one error line, and the run left as it was.
refuse() {
  regex=$1; dir=$2; shift 2
  before=$(cd "$dir" && find . -type f ! -name lock ! -path ./checkpoint/scene.toml | sort | xargs sha256sum)
  "$@" >/dev/null 2>"$work/err"
  rc=$?
  [ "$rc" -eq 2 ] || fail "$*: exit status $rc, expected 2: $(cat "$work/err")"
  [ "$(wc -l <"$work/err")" -eq 1 ] || fail "$*: expected one error line: $(cat "$work/err")"
  grep -Eq -- "^hpmseis: error: .*$regex" "$work/err" || fail "$*: stderr does not match /$regex/: $(cat "$work/err")"
  # (checkpoint/scene.toml is the copy every resume reads the scene from)
  [ "$before" = "$(cd "$dir" && find . -type f ! -name lock ! -path ./checkpoint/scene.toml | sort | xargs sha256sum)" ] ||
    fail "$*: changed $dir"
  echo "refused: $(cat "$work/err")"
}
refuse "--set particles.spacing=2: only time.duration can be set with --resume" "$work/done" \
  "$exe" run --resume "$work/done" --set time.duration=0.6 --set particles.spacing=2
refuse "the run completed .*give --set time.duration=T" "$work/done" "$exe" run --resume "$work/done"
refuse "--set time.duration=0.4: the run ended at t = 0.5[0-9]* s .step [0-9]+, dt = [0-9.e-]+ s.; give a time.duration beyond it" "$work/done" \
  "$exe" run --resume "$work/done" --set time.duration=0.4
"$exe" run "$scene" --out "$work/cut" -q "$@" --set time.duration=$t1 --set output.snapshot_interval=0.3 ||
  fail "the run with a long snapshot interval failed"
refuse "output.snapshot_interval gives every [0-9]+ steps in the longer run but gave every [0-9]+" "$work/cut" \
  "$exe" run --resume "$work/cut" --set time.duration=$t2
"$exe" run "$scene" --out "$work/nofinal" -q "$@" --set time.duration=$t1 --set checkpoint.keep_final=false ||
  fail "the run with keep_final = false failed"
[ -e "$work/nofinal/checkpoint" ] && fail "keep_final = false: the checkpoint directory is still there"
refuse "there is no checkpoint .* nor the final state of a completed run" "$work/nofinal" \
  "$exe" run --resume "$work/nofinal" --set time.duration=$t2
echo "continuing runs: bitwise, and refused where it cannot be"
