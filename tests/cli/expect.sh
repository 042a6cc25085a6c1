#!/bin/sh
# Runs a command and checks its exit status and its stderr.
#   expect.sh STATUS STDERR_REGEX [--absent PATH] [--stdout REGEX]... -- COMMAND...
# STDERR_REGEX "EMPTY" means stderr must be empty. Each --stdout REGEX must match a line of
# stdout (grep -E).
# For errors (STATUS != 0), stderr must be one line "hpmseis: error: ..." matching the regex
# (grep -E), and PATH (an output directory) must not have been created.
set -u
want=$1
regex=$2
shift 2
absent=""
stdout_regexes=""
nl='
'
while :; do
  case $1 in
    --absent) absent=$2; shift 2 ;;
    --stdout) stdout_regexes="$stdout_regexes$2$nl"; shift 2 ;;
    *) break ;;
  esac
done
[ "$1" = "--" ] && shift
[ -n "$absent" ] && rm -rf "$absent"
err=$(mktemp)
out=$(mktemp)
"$@" >"$out" 2>"$err"
got=$?
fail=0
if [ "$got" -ne "$want" ]; then echo "exit status $got, expected $want"; fail=1; fi
if [ "$regex" = "EMPTY" ]; then
  if [ -s "$err" ]; then echo "stderr is not empty"; fail=1; fi
elif ! grep -Eq -- "$regex" "$err"; then
  echo "stderr does not match /$regex/"; fail=1
fi
if [ "$want" -ne 0 ]; then
  lines=$(grep -c '^hpmseis' "$err")
  if [ "$lines" -ne 1 ]; then echo "stderr has $lines messages, expected one error"; fail=1; fi
  if ! head -n1 "$err" | grep -q '^hpmseis: error: '; then echo "stderr does not start with 'hpmseis: error: '"; fail=1; fi
fi
if [ -n "$absent" ] && [ -e "$absent" ]; then echo "$absent was created for bad input"; fail=1; fi
printf '%s' "$stdout_regexes" | while IFS= read -r re; do
  grep -Eq -- "$re" "$out" || { echo "stdout does not match /$re/"; exit 1; }
done || fail=1
if [ -n "$stdout_regexes" ]; then echo "--- stdout:"; cat "$out"; fi
echo "--- stderr:"; cat "$err"; rm -f "$err" "$out"
exit $fail
