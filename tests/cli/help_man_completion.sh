#!/bin/bash
# Every command and kind of plot has --help with examples (stdout, exit 0, nothing on stderr);
# the manual page (docs/hpmseis.1) renders without a groff warning, carries the program's
# version and names every command and every option that --help lists; the bash completion
# offers the commands, the kinds of plot, every option of each and the --method values.
#   help_man_completion.sh EXE SOURCE_DIR
set -u
exe=$1; src=$2
man_page=$src/docs/hpmseis.1
completion=$src/cli/completion/hpmseis.bash
fail() { echo "FAIL: $*"; exit 1; }
subcommands() { "$exe" "$@" --help | sed -n '/^Subcommands:/,/^$/p' | sed -n 's/^  \([a-z][a-z-]*\) .*/\1/p'; }

warnings=$(groff -man -ww -z "$man_page" 2>&1)
[ -z "$warnings" ] || fail "groff warns about the manual page: $warnings"
text=$(groff -man -Tascii -P-c -P-b -P-u "$man_page" 2>/dev/null)
version=$("$exe" --version)
grep -q "$version" "$man_page" || fail "the manual page is not for $version"

source "$completion"
complete_words() {
  COMP_WORDS=("$exe" "$@")
  COMP_CWORD=$(($# ))
  COMPREPLY=()
  _hpmseis
  echo " ${COMPREPLY[*]} "
}

paths=""
for c in $(subcommands); do
  paths="$paths $c"
  [ "$c" = plot ] && for k in $(subcommands plot); do paths="$paths plot:$k"; done
done
[ -n "$paths" ] || fail "no commands in hpmseis --help"
got=$(complete_words "")
kinds=$(complete_words plot "")
for p in $paths; do
  words=$(echo "$p" | tr ':' ' ')
  "$exe" $words --help >"${TMPDIR:-/tmp}/hmc.$$" 2>"${TMPDIR:-/tmp}/hmc.$$.err" || fail "$words --help failed"
  help=$(cat "${TMPDIR:-/tmp}/hmc.$$")
  [ -s "${TMPDIR:-/tmp}/hmc.$$.err" ] && fail "$words --help wrote to stderr"
  rm -f "${TMPDIR:-/tmp}/hmc.$$" "${TMPDIR:-/tmp}/hmc.$$.err"
  [ "$words" = plot ] || echo "$help" | grep -q "^Example" || fail "hpmseis $words --help has no examples"
  opts=$(echo "$help" | sed -n 's/^  \(-[^ ]*\).*/\1/p' | tr ',' '\n' | grep -v -- '^-h$\|^--help$')
  last=${words##* }
  echo "$text" | grep -Eq "(^   |^       )$last( |$)|hpmseis $words" || fail "the manual page lacks the command '$words'"
  for o in $opts; do
    echo "$text" | grep -q -- "$o" || fail "the manual page lacks $words $o"
  done
  case $p in
    plot:*) echo "$kinds" | grep -q " $last " || fail "completion of 'plot ' lacks $last" ;;
    *) echo "$got" | grep -q " $p " || fail "completion of '' lacks $p" ;;
  esac
  offered=$(complete_words $words -)
  for o in $opts; do
    case $o in --*) echo "$offered" | grep -q -- " $o " || fail "completion of '$words -' lacks $o" ;; esac
  done
  echo "ok: $words (help with examples, manual page, completion of $(echo $opts | wc -w) options)"
done
[ "$(complete_words r)" = " run " ] || fail "completion of 'r': $(complete_words r)"
[ "$(complete_words run --method "")" = " hpm fdm fem " ] || fail "completion of '--method ': $(complete_words run --method "")"
[ "$(complete_words run --o)" = " --out --overwrite " ] || fail "completion of 'run --o': $(complete_words run --o)"
echo "$(complete_words run "$src/samples/fullspace_sm")" | grep -q "fullspace_small.toml" || fail "completion of a scene file"
echo "help, manual page and completion agree with the program"
