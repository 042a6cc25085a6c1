#!/bin/sh
# `hpmseis run --dry-run` sets the run up, prints the banner (stability, dt, memory), the disk
# the outputs would take and a time estimate from a probe of a few steps, and writes nothing:
# no output directory, no default out/<stem>. A directory holding a run is refused as the run
# would be (exit 2), and with --overwrite the plan says it would be replaced, leaving it as it
# is. Each method. No timing is asserted, only that the estimate is made.
#   dry_run.sh EXE SCENE WORK
set -u
exe=$1; scene=$2; work=$3
rm -rf "$work"
mkdir -p "$work"
cd "$work" || exit 1
fail() { echo "FAIL: $*"; exit 1; }
for method in hpm fdm fem; do
  "$exe" run "$scene" --method $method --out plan --dry-run --set fem.element_size=2 >plan.out 2>plan.err ||
    fail "$method: exit status $?: $(cat plan.err)"
  [ -s plan.err ] && fail "$method: stderr: $(cat plan.err)"
  [ -e plan ] && fail "$method: --dry-run created the output directory"
  [ -z "$(ls -A . | grep -v '^plan\.')" ] || fail "$method: --dry-run wrote $(ls -A)"
  for pattern in "^  stability    " "^  time step    dt = " "^  memory       [0-9.]+ MB" \
                 "^  dry run      nothing is written: plan would be created" \
                 "^  disk         about [0-9.]+ [kMG]B of outputs .* and up to [0-9.]+ [kMG]B of checkpoints; [0-9.]+ GB free under " \
                 "^  time         about [0-9.]+ (s|min|h): set-up [0-9.]+ (s|min|h) \(measured\) \+ time loop [0-9.e+-]+ (s|min|h) \([0-9]+ steps x [0-9]+ [a-z ]+ at [0-9.e+]+ [a-z ]+-steps/s, measured over [0-9]+ steps on [0-9]+ threads now"; do
    grep -Eq -- "$pattern" plan.out || fail "$method: no line /$pattern/ in: $(cat plan.out)"
  done
  grep -Eq "^(done|timings) " plan.out && fail "$method: the dry run ran the time loop"
  echo "$method: $(grep '^  time    ' plan.out)"
done
# Without --out: the scene's default directory is not created either.
"$exe" run "$scene" --dry-run -q || fail "--dry-run without --out failed"
[ -z "$(ls -A | grep -v '^plan\.')" ] || fail "--dry-run without --out wrote $(ls -A)"
# A directory holding a run.
"$exe" run "$scene" --out done -q --set time.duration=0.005 || fail "the run failed"
before=$(cd done && find . -type f | sort | xargs sha256sum)
"$exe" run "$scene" --out done --dry-run >plan.out 2>plan.err
[ $? -eq 2 ] || fail "--dry-run on a run directory: expected exit status 2"
grep -q "holds a completed run" plan.err || fail "--dry-run on a run directory: $(cat plan.err)"
"$exe" run "$scene" --out done --dry-run --overwrite >plan.out 2>plan.err || fail "--dry-run --overwrite: $(cat plan.err)"
grep -q "dry run      nothing is written: done holds an earlier run, which --overwrite would replace" plan.out ||
  fail "--dry-run --overwrite: $(grep 'dry run' plan.out)"
[ "$before" = "$(cd done && find . -type f | sort | xargs sha256sum)" ] || fail "--dry-run changed the run directory"
"$exe" run --resume done --dry-run 2>plan.err
[ $? -eq 2 ] && grep -q "give no SCENE, --out, --method, --overwrite or --dry-run with --resume" plan.err ||
  fail "--dry-run with --resume: $(cat plan.err)"
echo "dry runs write nothing"
