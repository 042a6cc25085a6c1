# bash completion for hpmseis (installed as share/bash-completion/completions/hpmseis).
# The commands, plot kinds and options come from `hpmseis ... --help`, so they follow the
# program; values for --method, --quantity, --component and --along, directories for --out and
# --resume, scene files (*.toml) for run, particlize and exact, CSV files for compare.

# (OMP_WAIT_POLICY set: `run --help` then needs no restart, see man hpmseis, ENVIRONMENT.)
_hpmseis_help() {
  OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-passive} "$1" "${@:2}" --help 2>/dev/null
}

# Subcommands listed by `EXE [WORDS] --help`.
_hpmseis_subcommands() {
  _hpmseis_help "$@" | sed -n '/^Subcommands:/,/^$/p' | sed -n 's/^  \([a-z][a-z-]*\) .*/\1/p'
}

# Options listed by `EXE [WORDS] --help` (both spellings of "-q,--quiet").
_hpmseis_options() {
  _hpmseis_help "$@" | sed -n 's/^  \(-[^ ]*\).*/\1/p' | tr ',' '\n'
}

_hpmseis() {
  local cur prev exe i w
  COMPREPLY=()
  cur=${COMP_WORDS[COMP_CWORD]}
  prev=""
  ((COMP_CWORD > 0)) && prev=${COMP_WORDS[COMP_CWORD - 1]}
  exe=${COMP_WORDS[0]}
  # The command (and plot kind) typed so far.
  local cmd=() skip=""
  for ((i = 1; i < COMP_CWORD; i++)); do
    w=${COMP_WORDS[i]}
    if [[ -n $skip ]]; then skip=""; continue; fi
    case $w in
      --out|--set|--method|--threads|--resume|-o|--output|--window|--components|--max-shift|\
      --from|--to|--step|--sample-interval|--title|--size|--receivers|--quantity|--labels|\
      --component|--along|--overlap|--speeds|--t0|--field|--range|--time|--spacing)
        skip=1; continue ;;
      -*) continue ;;
    esac
    if ((${#cmd[@]} == 0)) || [[ ${cmd[0]} == plot && ${#cmd[@]} == 1 ]]; then cmd+=("$w"); fi
  done

  case $prev in
    --method) COMPREPLY=($(compgen -W "hpm fdm fem" -- "$cur")); return ;;
    --quantity) COMPREPLY=($(compgen -W "displacement velocity" -- "$cur")); return ;;
    --along) COMPREPLY=($(compgen -W "x y" -- "$cur")); return ;;
    --component)
      if [[ ${cmd[1]} == snapshot ]]; then COMPREPLY=($(compgen -W "x y magnitude" -- "$cur"))
      else COMPREPLY=($(compgen -W "vx vy ux uy" -- "$cur")); fi
      return ;;
    --out|--resume)
      if [[ ${cmd[0]} == profile ]]; then COMPREPLY=($(compgen -f -- "$cur"))
      else COMPREPLY=($(compgen -d -- "$cur")); fi
      compopt -o filenames 2>/dev/null
      return ;;
    -o|--output) COMPREPLY=($(compgen -f -- "$cur")); compopt -o filenames 2>/dev/null; return ;;
    --set|--threads|--window|--components|--max-shift|--from|--to|--step|--sample-interval|\
    --title|--size|--receivers|--labels|--overlap|--speeds|--t0|--field|--range|--time|--spacing)
      return ;;
  esac

  if ((${#cmd[@]} == 0)); then
    COMPREPLY=($(compgen -W "$(_hpmseis_subcommands "$exe") $(_hpmseis_options "$exe")" -- "$cur"))
    return
  fi
  if [[ $cur == -* ]]; then
    COMPREPLY=($(compgen -W "$(_hpmseis_options "$exe" "${cmd[@]}")" -- "$cur"))
    return
  fi
  if [[ ${cmd[0]} == plot && ${#cmd[@]} == 1 ]]; then
    COMPREPLY=($(compgen -W "$(_hpmseis_subcommands "$exe" plot)" -- "$cur"))
    return
  fi
  case ${cmd[0]} in
    run|particlize|exact)
      COMPREPLY=($(compgen -f -X '!*.toml' -- "$cur") $(compgen -d -- "$cur")) ;;
    compare) COMPREPLY=($(compgen -f -X '!*.csv' -- "$cur") $(compgen -d -- "$cur")) ;;
    *) COMPREPLY=($(compgen -f -- "$cur")) ;;
  esac
  compopt -o filenames 2>/dev/null
}
complete -F _hpmseis hpmseis
