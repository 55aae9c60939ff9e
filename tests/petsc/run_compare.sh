#!/usr/bin/env bash
# run_compare.sh SPROUT MPIEXEC NP MODEL TOL WORKDIR [--set k=v ...]
# The model run serially with the default solver, then with solver=petsc on
# NP MPI ranks; the final stages must agree to TOL x the body's extent
# (compare_series.lua), and rank 0 alone must have written the series
# (one .pvd entry per stage, one stage line per stage on stdout).
set -euo pipefail
sprout=$1 mpiexec=$2 np=$3 model=$4 tol=$5 work=$6
shift 6
name=$(basename "$model" .lua)
here=$(cd "$(dirname "$0")" && pwd)
rm -rf "$work"
mkdir -p "$work"
"$sprout" run "$model" -o "$work/serial" "$@" > "$work/serial.log"
OMP_NUM_THREADS=1 "$mpiexec" --allow-run-as-root --oversubscribe -n "$np" \
  "$sprout" run "$model" -o "$work/petsc" --set solver=petsc --stats "$work/petsc/stats.json" "$@" \
  > "$work/petsc.log"
last=$(ls "$work/serial/$name"-*.vtu | sort | tail -1)
[ -f "$work/petsc/$(basename "$last")" ] || { echo "no $(basename "$last") from the PETSc run" >&2; exit 1; }
nstages=$(ls "$work/serial/$name"-*.vtu | wc -l)
nlines=$(grep -o 'stage *[0-9]* *t=' "$work/petsc.log" | wc -l)
[ "$nlines" -eq "$nstages" ] || { echo "$nlines stage lines on stdout for $nstages stages (rank 0 alone prints)" >&2; exit 1; }
grep -q '"iterations"' "$work/petsc/stats.json" || { echo "no stats from rank 0" >&2; exit 1; }
# rank 0 assembled its own share of the elements, [0, ne/NP), in every step
# that solved (0: a step with no growth to solve for), not all of them
grep '"elements_assembled"' "$work/petsc/stats.json" |
  sed 's/.*"step": \([0-9]*\).*"elements": \([0-9]*\).*"elements_before": \([0-9]*\).*"elements_assembled": \([0-9]*\).*/\1 \3 \4/' |
  awk -v np="$np" '{ ne = $2; a = $3; share = int(ne / np)
         if (a != 0 && a != share) { printf "step %d: rank 0 assembled %d of %d elements, its share is %d\n", $1, a, ne, share; bad = 1 }
         if (a > 0) solved++ }
       END { if (!solved) { print "no step assembled anything"; bad = 1 }; exit bad }' >&2
"$sprout" script "$here/compare_series.lua" "$last" "$work/petsc/$(basename "$last")" "$tol"
