#!/bin/sh
# Smoke test of the paper reproduction: runs `run_all.sh --quick` (the whole pipeline at 4x the
# paper's spacing, about a minute or two on 2 cores) into WORKDIR and checks that every figure
# exists and is a non-empty PNG, that every misfit was computed, and that WORKDIR/REPORT.md has
# the conclusions and the misfit tables. The committed samples/paper/REPORT.md is not touched.
#   smoke_test.sh HPMSEIS WORKDIR
set -u
[ $# -eq 2 ] || { echo "usage: smoke_test.sh HPMSEIS WORKDIR" >&2; exit 2; }
exe=$1 work=$2
here=$(CDPATH='' cd -- "$(dirname -- "$0")" && pwd)
unset DISPLAY   # headless, as in CI: hpmseis plot starts its own Xvfb
rm -rf "$work" && mkdir -p "$work"
report=$here/REPORT.md
before=$( [ -f "$report" ] && cksum <"$report" || echo none)

HPMSEIS=$exe sh "$here/run_all.sh" --quick --out "$work" >"$work/run_all.log" 2>&1 ||
  { echo "FAIL: run_all.sh --quick failed:"; tail -n 30 "$work/run_all.log"; exit 1; }

fail=0
for name in fig3a_snapshot_E0 fig3b_snapshot_E1.0 fig3c_snapshot_E0.5 fig3d_traces_E0 \
            fig4_50_h1_vs_fdm fig4_50_h1_vs_exact fig5_100_h1_vs_fdm fig5_100_h1_vs_exact \
            fig6_100_h05_vs_fdm fig6_100_h05_vs_exact fig7_hill_section \
            fig8_hill_snapshot_100ms fig8_hill_snapshot_150ms fig8_hill_snapshot_200ms \
            fig9_hodogram_behind_hill fig9b_hodogram_behind_hill_fem \
            fig10a_hill_vy_vs_fem fig10b_hill_vx_vs_fem fig10c_hill_vy_rayleigh \
            fig10d_hill_convergence; do
  f=$work/figures/$name.png
  if [ ! -s "$f" ]; then
    echo "FAIL: $f is missing or empty"; fail=1
  elif [ "$(od -An -tx1 -N8 "$f" | tr -d ' \n')" != 89504e470d0a1a0a ]; then
    echo "FAIL: $f is not a PNG"; fail=1
  fi
done
# The hodogram names the sense of the Rayleigh wave's motion.
grep -Eq '^behind_hill: (counter-)?clockwise, (retro|pro)grade' "$work/figures/fig9_hodogram_behind_hill.txt" ||
  { echo "FAIL: no sense of rotation in fig9_hodogram_behind_hill.txt"; fail=1; }
# Every misfit is there and is a number.
n=$(tail -n +2 "$work/misfits/index.tsv" | wc -l)
[ "$n" -eq 99 ] || { echo "FAIL: $n misfits in misfits/index.tsv, expected 99"; fail=1; }
for j in "$work"/misfits/*.json; do
  grep -q '"relative_l2": [0-9]' "$j" || { echo "FAIL: no relative_l2 in $j"; fail=1; }
done
r=$work/REPORT.md
if [ ! -s "$r" ]; then
  echo "FAIL: $r is missing"; fail=1
else
  for pat in '^# .*QUICK MODE' '^## Measured misfits' '^### Homogeneous model' \
             '^| case | trace | vs FDM all | vs FDM P | vs FDM S | vs exact all' \
             '^| 50 Hz, h = 4 m | HPM 0.5 E | [0-9.]* % |' \
             '^| HPM 0.5 E, h = 5 m | FEM, h = 5 m | [0-9.]* % |' \
             '^- \*\*(a) ' '^- \*\*(b) ' '^- \*\*(c) ' '^- \*\*(d) ' '^## Wall time of each step'; do
    grep -q -- "$pat" "$r" || { echo "FAIL: REPORT.md lacks a line matching: $pat"; fail=1; }
  done
  grep -q '](figures/fig9_hodogram_behind_hill.png)' "$r" || { echo "FAIL: REPORT.md does not link the figures"; fail=1; }
fi
after=$( [ -f "$report" ] && cksum <"$report" || echo none)
[ "$before" = "$after" ] || { echo "FAIL: the quick run changed samples/paper/REPORT.md"; fail=1; }
[ $fail -eq 0 ] && echo "paper smoke test: all figures, misfits and the report are there ($(sed -n 's/^total_seconds=//p' "$work/meta.env") s)"
exit $fail
