#!/bin/sh
# What users get in the repository holds no paths of the machine it was made on and cites no
# file they do not have: no absolute /work, /root, /home or /tmp paths in the docs, the samples,
# the benchmark records and scripts; no citation of the project's private notes (../shared/,
# hpm.md) in the docs and samples (docs/method.md carries the derivations).
#   docs_checks.sh REPO
set -u
repo=$1
cd "$repo" || exit 2
git rev-parse --git-dir >/dev/null 2>&1 || { echo "not a git checkout: skipped"; exit 77; }
fail=0
files=$(git ls-files README.md docs samples bench scripts 2>/dev/null)
[ -n "$files" ] || { echo "no files from git ls-files in $repo"; exit 2; }
hits=$(echo "$files" | xargs grep -nIE '(^|[^A-Za-z0-9_.])/(work|root|home|tmp)/' 2>/dev/null)
if [ -n "$hits" ]; then echo "machine paths:"; echo "$hits" | cut -c1-200; fail=1; fi
cites=$(echo "$files" | grep -E '\.(md|toml|py|sh)$' | xargs grep -nIE '\.\./shared/|shared/(method|design)|hpm\.md' 2>/dev/null)
if [ -n "$cites" ]; then echo "citations of files users do not have:"; echo "$cites" | cut -c1-200; fail=1; fi
[ "$fail" -eq 0 ] && echo "no machine paths, no private citations in $(echo "$files" | wc -l) files"
exit $fail
