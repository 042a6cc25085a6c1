#!/bin/sh
# Test scratch directories are removed: each unit-test binary given runs once with a private
# TMPDIR, which must be empty afterwards (tests/support/temp_files.hpp removes what it made).
#   scratch_removed.sh EXE...
set -u
fail=0
for exe in "$@"; do
  dir=$(mktemp -d)
  TMPDIR=$dir "$exe" >"$dir.log" 2>&1 || { echo "$exe failed:"; tail -20 "$dir.log"; fail=1; }
  left=$(ls -A "$dir")
  if [ -n "$left" ]; then
    echo "$(basename "$exe") left in TMPDIR: $left"
    fail=1
  else
    echo "$(basename "$exe"): nothing left"
  fi
  rm -rf "$dir" "$dir.log"
done
exit $fail
