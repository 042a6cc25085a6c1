#!/bin/sh
# Output paths that cannot be written are bad input (exit 2, one error line, nothing written),
# not a failed run (3): a read-only output directory, and a new one inside a read-only
# directory, for run, particlize, exact and profile. The read-only directory is mode 555; as
# root (who may write anyway) the commands run as user nobody (setpriv).
#   readonly_out.sh EXE SCENE DEM WORK
set -u
exe=$1; scene=$2; dem=$3; work=$4
rm -rf "$work"
mkdir -p "$work/ro"
chmod 555 "$work/ro"
chmod 755 "$work"
fail() { echo "FAIL: $*"; exit 1; }
as_user() {
  if [ "$(id -u)" -eq 0 ]; then setpriv --reuid=65534 --regid=65534 --clear-groups "$@"; else "$@"; fi
}
# The scene and the DEM must be readable by that user: copies in WORK.
cp "$scene" "$work/scene.toml" && cp "$dem" "$work/dem.asc" && cp "${dem%.asc}.prj" "$work/dem.prj"
chmod 644 "$work/scene.toml" "$work/dem.asc" "$work/dem.prj"
check() {
  regex=$1; shift
  as_user "$@" >/dev/null 2>"$work/err"
  rc=$?
  [ "$rc" -eq 2 ] || fail "$*: exit status $rc, expected 2: $(cat "$work/err")"
  [ "$(wc -l <"$work/err")" -eq 1 ] || fail "$*: expected one error line: $(cat "$work/err")"
  grep -Eq -- "^hpmseis: error: $regex" "$work/err" || fail "$*: stderr does not match /$regex/: $(cat "$work/err")"
  echo "ok: $(cat "$work/err")"
}
check "--out .*/ro: the output directory cannot be written: it is not writable \(Permission denied\)" \
  "$exe" run "$work/scene.toml" --out "$work/ro" -q
check "--out .*/ro/new: cannot create the output directory in '.*/ro': it is not writable" \
  "$exe" run "$work/scene.toml" --out "$work/ro/new" -q
check "--out .*/ro: the output directory cannot be written" \
  "$exe" particlize "$work/scene.toml" --out "$work/ro" -q
check "--out .*/ro: the output directory cannot be written" \
  "$exe" exact "$work/scene.toml" --out "$work/ro" -q
check "--out .*/ro/p.csv: cannot write into '.*/ro': it is not writable" \
  "$exe" profile "$work/dem.asc" --from 500001,5000015 --to 500025,5000015 --step 5 --out "$work/ro/p.csv" -q
[ -z "$(ls -A "$work/ro")" ] || fail "something was written into the read-only directory"
echo "read-only output paths refused with status 2"
