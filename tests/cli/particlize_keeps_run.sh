#!/bin/sh
# `hpmseis particlize` and `hpmseis run` sent to the same directory (the samples give both the
# same output.directory) do not clobber each other's files: particlize writes particles.vtu,
# particles.vtu, particlize.log and particlize.json; the run's summary.json and run.log stay
# byte-identical.
#   particlize_keeps_run.sh EXE SCENE WORK
set -u
exe=$1; scene=$2; work=$3
rm -rf "$work"
fail() { echo "FAIL: $*"; exit 1; }
"$exe" run "$scene" --out "$work" -q --set time.duration=0.005 || fail "the run failed"
before=$(cd "$work" && find . -type f ! -path './checkpoint/*' | sort | xargs sha256sum)
"$exe" particlize "$scene" --out "$work" -q || fail "particlize failed"
after=$(cd "$work" && find . -type f ! -path './checkpoint/*' ! -name 'particles.vt?' ! -name 'particlize.*' | sort | xargs sha256sum)
[ "$before" = "$after" ] || { echo "before: $before"; echo "after: $after"; fail "particlize changed the run's files"; }
grep -q '"n_particles": 40000' "$work/particlize.json" || fail "particlize.json lacks n_particles"
grep -q '"n_free_surface": 796' "$work/particlize.json" || fail "particlize.json lacks n_free_surface"
grep -q '"status": "completed"' "$work/summary.json" || fail "the run's summary.json is not the run's"
for f in particles.vtu particlize.log; do [ -s "$work/$f" ] || fail "no $f"; done
# And the other way round: a run into a directory with particlize's files keeps them.
rm -rf "$work.2"
"$exe" particlize "$scene" --out "$work.2" -q || fail "particlize failed"
before=$(cd "$work.2" && sha256sum particles.vtu particlize.log particlize.json)
"$exe" run "$scene" --out "$work.2" -q --set time.duration=0.005 || fail "a run after particlize was refused or failed"
[ "$before" = "$(cd "$work.2" && sha256sum particles.vtu particlize.log particlize.json)" ] ||
  fail "the run changed particlize's files"
echo "run and particlize keep each other's files"
