#!/bin/sh
# OpenMP's passive waiting is hpmseis's default: with OMP_WAIT_POLICY unset, `hpmseis run` and
# `particlize` start the program again once with OMP_WAIT_POLICY=passive before libgomp's
# threads exist (other commands do no OpenMP work and are not restarted). Checked where
# libgomp itself says what it took (OMP_DISPLAY_ENV=verbose prints its settings when it loads:
# the first process spins 300000 times, the restarted one 0, and there is no third), in the
# run's summary.json and run.log, with argv (spaces, quotes) and the exit status unchanged. A
# user's OMP_WAIT_POLICY or GOMP_SPINCOUNT is kept (libgomp loads once).
#   wait_policy.sh EXE SCENE WORK
set -u
exe=$1; scene=$2; work=$3
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
spins() { grep -o "GOMP_SPINCOUNT = '[0-9]*'" "$1" | tr -d "'" | awk '{print $3}' | tr '\n' ' '; }

env -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT OMP_DISPLAY_ENV=verbose "$exe" run "$scene" --dry-run \
  --set time.duration=0.005 >"$work/out" 2>"$work/err" || fail "run --dry-run failed"
[ "$(spins "$work/err")" = "300000 0 " ] || fail "unset: libgomp spin counts '$(spins "$work/err")', expected '300000 0 ' (one restart, passive)"
grep -q "OMP_WAIT_POLICY=passive" "$work/out" || fail "unset: the banner does not say passive"
env -u GOMP_SPINCOUNT OMP_WAIT_POLICY=active OMP_DISPLAY_ENV=verbose "$exe" run "$scene" --dry-run \
  -q --set time.duration=0.005 2>"$work/err" || fail "active: run --dry-run failed"
[ "$(spins "$work/err")" = "30000000000 " ] || fail "active: spin counts '$(spins "$work/err")', expected the user's active policy only"
env -u OMP_WAIT_POLICY GOMP_SPINCOUNT=1000 OMP_DISPLAY_ENV=verbose "$exe" run "$scene" --dry-run \
  -q --set time.duration=0.005 2>"$work/err" || fail "GOMP_SPINCOUNT: run --dry-run failed"
[ "$(spins "$work/err")" = "1000 " ] || fail "GOMP_SPINCOUNT=1000: spin counts '$(spins "$work/err")', expected the user's 1000 only"
# Commands without OpenMP work are not restarted (no second start-up).
env -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT OMP_DISPLAY_ENV=verbose "$exe" --version >"$work/out" 2>"$work/err" ||
  fail "--version failed"
[ "$(spins "$work/err")" = "300000 " ] || fail "--version: spin counts '$(spins "$work/err")', expected no restart"
grep -q "^hpmseis " "$work/out" || fail "--version printed $(cat "$work/out")"
echo "libgomp: passive after one restart of run when unset; the user's settings kept; --version not restarted"

# A run: the policy in run.log and summary.json; argv with spaces and quotes arrives intact.
out="$work/dir with spaces"
env -u OMP_WAIT_POLICY -u GOMP_SPINCOUNT "$exe" run "$scene" --out "$out" -q --set 'title="two  words"' \
  --set time.duration=0.005 || fail "the run failed"
grep -q '"omp_wait_policy": "passive"' "$out/summary.json" || fail "summary.json: $(grep omp_wait "$out/summary.json")"
grep -q '"title": "two  words"' "$out/summary.json" || fail "the title lost its spaces: $(grep title "$out/summary.json")"
grep -q "OMP_WAIT_POLICY=passive" "$out/run.log" || fail "run.log does not name the policy"
env OMP_WAIT_POLICY=active "$exe" run "$scene" --out "$work/active" -q --set time.duration=0.005 || fail "the active run failed"
grep -q '"omp_wait_policy": "active"' "$work/active/summary.json" || fail "the user's active policy was not kept"
# The exit status of bad input comes through the restart.
env -u OMP_WAIT_POLICY "$exe" run "$work/nope.toml" 2>"$work/err"
rc=$?
[ "$rc" -eq 2 ] || fail "bad input: exit status $rc, expected 2"
[ "$(wc -l <"$work/err")" -eq 1 ] || fail "bad input: $(cat "$work/err")"
echo "runs record the policy; argv and the exit status come through"
