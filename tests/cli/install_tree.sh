#!/bin/bash
# `cmake --install BUILD --prefix PREFIX` installs the program, its manual page, the bash
# completion, every sample and the docs, and what it installed works from there: the program
# runs, `man` finds the page under PREFIX/share/man, the completion completes, and the
# installed samples (with their relative files) run with the installed program.
#   install_tree.sh CMAKE BUILD_DIR SOURCE_DIR WORK
set -u
cmake=$1; build=$2; src=$3; work=$4
prefix=$work/prefix
rm -rf "$work"
mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
"$cmake" --install "$build" --prefix "$prefix" >"$work/install.log" || fail "cmake --install failed: $(cat "$work/install.log")"
exe=$prefix/bin/hpmseis
[ -x "$exe" ] || fail "no $exe"
"$exe" --version | grep -q "^hpmseis " || fail "the installed program does not run"
[ -f "$prefix/share/man/man1/hpmseis.1" ] || fail "no manual page"
MANWIDTH=100 man -M "$prefix/share/man" hpmseis 2>/dev/null | grep -q -- "--dry-run" ||
  fail "man -M PREFIX/share/man hpmseis does not show the page"
comp=$prefix/share/bash-completion/completions/hpmseis
[ -f "$comp" ] || fail "no bash completion"
got=$(source "$comp"; COMP_WORDS=("$exe" ru); COMP_CWORD=1; _hpmseis; echo "${COMPREPLY[*]}")
[ "$got" = run ] || fail "the installed completion of 'ru' gives '$got'"
# Every sample file, identical.
(cd "$src/samples" && find . -type f | sort) >"$work/src.list"
(cd "$prefix/share/hpmseis/samples" && find . -type f | sort) >"$work/inst.list"
diff "$work/src.list" "$work/inst.list" >/dev/null || fail "installed samples differ: $(diff "$work/src.list" "$work/inst.list")"
while read -r f; do
  cmp -s "$src/samples/$f" "$prefix/share/hpmseis/samples/$f" || fail "installed $f differs"
done <"$work/src.list"
[ -x "$prefix/share/hpmseis/samples/paper/run_all.sh" ] || fail "run_all.sh lost its execute permission"
[ -f "$prefix/share/doc/hpmseis/scene.md" ] || fail "no docs"
# The installed samples run from anywhere: one with a relative profile file (dry run) and the
# default sample (a short run).
cd "$work" || exit 1
samples=$prefix/share/hpmseis/samples
"$exe" run "$samples/paper_fig7/paper_fig7.toml" --out hill --dry-run -q --set particles.spacing=4 \
  --set source.0.f0=20 || fail "the installed hill sample does not set up"
"$exe" run "$samples/fullspace_small.toml" --out full -q --set time.duration=0.01 \
  --set particles.spacing=2 || fail "the installed default sample does not run"
grep -q '"status": "completed"' full/summary.json || fail "the installed default sample did not complete"
echo "installed: $(wc -l <"$work/inst.list") sample files, program, manual page, completion, docs"
