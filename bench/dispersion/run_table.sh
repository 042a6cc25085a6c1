#!/bin/sh
# The dispersion tables of docs/method.md ("Dispersion of the operator"): every weight, influence
# radius and E_hat for the bulk waves; every surface treatment for the Rayleigh wave, slopes cut
# 0.3 h above a lattice cell edge at x = 0 and, for the default operator, 6 more cuts (E_hat = 0
# only on the flat staircase at r_e <= 2.5 h, where its Rayleigh mode is clean: elsewhere it
# hybridises with the spurious low modes that the artificial force removes). One JSON object
# per line on stdout; a configuration that fails prints a "kind": "error" line and the exit
# status is 1.
#
#   bench/dispersion/run_table.sh [BUILD_DIR] > docs/results/dispersion.jsonl
#   bench/dispersion/tables.py docs/results/dispersion.jsonl > docs/results/dispersion.md
set -e
BUILD=${1:-build}
D="$BUILD/bench/dispersion"
PPW=10,12.5,18.5,26,37,52,74,104
SURFACES=staircase,staircase:1/4,staircase:1/2,staircase:1/1,conforming,fitted:1/4,fitted:1/2,fitted:1/1
export OMP_NUM_THREADS=1
nice -n 10 "$D" --json --what bulk --weight mps,quadratic --radius 1.9,2.5,3.0 --ehat 0,0.25,0.5,1 \
  --ppw "$PPW" --angles 0,22.5,45
nice -n 10 "$D" --json --what rayleigh --weight mps,quadratic --radius 1.9,2.5,3.0 \
  --ehat 0.25,0.5,1 --surface "$SURFACES" --ppw "$PPW"
nice -n 10 "$D" --json --what rayleigh --weight mps,quadratic --radius 1.9,2.5 --ehat 0 \
  --surface staircase --ppw "$PPW"
# Where a slope cuts the lattice (the surface's height above a cell edge at x = 0, in h): the
# fitted surface depends on it, the staircase does not (its particle set only translates).
nice -n 10 "$D" --json --what rayleigh --surface staircase:1/2,fitted:1/4,fitted:1/2,fitted:1/1 \
  --offset 0.05,0.15,0.45,0.6,0.75,0.9 --ppw "$PPW"
