#!/usr/bin/env bash
# The size sweep of bench/README.md: time per step and peak memory against
# vertices, from ~10^3 to ~10^6 (sphere resolutions 5 to 49: 1,483 to
# 1,026,127 vertices), one process per size
# (so each peak resident set is that size's own), one size at a time.
# usage: bench/size_sweep.sh [BUILD [OUTDIR [RESOLUTIONS...]]]
#   writes OUTDIR/size_sweep.txt (one line per size, bench/size_sweep.lua),
#   OUTDIR/size_sweep.csv and OUTDIR/size_sweep_time.svg, size_sweep_memory.svg;
#   then the same sizes again with option element_outputs = none (the steps
#   keep no per-element outputs) into OUTDIR/size_sweep_none.txt, whose peak
#   memory the memory chart shows beside the first (SWEEP_NONE=0: not run);
#   then again with option matrix_storage = symmetric into
#   OUTDIR/size_sweep_symmetric.txt (SWEEP_SYMMETRIC=0: not run)
set -euo pipefail
cd "$(dirname "$0")/.."
B=${1:-build}
OUT=${2:-bench/results}
shift $(( $# > 2 ? 2 : $# ))
RES=${*:-5 7 10 15 21 31 46 49}
export OPENBLAS_NUM_THREADS=1 SPROUT_SOURCE_DIR=$PWD
mkdir -p "$OUT"
: > "$OUT/size_sweep.txt"
for r in $RES; do
  # 4 steps at every size: the first (AMG setup) and three on the stale
  # hierarchy. The same steps everywhere, because CG's iterations fall from
  # step to step (24 19 13 7 ...): a median over more steps at the small
  # sizes would compare cheaper steps with dearer ones.
  steps=${SWEEP_STEPS:-4}
  "$B/sprout" script bench/size_sweep.lua "$r" "$steps" "$OUT" | tee -a "$OUT/size_sweep.txt"
done
# pass FILE VAR=VALUE: every size again with one variable of
# bench/size_sweep.lua set, into OUTDIR/FILE
pass() {
  : > "$OUT/$1"
  for r in $RES; do
    env "$2" "$B/sprout" script bench/size_sweep.lua "$r" "${SWEEP_STEPS:-4}" "$OUT" | tee -a "$OUT/$1"
  done
}
NONE= SYM=
if [ "${SWEEP_NONE:-1}" != 0 ]; then
  pass size_sweep_none.txt SWEEP_OUTPUTS=none
  NONE="$OUT/size_sweep_none.txt"
fi
if [ "${SWEEP_SYMMETRIC:-1}" != 0 ]; then
  pass size_sweep_symmetric.txt SWEEP_MATRIX=symmetric
  SYM="$OUT/size_sweep_symmetric.txt"
fi
"$B/sprout" script bench/size_sweep_chart.lua "$OUT/size_sweep.txt" "$OUT" "$NONE" $SYM
